"""Network laws in Exudyn through the generic leaf-spring connector equal the core laws."""

import numpy as np
import pytest

from exleaf.analysis.signals import signal1
from exleaf.fit.training import Record, TrainingOptions, train_network
from exleaf.laws import EPLS
from exleaf.params import EPLSParams

exudyn_rig = pytest.importorskip("exleaf.exudyn.rig")

pytestmark = pytest.mark.exudyn


@pytest.fixture(scope="module")
def record():
    sig = signal1([-0.07, -0.05], [0.006, 0.015], period=6.0, cycles=1, fs=10.0)
    law = EPLS(EPLSParams("elastic-nonlinear", k=2.6e6, k_L=1.0e6, k_UL=0.8e6, yield_fraction=0.88))
    return Record(sig.time, sig.displacement, law.simulate(sig.displacement), "signal1")


@pytest.fixture(scope="module")
def trained(record):
    opts = TrainingOptions(seed=0, restarts=2, max_epochs=80)
    return {
        kind: train_network([record], kind, arch, opts)[0]
        for kind, arch in (("velocity", "2-6-1"), ("rate-independent", "3-8-1"), ("recurrent", "3-4-4-1"))
    }


@pytest.mark.parametrize("kind", ["velocity", "rate-independent", "recurrent"])
@pytest.mark.parametrize("solver", ["static", "dynamic"])
def test_connector_force_equals_core_force(trained, record, kind, solver):
    law = trained[kind]
    F_core = law.simulate(record.displacement, record.time)
    F_exu = exudyn_rig.simulate_record(law, record.time, record.displacement, solver=solver)
    assert np.max(np.abs(F_exu - F_core)) <= 1e-6 * np.max(np.abs(F_core))
    # and the network is a spring, not noise: it follows the record it was trained on
    assert np.sqrt(np.mean((F_core - record.force) ** 2)) < 0.1 * np.ptp(record.force)


def test_velocity_input_in_exudyn_uses_record_times(trained, record):
    # the same displacement path at twice the rate: the rate-dependent network must change,
    # in Exudyn as in the core law
    law = trained["velocity"]
    t2 = record.time / 2.0
    F_exu = exudyn_rig.simulate_record(law, t2, record.displacement)
    F_core = law.simulate(record.displacement, t2)
    assert np.max(np.abs(F_exu - F_core)) <= 1e-6 * np.max(np.abs(F_core))
    assert np.max(np.abs(F_core - law.simulate(record.displacement, record.time))) > 1e-3 * np.ptp(F_core)
