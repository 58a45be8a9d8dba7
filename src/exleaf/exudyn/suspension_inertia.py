"""The leaves' inertia in the simplified suspension (:mod:`exleaf.geometry.leaf_mass`).

The massless connector of :mod:`exleaf.exudyn.suspension` between the axle seat and the chassis
gets the leaves' consistent mass on the two coordinates: the chassis body carries ``M_cc``
(without its weight: the leaf stack it stands for has its leaves' gravity off), the coupling
``M_sc`` loads the chassis' heave with ``−M_sc·a_s`` (:func:`add_leaf_inertia`), and the seat
and hanger forces of the outputs carry the inertia (:func:`with_leaf_inertia`).  The seat's
acceleration ``a_s`` is the one of the actuator's path, the record's samples joined by straight
lines (:func:`seat_acceleration`), as the leaf stack's actuator moves its seat; or the one a
generalized-alpha solve realises on that path at one step per sample
(:func:`integrator_acceleration`), which is what the leaf stack's leaves see.
"""

from __future__ import annotations

import numpy as np
from exudyn import itemInterface as ii

from ..geometry.leaf_mass import LeafMass


def seat_acceleration(tau, lift) -> np.ndarray:
    """The actuator's seat acceleration at the record's samples [m/s²]: the second difference of
    the piecewise-linear path ``lift`` [m] (from rest at the first sample; the last sample
    repeats the one before)."""
    dt = np.diff(tau)
    v = np.concatenate([[0.0], np.diff(lift) / dt])  # velocity over each interval, rest before
    acc = np.empty_like(lift)
    acc[:-1] = np.diff(v) / np.concatenate([dt[:1], 0.5 * (dt[1:] + dt[:-1])])
    acc[-1] = acc[-2]
    return acc


def integrator_acceleration(tau, lift, spectral_radius: float) -> np.ndarray:
    """The acceleration [m/s²] generalized-alpha realises on a coordinate prescribed at its step
    points, one step per sample: the samples ``lift`` [m] at times ``tau`` [s] (even steps),
    from rest.

    Exudyn's generalized-alpha (Arnold and Brüls' form, ``alpha_m = (2 rho - 1)/(rho + 1)``,
    ``alpha_f = rho/(rho + 1)``, ``gamma = 1/2 + alpha_f - alpha_m``,
    ``beta = (gamma + 1/2)²/4``): the position and velocity updates fix the algorithmic
    acceleration ``a`` step by step, and the acceleration of the equations of motion follows from
    ``(1 - alpha_m) a_{n+1} + alpha_m a_n = (1 - alpha_f) qdd_{n+1} + alpha_f qdd_n``.  It is the
    second difference at low frequencies and larger towards the Nyquist frequency (a numerical
    property of the scheme on a path with a kink at every sample).
    """
    rho = float(spectral_radius)
    am, af = (2.0 * rho - 1.0) / (rho + 1.0), rho / (rho + 1.0)
    gamma = 0.5 + af - am
    beta = 0.25 * (gamma + 0.5) ** 2
    h = float(tau[1] - tau[0])
    q, v, a, qdd = float(lift[0]), 0.0, 0.0, 0.0
    out = np.zeros(len(lift))
    for i in range(1, len(lift)):
        a_new = (float(lift[i]) - q - h * v - h * h * (0.5 - beta) * a) / (h * h * beta)
        v += h * ((1.0 - gamma) * a + gamma * a_new)
        qdd = ((1.0 - am) * a_new + am * a - af * qdd) / (1.0 - af)
        q, a = float(lift[i]), a_new
        out[i] = qdd
    return out


def add_leaf_inertia(sus, chassis_node, leaf_mass: LeafMass, lift, acceleration=None) -> None:
    """The leaves' inertia on a built suspension (see :mod:`exleaf.geometry.leaf_mass`).

    The chassis body already carries ``M_cc`` (without its weight); this adds the coupling, the
    load ``−M_sc·a_s`` on the chassis' heave, ``a_s`` the actuator's seat acceleration
    (``acceleration`` at the record's samples, by default :func:`seat_acceleration`; linear
    between samples: the impulse of each sample's velocity change).  The frame's seat and hanger
    forces then carry the inertia (:func:`with_leaf_inertia`).
    """
    mbs = sus.mbs
    acc = seat_acceleration(sus.clock, lift) if acceleration is None else np.asarray(acceleration, dtype=float)
    sus.leaf_mass, sus.seat_acceleration = leaf_mass, acc
    tau, coupling = sus.clock, float(leaf_mass.coupling)
    marker = mbs.AddMarker(ii.MarkerNodeCoordinate(nodeNumber=chassis_node, coordinate=2))

    def load(mbs_, time, value):
        return -coupling * float(np.interp(time, tau, acc))

    mbs.AddLoad(ii.LoadCoordinate(markerNumber=marker, load=0.0, loadUserFunction=load))


def with_leaf_inertia(leaf_mass: LeafMass, a_s, a_c, force, front_vertical, rear_vertical):
    """``(seat_force, front_vertical, rear_vertical)`` with the leaves' inertia [N].

    ``force``: the connector's force (compression negative); ``front_vertical`` and
    ``rear_vertical``: its split on the hangers (forces on the chassis, up positive); ``a_s``,
    ``a_c``: the seat's and the chassis' vertical accelerations [m/s²], up positive.  The
    actuator's force on the spring is ``F − M_ss a_s − M_sc a_c``; each hanger's on the chassis
    loses its half's ``M_sc a_s + M_cc a_c``.
    """
    lm = leaf_mass
    seat_force = force - lm.seat * a_s - lm.coupling * a_c
    front = front_vertical - (lm.front[1] * a_s + lm.front[2] * a_c)
    rear = rear_vertical - (lm.rear[1] * a_s + lm.rear[2] * a_c)
    return seat_force, front, rear


__all__ = ["add_leaf_inertia", "integrator_acceleration", "seat_acceleration", "with_leaf_inertia"]
