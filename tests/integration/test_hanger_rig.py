"""The hanger module against the high-fidelity leaf-stack rig (Exudyn): contact motion and nip preload."""

import math

import numpy as np
import pytest

from exleaf.exudyn.leafstack import build_rig
from exleaf.exudyn.leafstack_run import run_rig, settle
from exleaf.geometry.hanger import HangerProfile, Hangers
from exleaf.geometry.hanger_files import geometry_for_spring, load_hangers
from exleaf.geometry.stack import load_spring
from exleaf.params import TABLE_3_4
from exleaf.paths import data_dir

pytestmark = pytest.mark.exudyn

DATA = data_dir() / "hangers"
NORMAL = TABLE_3_4["normal"]


@pytest.mark.slow
def test_contact_points_against_the_leaf_stack_rig():
    """The module's contact motion against the rig's, on a monotone compression of the multi-leaf
    spring: knife edges keep their contact points; on 100 mm arcs the contacts roll inwards by
    what the stack-beam geometry predicts."""
    spec = load_spring("multileaf")
    x = np.linspace(0.0, spec.working_range[0], 9)
    t = np.arange(x.size, dtype=float)
    knife = run_rig(spec, NORMAL, t, x, hanger_radius=0.0)
    np.testing.assert_allclose(knife["front_contact_x"], NORMAL.a, atol=2e-4)
    np.testing.assert_allclose(knife["rear_contact_x"], -NORMAL.b, atol=2e-4)
    rig = run_rig(spec, NORMAL, t, x, hanger_radius=0.1)
    g = geometry_for_spring(spec, load_hangers(DATA / "arc_R100_normal.json"))
    a, b = g.spans(x)
    for rig_shift, module_shift in ((rig["front_contact_x"] - NORMAL.a, a - NORMAL.a), (-rig["rear_contact_x"] - NORMAL.b, b - NORMAL.b)):
        rig_shift = rig_shift.to_numpy()
        assert abs(rig_shift[0]) < 2e-4 and np.all(rig_shift[1:] < 0)  # rolls inwards
        print("module - rig contact shift [mm]:", np.round(1e3 * (module_shift - rig_shift), 2))
        assert np.max(np.abs(module_shift - rig_shift)) <= 0.15 * np.max(np.abs(rig_shift))


def test_nip_preload_matches_the_settled_leaf_stack():
    """The assembled multi-leaf spring's end slopes (Exudyn, nip preload settled) against the
    hanger module's free slopes: built arc plus nip preload."""
    spec = load_spring("multileaf")
    lay = TABLE_3_4["normal"]
    rig = build_rig(spec, lay, 0.04, None)
    settle(rig)
    arc = HangerProfile("arc", 0.04)
    predicted = geometry_for_spring(spec, Hangers(lay, arc, arc, source="test")).free_slopes
    for name, span, pred in (("front", lay.a, predicted[0]), ("rear", lay.b, predicted[1])):
        q = np.asarray(rig.hangers[name].q_prev).reshape(-1, 4)  # NodePoint2DSlope1: x, y, x', y'
        order = np.argsort(np.abs(q[:, 0]))
        settled = np.interp(span, np.abs(q[order, 0]), np.arctan(np.abs(q[order, 3] / q[order, 2])))
        built = math.asin(span / spec.camber_radius)
        assert settled - built > 0.03  # the nip steepens the ends by ~2.3°
        assert abs(pred - settled) < 0.1 * (settled - built)
