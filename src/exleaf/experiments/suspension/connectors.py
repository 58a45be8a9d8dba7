"""The connector laws of the suspension and vehicle rungs, fitted to a reference loop.

Every connector kind is fitted to the same outer loop as a user would do it: EPLS identified
on the deflection (fixed loaded length) and on ``ξ = s(x)·x`` (continuous loaded length), a
rate-independent turning-point network, and the baselines: the linear spring-damper and Exudyn's
native friction spring (:func:`exleaf.experiments.baselines.fit_native_friction`); the hanger
friction's stick stiffness is fitted to the reference's longitudinal hanger forces.  Two kinds
also see signal 1's minor loops: the second network, and the Masing law
(:mod:`exleaf.laws.masing`: the fixed-length EPLS band, a reversal curve fitted to the outer
loop and signal 1, return-point memory), whose small cycles are the leaf stack's.
"""

from __future__ import annotations

import numpy as np

from ...analysis.metrics import nrmse
from ...descriptions.suspension import chassis_attachment_forces, connector_law
from ...fit.identify import identify
from ...fit.linear import fit_linear_spring_damper
from ...fit.reversal import identify_reversal
from ...fit.training import TrainingOptions, seed_spread, train_network
from ...geometry.hanger_friction import HangerFriction, identify_stick_stiffness
from ...laws.epls_variable import EPLSVariable
from ...laws.friction import FrictionParams
from ...laws.masing import MasingParams
from ...laws.registry import make_law
from ...params import params_to_json
from ..baselines import FRICTION, fit_native_friction
from ..seeds import spread_case, spread_metrics

#: EPLS model identified for the EPLS connectors, with curved envelopes and the exponential
#: transition (on the stage-3 check they bring the random record's seat force from 2.0 %
#: to 0.4 % NRMSE and every hanger force within 4.1 %).
MODEL = "elastic-nonlinear"
FIT = {"envelope": "curve", "transition": "exponential"}
#: The network connectors' kind and architecture, and the reference records each is trained on.
NETWORK = {"kind": "rate-independent", "architecture": "3-15-1"}
NETWORK_RECORDS = {"network": ("outer",), "network2": ("outer", "signal1")}
#: The records the Masing law's reversal curve is fitted to (its band is the fixed-length EPLS's).
MASING_RECORDS = ("outer", "signal1")


def train_turning_point_network(records, seed: int = 0, restarts: int = 3, max_samples: int | None = None):
    """A rate-independent 3-15-1 network trained on ``records``; returns ``(law, report)``."""
    extra = {} if max_samples is None else {"max_samples": max_samples}
    return train_network(records, options=TrainingOptions(seed=seed, restarts=restarts, **extra), **NETWORK)


def _arrays(ref, name):
    return (ref["time"].to_numpy(), ref["seat_deflection"].to_numpy(), ref["seat_force"].to_numpy(), name)


def build_connectors(spec, ref_outer, ref_signal1, kinds):
    """Fit every connector kind in ``kinds`` to the reference's outer loop (``network2`` and
    ``masing`` also to signal 1).

    Returns
    -------
    laws : dict
        kind -> force law.
    fits : dict
        kind -> seat-force NRMSE on the outer loop.
    notes : dict
        kind -> why a network is missing.
    params : dict
        kind -> EPLSParams, MasingParams, LinearParams or FrictionParams of ``epls``,
        ``epls_variable``, ``masing``, ``linear``, ``exudyn-friction``.
    """
    t, x, F, _ = _arrays(ref_outer, "outer")
    layout = spec.spring.layout
    laws, notes, fits, params = {}, {}, {}, {}
    p_fixed, rep = identify(t, x, F, MODEL, layout=layout, **FIT, source="identified on the leaf-stack outer loop, fixed loaded length (study 05)")
    if "epls" in kinds:
        laws["epls"], fits["epls"], params["epls"] = connector_law(spec.spring, "epls", p_fixed), rep.nrmse, p_fixed
    if "epls_variable" in kinds:
        xi = EPLSVariable(p_fixed, spec.spring.geometry).xi(x)
        p_var, rep_v = identify(t, xi, F, MODEL, layout=layout, **FIT, source="identified on xi = s(x) x of the leaf-stack outer loop (study 05)")
        laws["epls_variable"] = connector_law(spec.spring, "epls_variable", p_var)
        fits["epls_variable"], params["epls_variable"] = rep_v.nrmse, p_var
    refs = {"outer": ref_outer, "signal1": ref_signal1}
    if "masing" in kinds:
        records = [(refs[n]["seat_deflection"].to_numpy(), refs[n]["seat_force"].to_numpy()) for n in MASING_RECORDS]
        params["masing"], _fit = identify_reversal(
            p_fixed,
            records,
            source="band: the fixed-length EPLS of the leaf-stack outer loop; reversal curve "
            "fitted to the leaf stack's outer loop and signal 1 (study 05)",
        )
        laws["masing"] = make_law(params["masing"])
        fits["masing"] = nrmse(F, laws["masing"].simulate(x, t))
    for kind in ("network", "network2"):
        if kind not in kinds:
            continue
        try:
            laws[kind], _rep = train_turning_point_network([_arrays(refs[n], n) for n in NETWORK_RECORDS[kind]])
            fits[kind] = nrmse(F, laws[kind].simulate(x, t))
        except Exception as e:  # the network part is optional: say why it is missing
            notes[kind] = f"not trained: {e}"
    if "linear" in kinds:
        params["linear"] = fit_linear_spring_damper(t, x, F, layout, "least squares F = k x + c v on the leaf-stack outer loop (study 05)")
        laws["linear"] = connector_law(spec.spring, "linear", params["linear"])
        fits["linear"] = nrmse(F, laws["linear"].simulate(x, t))
    if FRICTION in kinds:
        _, params[FRICTION], fits[FRICTION] = fit_native_friction(t, x, F, "exleaf.fit.friction on the leaf-stack outer loop (study 05)")
        laws[FRICTION] = connector_law(spec.spring, FRICTION, params[FRICTION])
    return laws, fits, notes, params


def parameter_files(params: dict) -> dict:
    """``{"params_<kind>.json": text}`` of fitted parameters."""
    return {f"params_{kind}.json": p.to_json() if isinstance(p, (MasingParams, FrictionParams)) else params_to_json(p) for kind, p in params.items()}


def fit_hanger_friction(geometry, ref, mu: float):
    """Hanger friction whose stick stiffness fits the reference's outer-loop longitudinal
    hanger forces, split from the reference's own seat force (measured data only).

    Returns ``(HangerFriction, fit NRMSE)``.
    """
    d, F = ref["seat_deflection"].to_numpy(), ref["seat_force"].to_numpy()

    def predict(fr):
        hf = chassis_attachment_forces(geometry, d, F, friction=fr)
        return np.concatenate([hf["front_longitudinal"], hf["rear_longitudinal"]])

    measured = np.concatenate([ref["front_longitudinal"].to_numpy(), ref["rear_longitudinal"].to_numpy()])
    k_s, err = identify_stick_stiffness([(predict, measured)], mu)
    fr = HangerFriction(
        mu,
        k_s,
        source="mu from data/springs/multileaf.json; stick stiffness fitted to the leaf stack's outer-loop longitudinal hanger forces (study 05)",
    )
    return fr, err


def network_seed_spread(refs, kinds, seeds, references, target: str = "network2") -> dict:
    """The network connectors of ``kinds`` trained with each seed, judged on the random record.

    Each is the connector's law (:func:`train_turning_point_network`, the seed changed) run
    on the reference's random-record deflection, as the fixed-chassis suspension gives it;
    the NRMSE is of the seat force.

    Parameters
    ----------
    refs : dict
        Reference frames ``outer``, ``signal1`` and ``random``.
    kinds : sequence of str
        Of :data:`NETWORK_RECORDS`.
    seeds : sequence of int
    references : dict
        ``{label: NRMSE}`` of the EPLS connectors' seat force on the random record.
    target : str
        The kind that carries the target (trained on a minor-loop record too).

    Returns
    -------
    dict
        :func:`exleaf.experiments.seeds.spread_metrics`, one case per kind.
    """
    cases = {}
    for kind in kinds:
        spread = seed_spread(
            [_arrays(refs[n], n) for n in NETWORK_RECORDS[kind]], _arrays(refs["random"], "random"), seeds, TrainingOptions(restarts=3), **NETWORK
        )
        cases[kind] = spread_case(
            spread,
            "leaf stack, study 05 suspension",
            "{kind} {architecture}".format(**NETWORK),
            NETWORK_RECORDS[kind],
            "random, seat force",
            references,
            kind == target,
        )
    return spread_metrics(cases)
