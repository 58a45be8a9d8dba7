"""The high-fidelity leaf-stack rig (exleaf.geometry.stack, exleaf.exudyn.leafstack): checks against
beam theory, friction-free reversibility, the seed's two stiffness regimes, Eq. 3.8, statics,
and the error paths.  The Exudyn tests run the real static solver on coarse signals."""

from __future__ import annotations

import json
import subprocess
import sys

import numpy as np
import pytest

from exleaf.analysis.signals import outer_loop
from exleaf.errors import ExleafError
from exleaf.geometry.loaded_length import beam_stiffness, scale_stiffness
from exleaf.geometry.rig_layouts import get_layout, load_layouts
from exleaf.geometry.stack import Clamp, ContactLaw, Leaf, RigHangers, SpringStack, load_spring, spring_from_dict
from exleaf.params import TABLE_3_4, Layout
from exleaf.paths import data_dir

NORMAL = TABLE_3_4["normal"]


# ----------------------------------------------------------------------------- description


def test_shipped_springs_load_and_have_sources():
    for name in ("multileaf", "parabolic"):
        spec = load_spring(name)
        assert "plausible" in spec.source.lower()
        assert spec.working_range[0] < spec.working_range[1] <= 0
    assert len(load_spring("multileaf").leaves) >= 6
    assert all(lf.contact == "tip" for lf in load_spring("parabolic").leaves[1:])


def test_seven_layouts_include_table_3_4():
    layouts = load_layouts()
    assert len(layouts) == 7
    for name, lay in TABLE_3_4.items():
        assert layouts[name] == lay
    lengths = [lay.loaded_length for lay in layouts.values()]
    assert lengths == sorted(lengths)
    assert get_layout("0.5,0.4") == Layout(0.5, 0.4)
    with pytest.raises(ExleafError, match="unknown layout"):
        get_layout("pos9")


@pytest.mark.parametrize(
    "change, message",
    [
        (lambda d: d["leaves"][0].update(thickness=-0.01), "thickness"),
        (lambda d: d["leaves"][2].update(half_length=0.52), "whole number"),
        (lambda d: d["leaves"][3].update(half_length=0.65), "longer"),
        (lambda d: d.update(working_range=[-0.01, -0.08]), "working_range"),
        (lambda d: d.update(colour="red"), "unknown key"),
        (lambda d: d["leaves"][1].update(contact="glued"), "contact"),
        (lambda d: d["interleaf"].update(friction=-0.1), "friction"),
    ],
)
def test_bad_spring_descriptions_are_refused(change, message):
    d = json.loads((data_dir() / "springs" / "multileaf.json").read_text())
    change(d)
    with pytest.raises(ExleafError, match=message):
        spring_from_dict(d)


def test_thickness_profile_interpolates():
    lf = Leaf(half_length=0.5, width=0.09, thickness=[[0, 0.02], [0.1, 0.02], [0.5, 0.01]])
    assert lf.thickness_at(0.05) == 0.02
    assert lf.thickness_at(-0.3) == pytest.approx(0.015)


# ----------------------------------------------------------------------------- Exudyn rig


def _one_leaf(R=0.0):
    lf = Leaf(half_length=0.6, width=0.09, thickness=0.014)
    return SpringStack(
        "one leaf",
        (lf,),
        camber_radius=1e4,
        element_length=0.05,
        clamp=Clamp(0.0),
        hangers=RigHangers(R, ContactLaw(0.0, 1e10, 1e8)),
        working_range=(-0.01, -0.001),
    )


def _outer(spec, fs=1.0, cycles=2):
    sig = outer_loop(*spec.working_range, period=20.0, cycles=cycles, fs=fs)
    return sig.time, sig.displacement


@pytest.mark.exudyn
@pytest.mark.parametrize("layout", [TABLE_3_4["normal"], TABLE_3_4["min"], Layout(0.53, 0.30)])
def test_one_leaf_on_knife_edges_matches_beam_theory(layout):
    from exleaf.exudyn.leafstack_run import run_rig

    spec = _one_leaf()
    t = np.linspace(0.0, 1.0, 6)
    df = run_rig(spec, layout, t, -0.004 * t)
    k_model = np.polyfit(df["displacement"], df["force"], 1)[0]
    EI = spec.material.E * 0.09 * 0.014**3 / 12.0
    k_beam = abs(beam_stiffness(layout.a, layout.b, EI))
    assert k_model == pytest.approx(k_beam, rel=0.02)
    # supports stay where the layout puts them (knife edges)
    assert np.allclose(df["front_contact_x"], layout.a, atol=1e-4)
    assert np.allclose(df["rear_contact_x"], -layout.b, atol=1e-4)


@pytest.fixture(scope="module")
def multileaf_outer():
    """The committed reference record's run: multileaf, normal layout, outer loop (~15 s)."""
    from exleaf.exudyn.leafstack_run import run_named

    return run_named("multileaf", "normal", "outer", return_info=True)


@pytest.mark.exudyn
@pytest.mark.slow
def test_committed_reference_record_is_reproduced(multileaf_outer):
    from exleaf.io import read_record

    df, _ = multileaf_outer
    ref = read_record(data_dir() / "rig" / "multileaf_normal_outer.csv")
    assert list(ref.columns) == list(df.columns)
    assert np.allclose(ref["force"], df["force"], rtol=0, atol=1e-6 * np.ptp(df["force"]))


@pytest.mark.exudyn
@pytest.mark.slow
def test_multileaf_two_stiffness_regimes_and_wide_loop(multileaf_outer):
    from exleaf.analysis.loop_metrics import branch_slopes, loop_width

    df, info = multileaf_outer
    width, F_mean = loop_width(df["displacement"], df["force"])
    assert F_mean < 0 and width >= 0.10 * abs(F_mean)
    s = branch_slopes(df["displacement"], df["force"])
    # after each reversal the stack sticks (solid beam), then slips (layered beam)
    assert s["solid_unload"] >= 2.0 * s["layered_unload"]
    assert s["solid_load"] >= 2.0 * s["layered_load"]
    assert s["layered_load"] > s["layered_unload"] > 0
    assert info["ode2_coordinates"] > 300 and info["contact_stations"] >= 50


@pytest.mark.exudyn
@pytest.mark.slow
def test_rig_statics_seat_force_balances_hanger_forces(multileaf_outer):
    df, _ = multileaf_outer
    # the seat force comes from Exudyn's constraint reaction, the hanger forces from the contact
    # functions: two independent paths
    resid = df["force"] + df["front_force_y"] + df["rear_force_y"]
    assert np.max(np.abs(resid)) < 1e-3 * np.max(np.abs(df["force"]))
    # no net longitudinal force either (the seat is not held in x... only through the clamp)
    assert np.all(df["front_contact_x"] > 0) and np.all(df["rear_contact_x"] < 0)
    assert np.allclose(df["loaded_length"], df["front_contact_x"] - df["rear_contact_x"])


@pytest.mark.slow
@pytest.mark.exudyn
def test_no_friction_no_hysteresis():
    from exleaf.analysis.loop_metrics import loop_area
    from exleaf.exudyn.leafstack_run import run_rig

    spec = load_spring("multileaf").with_interleaf_friction(0.0)
    t, x = _outer(spec, fs=1.0)
    df = run_rig(spec, NORMAL, t, x, friction=0.0)
    dF = df["force"].max() - df["force"].min()
    dx = df["displacement"].max() - df["displacement"].min()
    assert abs(loop_area(df["displacement"], df["force"])) < 0.005 * dF * dx


@pytest.mark.exudyn
@pytest.mark.slow
def test_parabolic_loop_narrower_than_multileaf(multileaf_outer):
    from exleaf.analysis.loop_metrics import loop_width
    from exleaf.exudyn.leafstack_run import run_rig

    spec = load_spring("parabolic")
    t, x = _outer(spec, fs=2.0)
    dp = run_rig(spec, NORMAL, t, x)
    wp, Fp = loop_width(dp["displacement"], dp["force"])
    dm, _ = multileaf_outer
    wm, Fm = loop_width(dm["displacement"], dm["force"])
    assert wp / abs(Fp) <= (wm / abs(Fm)) / 3.0


@pytest.fixture(scope="module")
def knife_edge_stiffness():
    """The multileaf spring's secant stiffness [N/m] on knife edges (hanger radius 0), one outer
    cycle, by layout name: each layout's rig run once per module (``normal`` serves two tests)."""
    from exleaf.analysis.loop_metrics import secant_stiffness
    from exleaf.exudyn.leafstack_run import run_rig

    spec = load_spring("multileaf")
    t, x = _outer(spec, fs=1.0, cycles=1)
    runs = {}

    def stiffness(name: str) -> float:
        if name not in runs:
            df = run_rig(spec, TABLE_3_4[name], t, x, hanger_radius=0.0)
            runs[name] = secant_stiffness(df["displacement"], df["force"])
        return runs[name]

    return stiffness


@pytest.mark.exudyn
@pytest.mark.slow
def test_layout_stiffness_follows_eq_3_8_on_knife_edges(knife_edge_stiffness):
    k = {name: knife_edge_stiffness(name) for name in ("normal", "pos3", "pos5")}
    assert k["pos3"] > k["normal"] > k["pos5"]
    for name in ("pos3", "pos5"):
        predicted = scale_stiffness(k["normal"], NORMAL, TABLE_3_4[name])
        assert k[name] == pytest.approx(predicted, rel=0.10)


@pytest.mark.exudyn
@pytest.mark.slow
def test_short_layout_stiffness_lies_between_the_clamped_stack_beams(knife_edge_stiffness):
    """At min the multi-leaf spring misses Eq. 3.8 (issue 4, study 00); beam theory of the
    clamped, graduated stack brackets it: layered (leaves sliding) below, solid (stuck) above."""
    from exleaf.geometry.beam import layered_bending_stiffness, solid_bending_stiffness
    from exleaf.geometry.loaded_length import scale_stiffness_clamped_stack

    spec = load_spring("multileaf")
    k = {name: knife_edge_stiffness(name) for name in ("normal", "min")}
    c, E = spec.clamp.half_length, spec.material.E
    layered, solid = (
        scale_stiffness_clamped_stack(k["normal"], NORMAL, TABLE_3_4["min"], EI(spec.leaves, E), c)
        for EI in (layered_bending_stiffness, solid_bending_stiffness)
    )
    assert layered < k["min"] < solid
    assert k["min"] == pytest.approx(layered, rel=0.05)
    assert k["min"] > 1.10 * scale_stiffness(k["normal"], NORMAL, TABLE_3_4["min"])  # Eq. 3.8 misses


@pytest.mark.exudyn
@pytest.mark.slow
def test_rate_does_not_matter_quasi_static():
    """outer_f10 runs ten times faster and, as named_signal builds it, with ten times as many
    samples per cycle: the same loop at equal phase means neither rate nor step size matters."""
    from exleaf.analysis.signals import named_signal
    from exleaf.exudyn.leafstack_run import run_rig

    spec = load_spring("parabolic")
    slow = named_signal("outer", *spec.working_range, fs=1.0)
    fast = named_signal("outer_f10", *spec.working_range, fs=1.0)
    a = run_rig(spec, NORMAL, slow.time, slow.displacement)
    b = run_rig(spec, NORMAL, fast.time, fast.displacement)
    F_b = np.interp(a["time"] / 10.0, b["time"], b["force"])
    assert np.max(np.abs(F_b - a["force"])) < 0.01 * np.ptp(a["force"])


@pytest.mark.exudyn
@pytest.mark.slow
def test_non_convergence_names_the_load_step():
    from exleaf.exudyn.leafstack_run import run_rig

    spec = load_spring("parabolic")
    t = np.arange(8.0)
    x = np.array([-0.01, -0.02, -0.03, -0.6, -0.6, -0.6, -0.6, -0.6])  # a 570 mm jump
    with pytest.raises(ExleafError, match=r"load step \d+"):
        run_rig(spec, NORMAL, t, x)


@pytest.mark.exudyn
def test_noise_and_sample_rate():
    from dataclasses import replace

    from exleaf.exudyn.leafstack_run import run_rig

    spec = replace(_one_leaf(), element_length=0.15)  # a coarse beam: the noise does not care
    t = np.linspace(0.0, 2.0, 5)
    clean = run_rig(spec, NORMAL, t, -0.002 * t, sample_rate=100.0)
    n = len(clean)
    assert n == 201 and np.allclose(np.diff(clean["time"]), 0.01)
    noisy = run_rig(spec, NORMAL, t, -0.002 * t, sample_rate=100.0, noise=(5.0, 1e-5), seed=3)
    dF, dx = noisy["force"] - clean["force"], noisy["displacement"] - clean["displacement"]
    # 201 samples estimate a standard deviation to 5 % (1 sigma), so 20 % is four sigma;
    # the mean of the noise is zero to within four standard errors
    assert np.std(dF) == pytest.approx(5.0, rel=0.2) and abs(np.mean(dF)) < 4 * 5.0 / np.sqrt(n)
    assert np.std(dx) == pytest.approx(1e-5, rel=0.2) and abs(np.mean(dx)) < 4 * 1e-5 / np.sqrt(n)
    assert abs(np.corrcoef(dF, dx)[0, 1]) < 4 / np.sqrt(n)  # two independent sensors


def test_rig_rejects_bad_signal():
    from exleaf.exudyn.leafstack_run import run_rig

    with pytest.raises(ExleafError, match="increase"):
        run_rig(_one_leaf(), NORMAL, [0.0, 0.0, 1.0], [0.0, -0.001, -0.002])
    with pytest.raises(ExleafError, match="hanger radius"):
        run_rig(_one_leaf(), NORMAL, [0.0, 1.0], [0.0, -0.001], hanger_radius=-1.0)


def test_cli_unknown_spring_is_one_line_and_writes_nothing(tmp_path):
    out = tmp_path / "out.csv"
    r = subprocess.run([sys.executable, "-m", "exleaf.cli", "rig", "nonesuch", "-o", str(out)], capture_output=True, text=True)
    assert r.returncode == 2
    assert r.stderr.strip().count("\n") == 0 and "spring not found" in r.stderr
    assert not out.exists()


def test_spring_description_does_not_import_exudyn():
    code = "import sys, exleaf.geometry.stack, exleaf.geometry.rig_layouts; sys.exit('exudyn' in sys.modules)"
    assert subprocess.run([sys.executable, "-c", code]).returncode == 0


@pytest.mark.slow
@pytest.mark.exudyn
def test_cli_writes_a_rig_record(tmp_path):
    from exleaf.exudyn.leafstack_run import COLUMNS
    from exleaf.io import read_record

    out = tmp_path / "rec.csv"
    r = subprocess.run(
        [
            sys.executable,
            "-m",
            "exleaf.cli",
            "rig",
            "parabolic",
            "--layout",
            "pos3",
            "--signal",
            "outer",
            "--sample-rate",
            "1",
            "--noise",
            "-o",
            str(out),
        ],
        capture_output=True,
        text=True,
    )
    assert r.returncode == 0, r.stderr
    df = read_record(out, columns=COLUMNS)
    assert len(df) == 41 and df["force"].max() < 0
    assert df["front_contact_x"].iloc[0] == pytest.approx(TABLE_3_4["pos3"].a, abs=2e-3)
