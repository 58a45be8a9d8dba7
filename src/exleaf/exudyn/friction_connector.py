r"""Exudyn's own friction spring for the law :mod:`exleaf.laws.friction`.

:func:`add_native_friction` puts Exudyn's native ``ObjectConnectorCoordinateSpringDamperExt``
between two coordinate markers, with the parameters of an
:class:`~exleaf.laws.friction.ExudynFriction` law; :func:`exleaf.exudyn.connector.add_leaf_spring`
calls it for such a law with ``compiled=True``.  No Python runs in a step: this is the baseline
an Exudyn user would reach for, at its own cost.

What the native connector computes (bristle model, ``frictionProportionalZone = 0``)
------------------------------------------------------------------------------------
With the relative coordinate ``q = q1 − q0`` and its rate ``v``, the force is
``k·(q − offset) + d·v + f``, and the friction force ``f`` comes from a data node of three
coordinates: the friction mode (0 sticking, else the slip force with its sign), the last
sticking position ``q_s`` and a limit-stop state (unused here).

- Sticking: ``f = k_s·(q − q_s) + d_s·v``.  After Newton has converged (the connector's
  post-Newton step) the slider starts to slip if ``|f|`` exceeds ``F_d + F_so``; the mode
  becomes the slip force ``sign(v)·(F_d + F_so·e^{−|v|/v_exp} + c_v·|v|)``.
- Slipping: ``f`` is that slip force, its sign frozen during the Newton iteration; after it the
  sticking position follows ``q``, and if ``v`` has turned against the slip the slider sticks
  again: with ``q_s = q − (f_slip − d_s·v)/k_s``, so that the sticking force starts at the slip
  force of the start of the step (or, if the step began sticking, at the old ``q_s``).
- A change of mode is a discontinuous error of the size of the force jump: Exudyn repeats the
  step's Newton iteration with the new mode until the mode settles.

Here ``F_d`` is the law's friction force, ``d = d_s = c_v = 0``, ``k_s`` the sticking stiffness
and ``offset`` the linear spring's offset (plus the connection's free length).

Two things an Exudyn user meets, and what this module does about them
---------------------------------------------------------------------
- *Round-off at a reversal.*  When the slider sticks again, its force is rebuilt as
  ``k_s·(q − q_s)`` from ``q_s = q − f_slip/k_s``; with ``F_so = 0`` the threshold ``F_d`` can
  be exceeded by round-off, and the slider slips at once, in the direction of the new ``v``: a
  jump of ``2·F_d``.  A tiny static friction offset :data:`STATIC_OFFSET` ``·F_d`` gives the
  threshold that head-room; it adds at most that much to the slip force at low speed.
- *The static solver.*  It runs with ``v = 0``: the slip force ``sign(0)·…`` is zero, so the
  native friction never slips there.  Use the dynamic solver (generalized-alpha) with this
  connector; :func:`exleaf.exudyn.rig.simulate_record` with ``solver="dynamic"``.

How it differs from the core law
--------------------------------
The core law re-sticks at the sample where the path reversed (its return map, exact for a path
monotone between samples); the native connector detects the reversal from the velocity at the
end of the step that has already turned, and re-sticks there at the full slip force.  Until the
slider slips again its friction force is off by the sticking spring's travel over that first
step back, at most ``min(2·F_d, k_s·|Δq|)``; the native's slip force adds up to
``STATIC_OFFSET·F_d``.  Both vanish as the step shrinks (``tests/integration`` checks the bound).

Initial state: the data node starts sticking (mode 0) at the law's initial friction force
``−F_d`` (:func:`exleaf.laws.friction.native_state`), so the first step is the law's first step.
"""

from __future__ import annotations

import numpy as np
from exudyn import itemInterface as ii

from ..errors import ExleafError
from ..laws.friction import ExudynFriction, law_state, native_state

#: Static friction offset force, as a fraction of the friction force, that keeps a re-sticking
#: slider from slipping back by round-off (module notes).
STATIC_OFFSET = 1e-6


def is_native_friction(law) -> bool:
    """True for the Exudyn friction law (:class:`exleaf.laws.friction.ExudynFriction`)."""
    return isinstance(law, ExudynFriction)


def add_native_friction(mbs, law: ExudynFriction, markers, free_length: float, x0: float, name: str):
    """Add Exudyn's ``ObjectConnectorCoordinateSpringDamperExt`` with ``law``'s parameters.

    Parameters
    ----------
    mbs : exudyn.MainSystem
    law : ExudynFriction
    markers : pair of coordinate marker indices
        The connector acts on ``q = q1 − q0``; deflection ``x = q − free_length``.
    free_length : float
        Relative coordinate [m] at zero deflection.
    x0 : float
        Deflection [m] at the start; the law's initial state there (``law.initial_state(x0)``).
    name : str
        Connector name; the data node is ``<name>:state``.

    Returns
    -------
    object : exudyn.ObjectIndex
        The connector.
    data_node : exudyn.NodeIndex
        Its ``NodeGenericData`` (friction mode, last sticking position [m], limit-stop state).
    """
    if not is_native_friction(law):
        raise ExleafError("the native friction connector needs an exudyn-friction law")
    p = law.params
    s0 = native_state(law.initial_state(x0), p.friction_force, p.sticking_stiffness, free_length)
    data_node = mbs.AddNode(ii.NodeGenericData(numberOfDataCoordinates=3, initialCoordinates=s0, name=f"{name}:state"))
    obj = mbs.AddObject(
        ii.ObjectConnectorCoordinateSpringDamperExt(
            markerNumbers=list(markers),
            nodeNumber=data_node,
            name=name,
            stiffness=p.stiffness,
            damping=0.0,
            offset=free_length + p.offset,
            dynamicFrictionForce=p.friction_force,
            staticFrictionOffsetForce=STATIC_OFFSET * p.friction_force,
            stickingStiffness=p.sticking_stiffness,
            stickingDamping=0.0,
            viscousFrictionFactor=0.0,
            frictionProportionalZone=0.0,
            useLimitStops=False,
        )
    )
    return obj, data_node


def native_law_state(data, x: float, law: ExudynFriction, free_length: float) -> np.ndarray:
    """The law state ``[x, f]`` at deflection ``x`` [m] from the connector's data coordinates."""
    p = law.params
    return law_state(data, x, p.friction_force, p.sticking_stiffness, free_length)


__all__ = ["STATIC_OFFSET", "add_native_friction", "is_native_friction", "native_law_state"]
