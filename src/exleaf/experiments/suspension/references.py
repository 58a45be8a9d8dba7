"""The suspension rung's reference: the leaf stack in the same suspension, cached as CSV.

Being quasi-static and rate independent, the fixed-chassis leaf stack's forces on a record
run faster or slower are those of the record on a scaled clock; with the chassis free the
leaf stack is solved dynamically (:mod:`exleaf.exudyn.leafstack_free`).  A reference run
costs seconds to minutes, so a run may read earlier runs from a cache folder (a study's
results folder); the frames returned for a fresh run carry ``wall_time_s`` so the caller can
write them there.
"""

from __future__ import annotations

import time
from pathlib import Path

import numpy as np

from ...exudyn.leafstack_free import leafstack_suspension_free
from ...exudyn.suspension_leafstack import leafstack_suspension
from ...io import read_record

#: Columns of a cached fixed-chassis reference (without ``wall_time_s``).
FIXED_COLUMNS = (
    "time",
    "seat_deflection",
    "seat_force",
    "front_vertical",
    "front_longitudinal",
    "rear_vertical",
    "rear_longitudinal",
    "loaded_length",
)
#: Hanger force columns (forces of the spring on the chassis at the hangers) [N].
HANGER_SIGNALS = ("front_vertical", "rear_vertical", "front_longitudinal", "rear_longitudinal")
#: Columns of the free-chassis reference (without ``wall_time_s``).
FREE_COLUMNS = ("time", "seat_deflection", "seat_force", "chassis_z", "chassis_acceleration") + HANGER_SIGNALS


def _cached(cache, filename, columns, matches):
    """The cached frame (with ``wall_time_s``) if the cache holds it and ``matches(frame)``."""
    path = Path(cache) / filename if cache else None
    if path is None or not path.is_file():
        return None
    df = read_record(path, columns + ("wall_time_s",))
    return df if matches(df) else None


def fixed_reference(name, sig, stack, layout, cache=None, rerun=False):
    """The leaf stack in the fixed-chassis suspension on one record.

    Parameters
    ----------
    name : str
        Record name (the cache file is ``reference_<name>.csv``).
    sig : exleaf.analysis.signals.Signal
        Axle displacement record [m].
    stack : Path
        Leaf-stack spring file.
    layout : exleaf.params.Layout
        The suspension's hanger layout.
    cache : str or Path, optional
        Folder of earlier runs; ``rerun`` ignores it.

    Returns
    -------
    frame : pandas.DataFrame
        ``FIXED_COLUMNS`` (and more for a fresh run).
    cost : float
        Wall time per simulated second of the run that made it [s/s].
    origin : str
        ``"cached"`` or ``"run by this study"``.
    fresh : pandas.DataFrame or None
        The frame with ``wall_time_s`` to cache, for a fresh run.
    """
    df = (
        None
        if rerun
        else _cached(
            cache,
            f"reference_{name}.csv",
            FIXED_COLUMNS,
            lambda d: len(d) == len(sig.time) and np.allclose(d["seat_deflection"], sig.displacement, atol=1e-12),
        )
    )
    if df is not None:
        return df.drop(columns="wall_time_s"), float(df["wall_time_s"].iloc[0]) / sig.time[-1], "cached", None
    t0 = time.perf_counter()
    df, _info = leafstack_suspension(stack, layout, sig.time, sig.displacement)
    wall = time.perf_counter() - t0
    return df, wall / sig.time[-1], "run by this study", df.assign(wall_time_s=wall)


def free_reference(sig, stack, layout, chassis_mass, cache=None, rerun=False):
    """The leaf stack under the chassis free on its own mass (dynamic solve) on one record.

    As :func:`fixed_reference` (cache file ``reference_<sig.name>_free.csv``, columns
    ``FREE_COLUMNS``); ``chassis_mass`` [kg].
    """
    filename = f"reference_{sig.name}_free.csv"
    df = None if rerun else _cached(cache, filename, FREE_COLUMNS, lambda d: len(d) == len(sig.time) and np.allclose(d["time"], sig.time, atol=1e-12))
    if df is not None:
        return df.drop(columns="wall_time_s"), float(df["wall_time_s"].iloc[0]) / sig.time[-1], "cached", None
    t0 = time.perf_counter()
    df, _info = leafstack_suspension_free(stack, layout, sig.time, sig.displacement, chassis_mass)
    wall = time.perf_counter() - t0
    df = df.loc[:, list(FREE_COLUMNS)]
    return df, wall / sig.time[-1], "run by this study", df.assign(wall_time_s=wall)
