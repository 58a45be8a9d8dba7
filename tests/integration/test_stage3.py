"""Validation stage 3 end to end: the simplified suspension against its leaf-stack counterpart.

EPLS with continuous loaded length (curved envelopes, exponential transition) is identified on
the leaf stack's outer loop (seat force),
the hanger friction's stick stiffness on the same loop's longitudinal hanger forces; both are
then run on a random record neither has seen, in the Exudyn suspension, and every hanger force
must be within 5 % NRMSE of the leaf stack's (issue 7's stage-3 target).  The leaf stack's two runs
are read from the suspension study's cache when it holds the same records (the cache checks the
seat deflection), else run here; that the cached leaf stack is a fresh one is checked on the ladder's suspension rung
(``test_experiments_stages.py``).
"""

import numpy as np
import pytest

from exleaf.analysis.metrics import nrmse
from exleaf.analysis.signals import outer_loop, random_signal
from exleaf.fit.identify import identify
from exleaf.geometry.hanger_friction import HangerFriction, identify_stick_stiffness
from exleaf.laws.epls_variable import EPLSVariable
from exleaf.paths import data_dir, results_dir

pytestmark = pytest.mark.exudyn

RANGE = (-0.075, -0.015)
HANGER_SIGNALS = ("front_vertical", "rear_vertical", "front_longitudinal", "rear_longitudinal")


@pytest.mark.slow
def test_epls_hanger_forces_within_5pct_of_the_leaf_stack_on_a_random_record():
    from exleaf.descriptions.suspension import chassis_attachment_forces, connector_law, load_suspension
    from exleaf.experiments.suspension.references import fixed_reference
    from exleaf.exudyn.suspension import simulate_suspension
    from exleaf.geometry.stack import load_spring

    spec = load_suspension(data_dir() / "suspension" / "multileaf_rig.json")
    stack = data_dir() / "springs" / "multileaf.json"
    geo, layout = spec.spring.geometry, spec.spring.layout
    outer = outer_loop(*RANGE, period=2.0, cycles=2, fs=30.0)
    rnd = random_signal(*RANGE, duration=10.0, fs=20.0, cutoff=1.0, seed=1)
    cache = results_dir() / "simplified_suspension"
    ref_o, ref_r = (fixed_reference(name, sig, stack, layout, cache)[0] for name, sig in (("outer", outer), ("random", rnd)))

    t, x, F = (ref_o[c].to_numpy() for c in ("time", "seat_deflection", "seat_force"))
    # curved envelopes and the exponential transition (issue 12): seat force 0.4 % NRMSE on the
    # random record and every hanger force within 4.1 % (seed lines and the linear ramp: 2.0 % and 5.03 %)
    fit = {"envelope": "curve", "transition": "exponential"}
    p_fixed, _ = identify(t, x, F, "elastic-nonlinear", layout=layout, **fit)
    p_var, _ = identify(t, EPLSVariable(p_fixed, geo).xi(x), F, "elastic-nonlinear", layout=layout, **fit)
    mu = load_spring(str(stack)).hangers.contact.friction

    def predict(fr):
        hf = chassis_attachment_forces(geo, x, F, friction=fr)
        return np.concatenate([hf["front_longitudinal"], hf["rear_longitudinal"]])

    measured = np.concatenate([ref_o["front_longitudinal"], ref_o["rear_longitudinal"]])
    k_s, _ = identify_stick_stiffness([(predict, measured)], mu)

    law = connector_law(spec.spring, "epls_variable", p_var)
    df, _ = simulate_suspension(spec, law, rnd.time, rnd.displacement)
    split = chassis_attachment_forces(geo, df["seat_deflection"].to_numpy(), df["seat_force"].to_numpy(), friction=HangerFriction(mu, k_s))
    errors = {s: nrmse(ref_r[s].to_numpy(), split[s]) for s in HANGER_SIGNALS}
    assert max(errors.values()) <= 0.05, errors
    # without the stick (instant switch at reversals) the longitudinal forces miss
    instant = chassis_attachment_forces(geo, df["seat_deflection"].to_numpy(), df["seat_force"].to_numpy(), friction=mu)
    assert max(nrmse(ref_r[s].to_numpy(), instant[s]) for s in HANGER_SIGNALS[2:]) > 0.05
