"""The Exudyn friction law (a linear spring beside a Jenkins element): parameters refused with one
line, the stick and slip phases against their closed forms, the loop area 4·F_f·(A − F_f/k_s),
rate and sampling independence, the native data node's state both ways, the parameter file
through the registry, and its identification from a record of a known law."""

import json

import numpy as np
import pytest

from exleaf.analysis.metrics import loop_area
from exleaf.errors import ExleafError
from exleaf.fit.friction import identify_friction
from exleaf.laws.friction import MODEL, ExudynFriction, FrictionParams, law_state, native_state
from exleaf.laws.registry import MODEL_NAMES, law_from_dict, load_law, make_law

P = FrictionParams(stiffness=7.0e5, offset=-0.004, friction_force=2.0e3, sticking_stiffness=1.0e6)


def cycles(centre, amplitude, n_cycles=3, per_cycle=400):
    """A triangle wave about ``centre`` starting at its top, ``n_cycles`` full cycles."""
    u = np.linspace(0.0, n_cycles, n_cycles * per_cycle + 1)
    return centre + amplitude * (1.0 - 4.0 * np.abs(u % 1.0 - 0.5))


@pytest.mark.parametrize(
    "kwargs, message",
    [
        (dict(stiffness=0.0), "stiffness must be positive"),
        (dict(friction_force=-1.0), "friction_force must be positive"),
        (dict(sticking_stiffness=0.0), "sticking_stiffness must be positive"),
        (dict(offset=float("nan")), "offset must be a finite number"),
        (dict(stiffness=True), "stiffness must be a finite number"),
        (dict(friction_force="2000"), "friction_force must be a finite number"),
    ],
)
def test_bad_parameters_are_refused_with_one_line_naming_the_problem(kwargs, message):
    d = dict(stiffness=7.0e5, offset=0.0, friction_force=2.0e3, sticking_stiffness=1.0e6) | kwargs
    with pytest.raises(ExleafError, match=message) as e:
        FrictionParams(**d)
    assert "\n" not in str(e.value)


def test_stick_then_slip_follow_their_closed_forms():
    law = ExudynFriction(P)
    k, x_off, F_f, k_s = P.vector()
    # loaded to -50 mm: slipping, f = -F_f; then back up in small steps
    x = np.concatenate([np.linspace(0.0, -0.05, 51), np.linspace(-0.05, -0.04, 101)[1:]])
    F = law.simulate(x)
    f = F - k * (x - x_off)
    assert np.allclose(f[:51], -F_f, atol=1e-9)
    up = x[51:] + 0.05  # travel since the reversal
    expected = np.minimum(-F_f + k_s * up, F_f)  # sticks for 2·F_f/k_s = 4 mm, then slips upward
    assert np.allclose(f[51:], expected, atol=1e-6)
    assert np.any(f[51:] == F_f) and np.any(np.abs(f[51:]) < F_f)


@pytest.mark.parametrize("centre, amplitude", [(-0.05, 0.01), (-0.02, 0.03), (0.01, 0.004)])
def test_loop_area_of_a_symmetric_cycle_is_four_friction_force_times_amplitude_less_stick(centre, amplitude):
    law = ExudynFriction(P)
    x = cycles(centre, amplitude, per_cycle=1200)  # the loop's corners fall on samples: the trapezoids are exact
    F = law.simulate(x)
    last = slice(2 * 1200, 3 * 1200 + 1)  # the third cycle: steady
    expected = 4.0 * P.friction_force * (amplitude - P.friction_force / P.sticking_stiffness)
    assert abs(loop_area(x[last], F[last])) == pytest.approx(expected, rel=1e-9)


def test_a_cycle_inside_the_sticking_range_dissipates_nothing():
    law = ExudynFriction(P)
    x = np.concatenate([np.linspace(-0.05, -0.06, 11), cycles(-0.059, 0.0009)])  # 1.8 mm < 4 mm stick range
    F = law.simulate(x)
    tail = slice(11 + 400, None)
    assert abs(loop_area(x[tail], F[tail])) < 1e-6
    assert np.allclose(np.diff(F[tail]) / np.diff(x[tail]), P.stiffness + P.sticking_stiffness, rtol=1e-9)


def test_rate_and_sampling_independence():
    law = ExudynFriction(P)
    knots = np.array([0.0, -0.06, -0.052, -0.058, -0.02, -0.03, 0.005])
    fine = np.concatenate([np.linspace(a, b, 300)[:-1] for a, b in zip(knots[:-1], knots[1:])] + [knots[-1:]])
    coarse = knots
    F_fine = law.simulate(fine, np.linspace(0.0, 1.0, fine.size))
    F_slow = law.simulate(fine, np.linspace(0.0, 1000.0, fine.size))
    assert np.array_equal(F_fine, F_slow)
    # the forces at the path's corners do not depend on the samples between them
    corners = [int(np.argmin(np.abs(fine - v) + 1e9 * (np.arange(fine.size) < 299 * i))) for i, v in enumerate(knots)]
    assert np.allclose(F_fine[corners], law.simulate(coarse), atol=1e-6)


def test_force_steps_equal_simulate_and_leave_the_state_alone():
    law = ExudynFriction(P)
    x = cycles(-0.04, 0.02, n_cycles=2, per_cycle=37)
    state = law.initial_state(x[0])
    before = state.copy()
    F = []
    for xi in x:
        Fi, new = law.force(xi, state)
        F.append(Fi)
        assert new is not state
        state = new
    assert np.allclose(F, law.simulate(x), atol=1e-9)
    assert np.array_equal(law.initial_state(x[0]), before)


@pytest.mark.parametrize("f", [-2.0e3, -350.0, 0.0, 1999.0])
def test_native_data_node_and_law_state_convert_both_ways(f):
    x, offset = -0.031, 0.7
    data = native_state([x, f], P.friction_force, P.sticking_stiffness, offset)
    assert data[0] == 0.0  # sticking mode
    back = law_state(data, x, P.friction_force, P.sticking_stiffness, offset)
    assert back == pytest.approx([x, f], abs=1e-6)
    slipping = law_state([-P.friction_force * 1.000001, 123.0, 0.0], x, P.friction_force, P.sticking_stiffness)
    assert slipping[1] == -P.friction_force


def test_parameter_file_round_trip_through_the_registry(tmp_path):
    assert MODEL in MODEL_NAMES
    path = tmp_path / "friction.json"
    path.write_text(P.to_json(extra={"fit": {"nrmse": 0.01}}))
    assert json.loads(path.read_text())["model"] == "exudyn-friction"
    law = load_law(path)
    assert isinstance(law, ExudynFriction) and law.params == P
    assert isinstance(make_law(P), ExudynFriction)
    x = cycles(-0.04, 0.02)
    assert np.array_equal(law.simulate(x), ExudynFriction(P).simulate(x))
    with pytest.raises(ExleafError, match="cannot be moved"):
        from exleaf.geometry.layout import Layout

        load_law(path, layout=Layout(0.43, 0.398))
    with pytest.raises(ExleafError, match="unknown parameter key"):
        law_from_dict(P.to_dict() | {"damping": 1.0})
    with pytest.raises(ExleafError, match="lack sticking_stiffness"):
        law_from_dict({k: v for k, v in P.to_dict().items() if k != "sticking_stiffness"})


def test_identification_recovers_a_known_law_from_its_outer_loop():
    x = np.concatenate([np.linspace(-0.01, -0.08, 60), np.linspace(-0.08, -0.01, 60)[1:], np.linspace(-0.01, -0.08, 60)[1:]])
    t = np.arange(x.size) * 0.2
    F = ExudynFriction(P).simulate(x)
    params, report = identify_friction(t, x, F)
    assert report.refined and report.nrmse < 1e-6
    for name in ("stiffness", "offset", "friction_force", "sticking_stiffness"):
        assert getattr(params, name) == pytest.approx(getattr(P, name), rel=1e-4, abs=1e-9), name
    assert report.model == "exudyn-friction" and set(report.parameters) == {"stiffness", "offset", "friction_force", "sticking_stiffness"}
    # deterministic: the same record gives the same numbers
    again, _ = identify_friction(t, x, F)
    assert again == params


def test_identification_refuses_a_record_without_a_reversal():
    x = np.linspace(-0.01, -0.08, 50)
    with pytest.raises(ExleafError, match="no loop"):
        identify_friction(np.arange(50.0), x, 7e5 * x)


def test_a_suspension_description_names_an_exudyn_friction_parameter_file(tmp_path):
    """``spring.params_friction`` of a suspension (or vehicle) file gives the connector kind
    ``exudyn-friction``; a file of another model there is refused."""
    from exleaf.descriptions.suspension import CONNECTOR_KINDS, connector_law, spring_mount_from_dict
    from exleaf.paths import data_dir
    from exleaf.validate import read_json_object

    assert "exudyn-friction" in CONNECTOR_KINDS
    folder = data_dir() / "suspension"
    block = read_json_object(folder / "multileaf_rig.json")["spring"]
    (tmp_path / "friction.json").write_text(P.to_json())
    mount = spring_mount_from_dict(dict(block, params_friction=str(tmp_path / "friction.json")), folder)
    law = connector_law(mount, "exudyn-friction")
    assert isinstance(law, ExudynFriction) and law.params == P
    with pytest.raises(ExleafError, match="connector 'exudyn-friction' needs Exudyn friction parameters"):
        connector_law(spring_mount_from_dict(block, folder), "exudyn-friction")
    (tmp_path / "linear.json").write_text(json.dumps({"model": "linear", "k": 1e6}))
    with pytest.raises(ExleafError, match="must be an Exudyn friction parameter file"):
        spring_mount_from_dict(dict(block, params_friction=str(tmp_path / "linear.json")), folder)


def test_on_the_rig_records_the_friction_spring_predicts_better_than_epls_lines():
    """Identified on the multi-leaf outer loop, judged on the two records it has not seen
    (``benchmarks/friction_baseline.md`` has the whole table)."""
    from exleaf.analysis.metrics import nrmse
    from exleaf.fit.identify import identify
    from exleaf.io import read_record
    from exleaf.paths import data_dir

    rig = data_dir() / "rig"
    outer = read_record(rig / "multileaf_normal_outer.csv")
    args = (outer["time"].to_numpy(), outer["displacement"].to_numpy(), outer["force"].to_numpy())
    friction = make_law(identify_friction(*args)[0])
    lines = make_law(identify(*args, model="elastic-linear")[0])
    for signal in ("signal1", "random"):
        rec = read_record(rig / f"multileaf_normal_{signal}.csv")
        x, F = rec["displacement"].to_numpy(), rec["force"].to_numpy()
        e_friction, e_lines = nrmse(F, friction.simulate(x)), nrmse(F, lines.simulate(x))
        assert e_friction < 0.03 and e_friction < 0.9 * e_lines, (signal, e_friction, e_lines)
