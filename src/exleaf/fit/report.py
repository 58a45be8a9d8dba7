"""What an identification knows about its result, and how it says so.

Standard errors come from the least-squares Jacobian ``J`` of the force residual with
respect to the coordinates θ (:mod:`.coordinates`): ``cov(θ) = s²·(JᵀJ)⁻¹`` with
``s² = Σr² / (n − p)``, carried to each reported parameter by its gradient in θ.  A direction
of θ that the record does not move (a zero singular value of ``J``) gives an infinite
standard error to every parameter that depends on it.  A parameter is *not determined* when
its standard error exceeds :data:`UNDETERMINED` of its value.
"""

from __future__ import annotations

import json
import math
from dataclasses import asdict, dataclass, field

import numpy as np

#: relative standard error above which a parameter is reported as not determined by the record
UNDETERMINED = 0.5


def standard_errors(reported, theta, jac, residual) -> dict:
    """Standard error of each reported parameter (module docstring).

    Parameters
    ----------
    reported : callable
        ``theta -> {name: value}`` (:meth:`.coordinates.Coordinates.reported`).
    theta : numpy.ndarray
        Coordinates at the solution.
    jac : numpy.ndarray
        Jacobian of the residual [N per unit θ], shape ``(n, p)``.
    residual : numpy.ndarray
        Force residual at the solution [N].

    Returns
    -------
    dict
        ``{name: standard error}`` in the parameter's unit; ``inf`` where not determined.
    """
    n, p = jac.shape
    s2 = float(np.sum(residual**2)) / max(n - p, 1)
    _, sv, vt = np.linalg.svd(jac, full_matrices=False)
    keep = sv > sv.max() * 1e-10 if sv.size and sv.max() > 0 else np.zeros(sv.size, bool)
    base = reported(theta)
    grads = {name: np.zeros(p) for name in base}
    for i in range(p):
        h = 1e-6 * max(1.0, abs(theta[i]))
        up, dn = theta.copy(), theta.copy()
        up[i] += h
        dn[i] -= h
        vu, vd = reported(up), reported(dn)
        for name in base:
            grads[name][i] = (vu[name] - vd[name]) / (2 * h)
    out = {}
    for name, g in grads.items():
        proj = vt @ g  # gradient along the singular directions
        scale = 1e-9 * (np.linalg.norm(g) + 1e-300)
        if np.any(~keep & (np.abs(proj) > scale)):
            out[name] = math.inf
        else:
            out[name] = float(np.sqrt(s2 * np.sum((proj[keep] / sv[keep]) ** 2)))
    return out


@dataclass
class FitReport:
    """What the identification did and how well the result fits the record.

    Attributes
    ----------
    model : str
        Formulation identified.
    envelope, transition : str
        ``"line"`` or ``"curve"``; ``"linear"`` or ``"exponential"`` (elastic-nonlinear).
    parameters : dict
        Per parameter: ``value`` (final, SI), ``std_error`` (same unit; ``inf``: not
        determined), and for the loop features ``initial`` and ``method``.
    nrmse : float
        RMS force error of the final model on the record / force range.
    energy_error : float
        Relative error of the energy dissipated per cycle (:func:`exleaf.analysis.metrics.energy_error`;
        NaN without a complete cycle).
    rms_residual : float
        RMS force error [N].
    n_samples, n_turning_points, n_major_branches : int
        Record size and what was found in it.
    noise_displacement, noise_force : float
        Estimated sensor noise (standard deviation) [m] and [N] (:mod:`exleaf.fit.noise`).
    at_bound : list of str
        Parameters that ended on a bound of the model.
    refined : bool
        Whether the least-squares refinement ran and improved on the initial estimate.
    identified_range : dict
        ``{"displacement": [min, max], "force": [min, max]}`` [m, N] of the record: outside
        it a prediction is an extrapolation (``exleaf simulate`` warns).
    notes : list of str
        Anything the user should know (corrections made, weak features).
    settled : dict
        ``{name: rule}``: parameters the record does not determine, and the stated rule that
        gave them their value (:mod:`exleaf.fit.identify`); they are not reported as undetermined.
    """

    model: str
    envelope: str
    transition: str
    parameters: dict
    nrmse: float
    energy_error: float
    rms_residual: float
    n_samples: int
    n_turning_points: int
    n_major_branches: int
    noise_displacement: float
    noise_force: float
    at_bound: list
    refined: bool
    identified_range: dict = field(default_factory=dict)
    notes: list = field(default_factory=list)
    settled: dict = field(default_factory=dict)

    def undetermined(self) -> list[str]:
        """Parameters whose standard error exceeds :data:`UNDETERMINED` of their value and
        that no rule settled."""
        return [n for n, p in self.parameters.items() if not p["std_error"] <= UNDETERMINED * abs(p["value"]) and n not in self.settled]

    def warnings(self) -> list[str]:
        """One line per parameter at a bound or not determined by the record."""
        out = [
            f"{n} is at a bound of the model ({self.parameters[n]['value']:.6g}): the record pushes it to a limit; treat it as not identified"
            for n in self.at_bound
        ]
        for n in self.undetermined():
            if n not in self.at_bound:
                se = self.parameters[n]["std_error"]
                out.append(
                    f"{n} is not determined by the record (std error {'inf' if math.isinf(se) else f'{se:.3g}'} on {self.parameters[n]['value']:.6g})"
                )
        return out

    def to_dict(self) -> dict:
        """All fields, JSON-ready (an infinite standard error becomes ``null``)."""
        d = asdict(self)
        for p in d["parameters"].values():
            if not math.isfinite(p["std_error"]):
                p["std_error"] = None
        if not math.isfinite(d["energy_error"]):
            d["energy_error"] = None
        return d

    def report_json(self) -> str:
        """The ``--report`` file: ``nrmse``, ``energy_error``, ``noise``, ``parameters``
        (``value``, ``std_error``), ``at_bound`` and ``settled``; non-finite numbers as ``null``."""

        def finite(v):
            return v if math.isfinite(v) else None

        d = {
            "model": self.model,
            "envelope": self.envelope,
            "transition": self.transition,
            "nrmse": self.nrmse,
            "energy_error": finite(self.energy_error),
            "noise": {"displacement": self.noise_displacement, "force": self.noise_force},
            "parameters": {n: {"value": p["value"], "std_error": finite(p["std_error"])} for n, p in self.parameters.items()},
            "at_bound": list(self.at_bound),
            "settled": dict(self.settled),
            "warnings": self.warnings(),
        }
        return json.dumps(d, indent=2) + "\n"

    def summary(self) -> str:
        """The text report: fit quality with the energy error, parameters, warnings, notes."""
        energy = "n/a (no complete cycle)" if not math.isfinite(self.energy_error) else f"{100 * self.energy_error:+.1f} %"
        what = self.model + (f", {self.transition} transition" if self.model == "elastic-nonlinear" else "")
        lines = [
            f"{what}, {self.envelope} envelopes: NRMSE {100 * self.nrmse:.2f} % of force range "
            f"(rms {self.rms_residual:.4g} N), dissipated-energy error {energy}; "
            f"{self.n_samples} samples, {self.n_turning_points} turning points, "
            f"{self.n_major_branches} major branches",
            f"  noise: displacement {self.noise_displacement:.3g} m, force {self.noise_force:.3g} N",
        ]
        for name, p in self.parameters.items():
            se = p["std_error"]
            se_text = "inf" if math.isinf(se) else f"{se:.3g}"
            how = f"  (initial {p['initial']:.6g}; {p['method']})" if "method" in p else ""
            lines.append(f"  {name:26s} {p['value']:.6g} ± {se_text}{how}")
        lines += [f"  settled: {n}: {rule}" for n, rule in self.settled.items()]
        lines += [f"  warning: {w}" for w in self.warnings()]
        lines += [f"  note: {n}" for n in self.notes]
        return "\n".join(lines)
