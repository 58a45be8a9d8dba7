r"""Friction between a leaf spring's ends and its hangers: Coulomb slip with elastic stick.

As the spring is compressed its arch flattens and its ends slide outwards over the hangers; on
release they slide back.  Coulomb friction (coefficient ``μ``) then tilts each hanger force from
the contact normal by up to the friction angle ``atan(μ)``, against the slip.  After a reversal
the ends do not slide at once: the friction force first turns round elastically (the leaf end
and the contact give a little) and only then slides the other way.

The model
---------
Per hanger, the friction force is ``T = λ·μ·N`` with ``N`` the normal force and the
*utilisation* ``λ ∈ [−1, 1]`` (+1: sliding outwards, as in compression).  ``λ`` is a Jenkins
element driven by the seat deflection ``δ`` (compression negative)::

    λ_n = clip(λ_{n−1} − k_s·(δ_n − δ_{n−1}) / (μ·N_n), −1, 1)

``k_s`` [N/m] is the *stick stiffness*: how fast the friction force turns round per metre of
seat travel while the end sticks.  So the stick after a reversal spans ``2·μ·N/k_s`` of seat
travel: longer under a larger load, as a rig shows.  ``k_s → ∞`` is the instant switch of a
rigid-plastic contact.  The history starts from the free spring, loaded to the first sample:
``λ_0 = +1`` if ``δ_0 < 0`` (compressed), ``−1`` if ``δ_0 > 0``, 0 at ``δ_0 = 0``.

``λ`` depends only on the sequence of deflections and normal forces, not on time: the model is
rate independent, as the friction law.  Nothing here imports Exudyn.

``k_s`` is not a catalogue value; :func:`identify_stick_stiffness` fits it to measured hanger
forces (the leaf-stack rig's outer loop in study 05), as the EPLS stiffnesses are fitted to the
outer loop of the seat force.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy.optimize import minimize_scalar

from ..errors import ExleafError
from ..validate import number


@dataclass(frozen=True)
class HangerFriction:
    """Coulomb friction at the hangers with elastic stick (see the module notes).

    Parameters
    ----------
    mu : float
        Friction coefficient between spring ends and hangers (> 0).
    stick_stiffness : float
        ``k_s`` [N/m]: change of the friction force per metre of seat travel while the ends
        stick (> 0); ``math.inf`` switches at once at every reversal.
    source : str
        Where the values come from.
    """

    mu: float
    stick_stiffness: float = math.inf
    source: str = ""

    def __post_init__(self):
        mu = number("hanger friction mu", self.mu)
        if not mu > 0:
            raise ExleafError(f"hanger friction mu must be > 0, got {mu}")
        ks = float(self.stick_stiffness) if self.stick_stiffness == math.inf else number("hanger stick_stiffness", self.stick_stiffness)
        if not ks > 0:
            raise ExleafError(f"hanger stick_stiffness must be > 0 N/m, got {ks}")
        object.__setattr__(self, "mu", mu)
        object.__setattr__(self, "stick_stiffness", ks)

    @classmethod
    def from_value(cls, value, where: str = "hanger_friction") -> "HangerFriction | None":
        """``mu`` (a number; instant switch), ``{"mu": ..., "stick_stiffness": ...}``, or 0/None."""
        if isinstance(value, HangerFriction):
            return value
        if value is None or (not isinstance(value, dict) and number(where, value) == 0.0):
            return None
        if isinstance(value, dict):
            unknown = set(value) - {"mu", "stick_stiffness", "source"}
            if unknown or "mu" not in value:
                raise ExleafError(
                    f"{where} needs 'mu' and may have 'stick_stiffness', 'source'" + (f"; unknown: {', '.join(sorted(unknown))}" if unknown else "")
                )
            return cls(value["mu"], value.get("stick_stiffness", math.inf), str(value.get("source", "")))
        return cls(number(where, value))

    def to_dict(self) -> dict:
        d = {"mu": self.mu, "source": self.source}
        if math.isfinite(self.stick_stiffness):
            d["stick_stiffness"] = self.stick_stiffness
        return d

    def utilisation(self, delta, normal_force) -> np.ndarray:
        """``λ`` per sample for a deflection history.

        Parameters
        ----------
        delta : array_like
            Seat deflection [m] in time order (compression negative).
        normal_force : array_like
            The hanger's normal force [N] per sample (>= 0 in compression; its magnitude is used).

        Returns
        -------
        ndarray
            Utilisation ``λ`` in ``[−1, 1]`` (+1: the ends sliding outwards).
        """
        d = np.atleast_1d(np.asarray(delta, dtype=float))
        n = np.abs(np.broadcast_to(np.asarray(normal_force, dtype=float), d.shape))
        lam = np.empty_like(d)
        if d.size == 0:
            return lam
        state = float(-np.sign(d[0]))
        lam[0] = state
        rigid = not math.isfinite(self.stick_stiffness)
        for i in range(1, d.size):
            step = d[i] - d[i - 1]
            if rigid:
                if step != 0.0:
                    state = -1.0 if step > 0 else 1.0
            elif step != 0.0:
                capacity = self.mu * n[i]
                state = -math.copysign(1.0, step) if capacity <= 0.0 else min(1.0, max(-1.0, state - self.stick_stiffness * step / capacity))
            lam[i] = state
        return lam

    def lean(self, delta, normal_force) -> np.ndarray:
        """Angle [rad] by which the force on the spring turns from the normal, positive towards
        the seat: ``−atan(λ·μ)`` (:meth:`exleaf.geometry.hanger.HangerGeometry.hanger_forces`)."""
        return -np.arctan(self.utilisation(delta, normal_force) * self.mu)


def identify_stick_stiffness(records, mu: float, bounds=(1e4, 1e10)) -> tuple[float, float]:
    """Fit ``k_s`` [N/m] to measured longitudinal hanger forces.

    Parameters
    ----------
    records : sequence of tuple
        ``(predict, measured)`` pairs: ``predict(friction)`` returns the modelled longitudinal
        forces [N] (any shape) with a :class:`HangerFriction`, ``measured`` the reference's.
    mu : float
        Friction coefficient (known, e.g. from the spring file).
    bounds : tuple of float
        Search range of ``k_s`` [N/m] (log-uniform).

    Returns
    -------
    (k_s, error) : tuple of float
        The stick stiffness and its normalised rms error (rms over the records / force range).
    """
    records = list(records)
    if not records:
        raise ExleafError("identify_stick_stiffness needs at least one record")
    lo, hi = (math.log10(number("k_s bound", b)) for b in bounds)
    if not lo < hi:
        raise ExleafError("k_s bounds must be increasing")

    def error(log_ks):
        fr = HangerFriction(mu, 10.0**log_ks)
        num = den = 0.0
        for predict, measured in records:
            m = np.asarray(measured, dtype=float)
            num += float(np.sum((np.asarray(predict(fr), dtype=float) - m) ** 2))
            den += m.size * float(np.ptp(m)) ** 2
        return math.sqrt(num / den)

    res = minimize_scalar(error, bounds=(lo, hi), method="bounded", options={"xatol": 1e-3})
    return float(10.0**res.x), float(res.fun)
