"""The rigid-clamp factor of the effective-length law against the leaf-stack rig's own clamp.

One uniform leaf, the rig's clamp (every node within its half length held in position and
slope), knife-edge hangers and no friction: beam theory makes each side a cantilever from the
clamp edge, so the whole clamp is inactive (``exleaf.geometry.layout_law.RIGID_CLAMP_FACTOR`` = 1).
"""

import numpy as np
import pytest

from exleaf.exudyn.leafstack_run import run_rig
from exleaf.geometry.layout_law import RIGID_CLAMP_FACTOR, LayoutLaw
from exleaf.geometry.rig_layouts import load_layouts
from exleaf.geometry.stack import Clamp, ContactLaw, Leaf, RigHangers, SpringStack

pytestmark = pytest.mark.exudyn


def rig_stiffness(spec, layout):
    t = np.linspace(0.0, 1.0, 6)
    df = run_rig(spec, layout, t, -0.004 * t)
    return float(np.polyfit(df["displacement"], df["force"], 1)[0])


def test_one_clamped_leaf_scales_as_the_whole_clamp_inactive():
    leaf = Leaf(half_length=0.6, width=0.09, thickness=0.014)
    spec = SpringStack(
        "one clamped leaf",
        (leaf,),
        camber_radius=1e4,
        clamp=Clamp(0.05),
        hangers=RigHangers(0.0, ContactLaw(0.0, 1e10, 1e8)),
        working_range=(-0.01, -0.001),
    )
    layouts = load_layouts()
    normal = layouts["normal"]
    k = {n: rig_stiffness(spec, layouts[n]) for n in ("normal", "min", "pos5")}
    # two cantilevers from the clamp edges, 3EI(1/a_e³ + 1/b_e³): the rig's clamp is that rigid
    EI = spec.material.E * leaf.width * leaf.thickness**3 / 12.0
    a_e, b_e = layouts["min"].a - 0.05, layouts["min"].b - 0.05
    assert k["min"] == pytest.approx(3.0 * EI * (a_e**-3 + b_e**-3), rel=1e-3)
    assert RIGID_CLAMP_FACTOR == 1.0
    whole, half = (LayoutLaw("effective-length", clamp_length=0.1, factor=f) for f in (1.0, 0.5))
    for n in ("min", "pos5"):
        measured = k[n] / k["normal"]
        assert whole.scale(normal, layouts[n]) == pytest.approx(measured, rel=0.006)
        assert abs(whole.scale(normal, layouts[n]) / measured - 1) < abs(half.scale(normal, layouts[n]) / measured - 1)
