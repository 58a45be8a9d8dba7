"""Layout laws (exleaf.geometry.layout_law): the four kinds, their file form, calibration and refusals."""

import argparse
import json
from dataclasses import replace

import numpy as np
import pytest

from exleaf.commands.layout_options import add_layout_options, apply_layout_law, record_layouts
from exleaf.errors import ExleafError
from exleaf.fit.layout_calibration import calibrate_layout_law
from exleaf.geometry.beam import layered_bending_stiffness, tip_coupled_stiffness
from exleaf.geometry.layout import Layout
from exleaf.geometry.layout_law import LayoutLaw, layout_law_from_dict
from exleaf.geometry.leaf_taper import taper_from_dict, taper_of_spring
from exleaf.geometry.loaded_length import (
    beam_stiffness,
    cantilever_compliance,
    leaf_graduation_factor,
    scale_stiffness,
    scale_stiffness_clamped_stack,
)
from exleaf.geometry.stack import load_spring
from exleaf.laws import EPLS, make_law
from exleaf.laws.epls_variable import EPLSVariable
from exleaf.params import TABLE_3_4, EPLSParams, load_params, params_from_dict, params_to_json
from exleaf.paths import data_dir

NORMAL, MIN, POS5 = TABLE_3_4["normal"], TABLE_3_4["min"], TABLE_3_4["pos5"]
PARAMS = EPLSParams("elastic-linear", k=2.0e6, k_L=0.8e6, k_UL=0.7e6, layout=NORMAL)


def test_eq38_law_is_the_seeds_worked_example():
    law = LayoutLaw()
    ratio = law.scale(Layout(2.0, 1.0), Layout(4.0, 2.0))
    assert ratio == pytest.approx(beam_stiffness(4.0, 2.0, 1.0) / beam_stiffness(2.0, 1.0, 1.0), rel=1e-12)
    assert law.scale(NORMAL, MIN) == scale_stiffness(1.0, NORMAL, MIN)
    assert PARAMS.with_layout(MIN).k_L == pytest.approx(0.8e6 * scale_stiffness(1.0, NORMAL, MIN), rel=1e-15)


def test_effective_length_is_eq38_on_spans_shortened_by_half_the_ineffective_length_each():
    law = LayoutLaw("effective-length", clamp_length=0.1)
    assert law.factor == 1.0 and law.inactive == pytest.approx(0.1)  # a rigid clamp: all of it inactive
    a1, b1, a2, b2 = NORMAL.a - 0.05, NORMAL.b - 0.05, MIN.a - 0.05, MIN.b - 0.05
    assert law.scale(NORMAL, MIN) == pytest.approx(scale_stiffness(1.0, Layout(a1, b1), Layout(a2, b2)), rel=1e-12)
    # stiffer at the short layout than Eq. 3.8, and no factor is Eq. 3.8 itself
    assert law.scale(NORMAL, MIN) > LayoutLaw().scale(NORMAL, MIN)
    assert LayoutLaw("effective-length", clamp_length=0.1, factor=0.0).scale(NORMAL, MIN) == pytest.approx(LayoutLaw().scale(NORMAL, MIN), rel=1e-12)


LEAVES = (0.6, 0.6, 0.5, 0.4, 0.3, 0.2)


def test_leaf_graduation_factor_counts_the_leaves_that_reach_each_hanger():
    # 0.45 m: the second and third leaves reach it (n_f = 2 of n = 6); 0.55 m: only the second
    assert leaf_graduation_factor(0.45, LEAVES) == pytest.approx((3 * 2 + 2 * 4) / 18)
    assert leaf_graduation_factor(np.array([0.55, 0.7]), LEAVES) == pytest.approx([(3 + 2 * 5) / 18, 2 / 3])
    assert leaf_graduation_factor(0.45, (0.6,)) == pytest.approx(2 / 3)
    # a leaf that ends at the support carries nothing there: graduated, like the master
    assert leaf_graduation_factor(0.5, (0.6, 0.6, 0.5)) == pytest.approx((3 * 1 + 2 * 2) / 9)


def test_graduated_effective_length_weights_each_side_by_its_graduation_factor():
    graduated = LayoutLaw("effective-length", clamp_length=0.1, leaf_half_lengths=LEAVES)
    plain = LayoutLaw("effective-length", clamp_length=0.1)
    # both hangers beyond the same leaves: the factor cancels and the law is Eq. 3.8 on effective spans
    assert graduated.scale(Layout(0.52, 0.51), Layout(0.55, 0.53)) == pytest.approx(plain.scale(Layout(0.52, 0.51), Layout(0.55, 0.53)), rel=1e-12)
    # the hand-worked pinned beam: side compliances b²a³/G(a) and a²b³/G(b) over L²
    a, b, g_a, g_b = MIN.a - 0.05, MIN.b - 0.05, (3 * 2 + 2 * 4) / 18, (3 * 3 + 2 * 3) / 18
    assert graduated.stiffness(MIN.a, MIN.b) == pytest.approx((a + b) ** 2 / (b * b * a**3 / g_a + a * a * b**3 / g_b))
    # more leaves reach the hangers at min than at normal: stiffer than the clamp alone predicts
    assert graduated.scale(NORMAL, MIN) > 1.05 * plain.scale(NORMAL, MIN)
    assert layout_law_from_dict(graduated.to_dict()) == graduated
    assert graduated.to_dict()["leaf_half_lengths"] == list(LEAVES)


def test_clamped_stack_law_is_the_beam_theory_of_the_stack():
    spec = load_spring("multileaf")
    EI = layered_bending_stiffness(spec.leaves, spec.material.E)
    law = LayoutLaw("clamped-stack", stack="multileaf")
    ends = [lf.half_length for lf in spec.leaves]
    assert law.scale(NORMAL, MIN) == pytest.approx(
        scale_stiffness_clamped_stack(1.0, NORMAL, MIN, EI, spec.clamp.half_length, breaks=ends), rel=1e-12
    )
    # the tabulated form for continuous spans agrees with the exact one (a few 1e-5 with 11 leaves:
    # EI(s) steps at every leaf tip, which the cubic table smooths over)
    assert law.ratio(np.array([MIN.a]), np.array([MIN.b]), NORMAL)[0] == pytest.approx(law.scale(NORMAL, MIN), rel=1e-4)
    # a tip-coupled (parabolic) stack has its own beam: coupled cantilevers, not the layered EI(s)
    tapered = load_spring("parabolic")
    parabolic = LayoutLaw("clamped-stack", stack="parabolic").scale(NORMAL, MIN)
    side = [tip_coupled_stiffness(tapered.leaves, tapered.material.E, span, tapered.clamp.half_length) for span in (NORMAL.a, NORMAL.b, MIN.a, MIN.b)]
    assert parabolic == pytest.approx((side[2] + side[3]) / (side[0] + side[1]), rel=1e-12)
    assert parabolic != pytest.approx(law.scale(NORMAL, MIN), rel=1e-2)


TAPER = {"centre_thickness": 0.0125, "end_thickness": 0.006, "taper_start": 0.08}
PARABOLIC_LEAVES = (0.6, 0.55, 0.5, 0.45)


def test_a_drawn_taper_is_the_constant_stress_leaf_of_its_drawing():
    taper = taper_from_dict(TAPER)
    master = taper.leaves(PARABOLIC_LEAVES)[0]
    # t² falls linearly from the taper start towards the leaf's own tip, held at t_e near the tip
    s = np.array([0.1, 0.2, 0.3, 0.4])
    t2 = np.array([master.thickness_at(x) for x in s]) ** 2
    assert np.allclose(t2, 0.0125**2 * (0.6 - s) / (0.6 - 0.08), rtol=1e-12)
    assert master.thickness_at(0.05) == 0.0125 and master.thickness_at(0.58) == 0.006
    assert master.taper_end == pytest.approx(0.08 + 0.52 * (1 - (0.006 / 0.0125) ** 2), rel=1e-12)
    # the spring file's tabulated profile is that drawing (its knots lie on the curve)
    spec = load_spring("parabolic")
    drawn, half_lengths = taper_of_spring(spec)
    assert drawn == taper and half_lengths == PARABOLIC_LEAVES
    for leaf, file_leaf in zip(drawn.leaves(half_lengths), spec.leaves):
        for s_k, t_k in file_leaf.thickness:
            assert leaf.thickness_at(s_k) == pytest.approx(t_k, abs=6e-6)
    assert taper_of_spring(load_spring("multileaf")) is None
    # the taper ends, when the drawing gives them, replace the constant-stress default
    ends = taper.ends(PARABOLIC_LEAVES)
    given = taper_from_dict({**TAPER, "taper_end": list(ends)})
    assert given.leaves(PARABOLIC_LEAVES)[2].thickness_at(0.3) == pytest.approx(taper.leaves(PARABOLIC_LEAVES)[2].thickness_at(0.3), rel=1e-14)
    shorter = taper_from_dict({**TAPER, "taper_end": [0.3, 0.3, 0.3, 0.3]}).leaves(PARABOLIC_LEAVES)[0]
    assert shorter.thickness_at(0.3) == 0.006 and shorter.thickness_at(0.2) > 0.006


def test_tapered_effective_length_is_the_tip_coupled_beam_of_the_drawn_leaves():
    law = LayoutLaw("effective-length", clamp_length=0.1, leaf_half_lengths=PARABOLIC_LEAVES, taper=TAPER)
    leaves = law.taper.leaves(PARABOLIC_LEAVES)
    side = [tip_coupled_stiffness(leaves, 1.0, span, 0.05) for span in (NORMAL.a, NORMAL.b, MIN.a, MIN.b)]
    assert law.scale(NORMAL, MIN) == pytest.approx((side[2] + side[3]) / (side[0] + side[1]), rel=1e-12)
    # drawn from the file's five numbers it is the clamped-stack law of that file within its table's error
    assert law.scale(NORMAL, MIN) == pytest.approx(LayoutLaw("clamped-stack", stack="parabolic").scale(NORMAL, MIN), rel=5e-3)
    # one tapered leaf stiffens far faster than Eq. 3.8 (compliance not a power of the span);
    # the shorter leaves, loaded at their own tips, bring the spring below Eq. 3.8
    one = replace(law, leaf_half_lengths=(0.6,))
    assert one.scale(NORMAL, MIN) > 1.15 * LayoutLaw().scale(NORMAL, MIN) > 1.15 * law.scale(NORMAL, MIN)
    # the file form round-trips; the continuous form agrees with the exact one
    assert layout_law_from_dict(law.to_dict()) == law and law.to_dict()["taper"] == TAPER
    assert law.ratio(np.array([MIN.a]), np.array([MIN.b]), NORMAL)[0] == pytest.approx(law.scale(NORMAL, MIN), rel=1e-4)


def test_clamped_stack_integral_is_exact_across_the_leaf_ends():
    spec = load_spring("multileaf")
    EI = layered_bending_stiffness(spec.leaves, spec.material.E)
    c, ends = spec.clamp.half_length, sorted(lf.half_length for lf in spec.leaves)
    for span in (NORMAL.a, MIN.b):
        edges = [c] + [h for h in ends if c < h < span] + [span]
        exact = sum(((span - lo) ** 3 - (span - hi) ** 3) / (3.0 * EI(np.array([(lo + hi) / 2]))[0]) for lo, hi in zip(edges, edges[1:]))
        assert cantilever_compliance(span, EI, c, breaks=ends) == pytest.approx(exact, rel=1e-7)
        assert cantilever_compliance(span, EI, c) != pytest.approx(exact, rel=1e-6)  # the steps smoothed over


@pytest.mark.parametrize(
    "bad, message",
    [
        (lambda: LayoutLaw("effective-length", clamp_length=1.2).check(NORMAL), "clamp .* is longer than the span a = 0.51 m"),
        (
            lambda: replace(PARAMS, layout_law=LayoutLaw("effective-length", clamp_length=0.1)).with_layout(Layout(0.04, 0.5)),
            "is longer than the span a = 0.04",
        ),
        (lambda: LayoutLaw("clamped-stack"), "needs a stack description"),
        (lambda: params_from_dict({**PARAMS.to_dict(), "layout_law": {"kind": "clamped-stack"}}), "needs a stack description"),
        (lambda: LayoutLaw("effective-length"), "needs clamp_length"),
        (lambda: LayoutLaw("eq3.8", clamp_length=0.1), "takes no clamp_length"),
        (lambda: layout_law_from_dict({"kind": "Eq. 3.8"}), "unknown layout law"),
        (lambda: layout_law_from_dict({"kind": "effective-length", "clamp_length": 0.1, "clamp": 1}), "unknown key"),
        (lambda: LayoutLaw("effective-length", clamp_length=0.1, leaf_half_lengths=(0.4, 0.6)), "master leaf .* longest"),
        (lambda: LayoutLaw("effective-length", clamp_length=0.1, leaf_half_lengths=(0.6, -0.1)), "must be positive"),
        (lambda: LayoutLaw("clamped-stack", stack="multileaf", leaf_half_lengths=LEAVES), "takes no leaf_half_lengths"),
        (lambda: LayoutLaw("effective-length", clamp_length=0.1, taper=TAPER), "taper needs leaf_half_lengths"),
        (
            lambda: LayoutLaw("effective-length", clamp_length=0.1, leaf_half_lengths=(0.6,), taper={**TAPER, "end_thickness": 0.02}),
            "thicker than centre_thickness",
        ),
        (
            lambda: LayoutLaw("effective-length", clamp_length=0.1, leaf_half_lengths=(0.6,), taper={"centre_thickness": 0.0125}),
            "needs end_thickness, taper_start",
        ),
        (
            lambda: LayoutLaw("effective-length", clamp_length=0.1, leaf_half_lengths=(0.6, 0.07), taper=TAPER),
            "half length 0.07 m cannot hold a taper",
        ),
        (lambda: LayoutLaw("clamped-stack", stack="parabolic", taper=TAPER), "takes no taper"),
        (lambda: taper_from_dict({**TAPER, "taper_end": 0.4}), "taper_end must be a list"),
        (
            lambda: LayoutLaw("effective-length", clamp_length=0.1, leaf_half_lengths=PARABOLIC_LEAVES, taper={**TAPER, "taper_end": [0.4]}),
            "1 taper_end values for 4 leaves",
        ),
        (lambda: taper_from_dict({**TAPER, "taper_start": 0.5, "taper_end": [0.4]}), "beyond taper_start"),
        (lambda: calibrate_layout_law([(np.zeros(3), np.zeros(3))] * 2, [NORMAL, NORMAL], PARAMS), "two or more different layouts, got 1"),
    ],
)
def test_bad_laws_are_refused_with_one_line(bad, message):
    with pytest.raises(ExleafError, match=message) as e:
        bad()
    assert "\n" not in str(e.value)


def records_by(law, layouts, x):
    return [(x, EPLS(PARAMS.with_stiffness_ratio(law.scale(NORMAL, lay), lay, "truth")).simulate(x)) for lay in layouts]


def test_calibration_recovers_the_ineffective_length_of_its_records():
    x = -0.05 * np.abs(np.sin(np.linspace(0.0, 3 * np.pi, 600)))
    truth = LayoutLaw("calibrated", ineffective_length=0.18)
    law = calibrate_layout_law(records_by(truth, (NORMAL, MIN), x), [NORMAL, MIN], PARAMS, clamp_length=0.1)
    assert law.kind == "calibrated" and law.ineffective_length == pytest.approx(0.18, abs=1e-4)
    assert law.factor == pytest.approx(1.8, abs=1e-3) and law.layouts == (NORMAL, MIN)
    assert law.scale(NORMAL, POS5) == pytest.approx(truth.scale(NORMAL, POS5), rel=1e-5)
    # a graduated spring: the calibrated law keeps the leaves and finds the clamp's share
    truth = LayoutLaw("calibrated", ineffective_length=0.1, leaf_half_lengths=LEAVES)
    law = calibrate_layout_law(records_by(truth, (NORMAL, MIN), x), [NORMAL, MIN], PARAMS, 0.1, LEAVES)
    assert law.ineffective_length == pytest.approx(0.1, abs=1e-4) and law.leaf_half_lengths == LEAVES


def test_layout_law_and_hangers_round_trip_through_a_parameter_file(tmp_path):
    law = LayoutLaw("calibrated", clamp_length=0.1, ineffective_length=0.2, layouts=(NORMAL, MIN), source="test")
    p = load_params(data_dir() / "params" / "multileaf_epls_variable.json")
    p = replace(p, layout_law=law)
    path = tmp_path / "p.json"
    path.write_text(params_to_json(p))
    back = load_params(path)
    assert back.layout_law == law and back.continuous_length.hangers == p.continuous_length.hangers
    assert back.to_dict() == p.to_dict()
    # the default law is not written: files without one read as before
    assert "layout_law" not in json.loads(params_to_json(PARAMS))


def test_a_parameter_file_with_hangers_gives_the_continuous_loaded_length_law():
    p = load_params(data_dir() / "params" / "multileaf_epls_variable.json")
    law = make_law(p)
    assert isinstance(law, EPLSVariable) and law.ratio(0.0) == pytest.approx(1.0, abs=1e-15)
    assert law.ratio(-0.06) > 1.0  # arc hangers: contacts roll in, the spring stiffens
    moved = make_law(p.with_layout(MIN))
    assert moved.params.continuous_length.layout == MIN
    assert moved.params.k_L == pytest.approx(p.k_L * scale_stiffness(1.0, NORMAL, MIN), rel=1e-12)


def test_working_layout_is_the_hanger_contacts_spacing_at_a_deflection():
    hangers = load_params(data_dir() / "params" / "multileaf_epls_variable.json").continuous_length
    assert hangers.working_layout(0.0) == pytest.approx(hangers.layout)
    working = hangers.working_layout(-0.045)
    a, b = hangers.geometry.spans(-0.045)
    assert (working.a, working.b) == (pytest.approx(float(a), rel=1e-15), pytest.approx(float(b), rel=1e-15))
    # arc hangers: the contacts roll inwards as the spring deflects, so the working length is shorter
    assert working.a < hangers.layout.a and working.b < hangers.layout.b
    with pytest.raises(ExleafError, match="working deflection"):
        hangers.working_layout("x")


def test_continuous_ratio_uses_the_layout_law_and_fits_a_polynomial():
    p = load_params(data_dir() / "params" / "multileaf_epls_variable.json")
    eff = LayoutLaw("effective-length", clamp_length=0.1)
    plain, law = make_law(p), make_law(replace(p, layout_law=eff))
    x = np.linspace(-0.2, 0.05, 101)
    a, b = plain.params.continuous_length.geometry.spans(x)
    assert np.allclose(law.ratio(x), eff.ratio(a, b, NORMAL), rtol=1e-14)
    assert not np.allclose(law.ratio(x), plain.ratio(x), rtol=1e-4)
    centre, half, coefficients = law.ratio_polynomial()
    assert np.max(np.abs(np.polyval(coefficients, (x - centre) / half) - law.ratio(x))) < 1e-10


def identify_args(argv):
    parser = argparse.ArgumentParser()
    parser.add_argument("record", nargs="+")
    add_layout_options(parser)
    return parser.parse_args(argv)


def test_identify_layout_options():
    args = identify_args(["a.csv", "--layout-law", "effective-length", "--clamp-length", "0.1"])
    assert apply_layout_law(args, PARAMS).layout_law == LayoutLaw("effective-length", clamp_length=0.1)
    assert apply_layout_law(identify_args(["a.csv"]), PARAMS) is PARAMS
    with pytest.raises(ExleafError, match="needs records at two or more layouts"):
        apply_layout_law(identify_args(["a.csv", "--layouts", "0.5,0.5", "--layout-law", "calibrated"]), PARAMS)
    with pytest.raises(ExleafError, match="2 layouts for 1 records"):
        record_layouts(identify_args(["a.csv", "--layouts", "0.5,0.5", "0.4,0.4"]))
    with pytest.raises(ExleafError, match="needs --clamp-length"):
        apply_layout_law(identify_args(["a.csv", "--layout-law", "effective-length"]), PARAMS)


def test_identify_takes_leaf_lengths_and_a_taper():
    base = ["a.csv", "--layout-law", "effective-length", "--clamp-length", "0.1"]
    leaves = ["--leaf-half-lengths", *map(str, PARABOLIC_LEAVES)]
    law = apply_layout_law(identify_args(base + leaves), PARAMS).layout_law
    assert law == LayoutLaw("effective-length", clamp_length=0.1, leaf_half_lengths=PARABOLIC_LEAVES)
    law = apply_layout_law(identify_args(base + leaves + ["--taper", "0.0125,0.006,0.08"]), PARAMS).layout_law
    assert law == LayoutLaw("effective-length", clamp_length=0.1, leaf_half_lengths=PARABOLIC_LEAVES, taper=TAPER)
    for argv, message in (
        (base + ["--leaf-half-lengths", "0.6", "x"], "--leaf-half-lengths value must be a number"),
        (base + ["--leaf-half-lengths", "0.4", "0.6"], "master leaf .* longest"),
        (base + leaves + ["--taper", "0.0125,0.006"], "--taper takes 'TC,TE,S1'"),
        (base + ["--taper", "0.0125,0.006,0.08"], "taper needs leaf_half_lengths"),
        (["a.csv"] + leaves, "need --layout-law"),
        (["a.csv", "--layout-law", "eq3.8"] + leaves, "takes no leaf_half_lengths"),
    ):
        with pytest.raises(ExleafError, match=message) as e:
            apply_layout_law(identify_args(argv), PARAMS)
        assert "\n" not in str(e.value)
