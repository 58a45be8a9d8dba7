"""The high-fidelity counterpart of the simplified suspension: the leaf-stack model in it.

What it is, and what it is not
------------------------------
The simplified suspension (:mod:`.suspension`) with its chassis fixed is a rig: the actuator
sets the axle, the axle is the spring's seat, the hangers sit on the (fixed) chassis.  The
leaf-stack model (:func:`exleaf.exudyn.leafstack_run.run_rig`) is exactly that arrangement: its
seat is clamped to the driven coordinate (the axle) and its hangers are fixed circles (the
chassis).  It is quasi-static: leaf inertia plays no part, and the axle's mass does not enter
the hanger forces when the axle's motion is prescribed.  So for ``chassis="fixed"`` the
leaf-stack rig driven by the same record *is* the suspension's high-fidelity counterpart, and
this module only runs it and writes its outputs in the suspension's columns and frame.

The chassis free on its own mass needs the leaf stack in a dynamic solve (the leaves' inertia,
the chassis riding on the hangers): :func:`exleaf.exudyn.leafstack_free.leafstack_suspension_free`,
with the columns of the simplified suspension's chassis-free frame.

Frame conversion (see both modules' notes): the rig reports the hangers' forces *on the
spring* in its frame (``y`` up, seat pushed down); the suspension reports the spring's forces
*on the chassis* in the vehicle frame (mirror image in height).  Hence ``vertical = force_y``
and ``longitudinal = −force_x`` at either hanger, and the seat force is the rig's force.
"""

from __future__ import annotations

import numpy as np
import pandas as pd

from ..errors import ExleafError
from ..params import Layout


def leafstack_suspension(spring_file, layout: Layout, t, x, hanger_radius: float | None = None):
    """Run the leaf-stack counterpart of the fixed-chassis suspension on a record.

    Parameters
    ----------
    spring_file : str or Path
        Leaf-stack description (``data/springs/*.json``).
    layout : Layout
        Hanger spacings [m] (the suspension's free layout).
    t, x : array_like
        Record times [s] and axle displacements [m] (compression negative).
    hanger_radius : float, optional
        Hanger radius [m]; default from the spring file.

    Returns
    -------
    frame : pandas.DataFrame
        ``time``, ``seat_deflection``, ``seat_force``, ``front_vertical``, ``front_longitudinal``,
        ``rear_vertical``, ``rear_longitudinal``, ``loaded_length`` (suspension convention).
    info : dict
        The rig's info (model size, load steps, ``wall_time_s``).
    """
    from ..geometry.stack import load_spring
    from .leafstack_run import run_rig

    spec = load_spring(str(spring_file))
    t = np.asarray(t, dtype=float)
    x = np.asarray(x, dtype=float)
    if t.shape != x.shape or t.ndim != 1:
        raise ExleafError("t and x must be 1-D arrays of equal length")
    df, info = run_rig(spec, layout, t, x, hanger_radius=hanger_radius, return_info=True)
    return rig_to_suspension(df), info


def rig_to_suspension(df: pd.DataFrame) -> pd.DataFrame:
    """A leaf-stack rig frame (:data:`exleaf.exudyn.leafstack_run.COLUMNS`) in suspension columns."""
    return pd.DataFrame(
        {
            "time": df["time"].to_numpy(),
            "seat_deflection": df["displacement"].to_numpy(),
            "seat_force": df["force"].to_numpy(),
            "front_vertical": df["front_force_y"].to_numpy(),
            "front_longitudinal": -df["front_force_x"].to_numpy(),
            "rear_vertical": df["rear_force_y"].to_numpy(),
            "rear_longitudinal": -df["rear_force_x"].to_numpy(),
            "loaded_length": df["loaded_length"].to_numpy(),
        }
    )
