"""The truck on eye-and-shackle springs (data/vehicle/truck_4x2_shackle.json)."""

import json

import numpy as np
import pytest

from exleaf.analysis import road
from exleaf.descriptions import vehicle as vdesc
from exleaf.errors import ExleafError
from exleaf.experiments.shackle_truck import static_check
from exleaf.geometry.shackle import EyeShackleGeometry
from exleaf.paths import data_dir

veh = pytest.importorskip("exleaf.exudyn.vehicle")

FOLDER = data_dir() / "vehicle"
G = 9.81


@pytest.fixture(scope="module")
def trucks():
    return {ends: vdesc.load_vehicle(FOLDER / f"{name}.json") for ends, name in (("hangers", "truck_4x2"), ("eye_shackle", "truck_4x2_shackle"))}


def test_shackle_truck_is_the_hanger_truck_but_for_its_ends(trucks):
    """The second file changes only the name, the source and the springs' ends (a guard against
    the two files drifting apart), and the ends start at the hangers' spans."""
    hang, shack = (json.loads((FOLDER / f"{n}.json").read_text()) for n in ("truck_4x2", "truck_4x2_shackle"))
    for axle in vdesc.AXLES:
        assert isinstance(shack["axles"][axle]["spring"].pop("ends"), dict)
    for d in (hang, shack):
        d.pop("name"), d.pop("source")
    assert hang == shack
    for axle in vdesc.AXLES:
        mount = trucks["eye_shackle"].axles[axle].spring
        assert isinstance(mount.ends, EyeShackleGeometry) and mount.end_kind == "eye_shackle"
        assert mount.layout == trucks["hangers"].axles[axle].spring.layout
        assert mount.ends.loaded_length(0.0) == pytest.approx(mount.geometry.state(0.0).L, abs=1e-9)


def test_shackle_length_softens_the_continuous_law_and_leaves_the_fixed_one(trucks):
    """Fixed loaded length: the same law on either ends.  Continuous: the shackle's length grows
    as the spring is compressed (the hangers' falls), so the shackle truck sits lower, and its
    static deflection is the hand calculation from the shackle's spans; the pins carry the load."""
    x = np.linspace(-0.07, -0.005, 40)
    fixed = {k: vdesc.vehicle_laws(t, "epls") for k, t in trucks.items()}
    cont = {k: vdesc.vehicle_laws(t, "epls_variable") for k, t in trucks.items()}
    for axle in vdesc.AXLES:
        np.testing.assert_array_equal(fixed["hangers"][axle].simulate(x), fixed["eye_shackle"][axle].simulate(x))
        assert np.all(np.abs(cont["eye_shackle"][axle].simulate(x)) < np.abs(cont["hangers"][axle].simulate(x)))
    st_h = vdesc.static_ride(trucks["hangers"], cont["hangers"])
    check = static_check(trucks["eye_shackle"], cont["eye_shackle"])
    for axle in vdesc.AXLES:
        c = check[axle]
        assert c["static_deflection"] < st_h[axle]["static_deflection"] - 2e-3
        assert c["static_deflection"] == pytest.approx(c["hand_static_deflection"], abs=1e-9)
        assert abs(c["pin_vertical_sum_error"]) < 1e-9 * c["spring_load"] and abs(c["pin_longitudinal_sum"]) < 1e-9 * c["spring_load"]
        assert 0.4 < c["pin_vertical"]["front"] / c["spring_load"] < 0.6
        assert c["shackle_angle_deg"] > 10.0  # compressed: the shackle swung outboard of its design angle


@pytest.mark.exudyn
def test_shackle_truck_rests_on_its_pins_and_rides_a_bump(trucks):
    """At rest the truck stays on its static equilibrium and the eye and shackle pins carry each
    spring's force; over a bump the compiled and the Python connectors with the shackle's
    length agree, and the fixed-length trucks on either ends move alike."""
    spec = trucks["eye_shackle"]
    laws = vdesc.vehicle_laws(spec, "epls_variable")
    df, info = veh.simulate_vehicle(spec, laws, vdesc.flat_drive(1.0), compiled=True)
    assert np.max(np.abs(df.seat_acceleration)) < 1e-3
    rear_share = spec.cg_from_front / spec.wheelbase
    np.testing.assert_allclose(-df.rear_left_force, 0.5 * spec.chassis.mass * G * rear_share, rtol=1e-6)
    np.testing.assert_allclose(df.rear_left_deflection, info["initial"]["spring_deflection"]["rear"], atol=1e-7)
    pins = df.rear_left_front_vertical + df.rear_left_rear_vertical
    np.testing.assert_allclose(pins, -df.rear_left_force, rtol=1e-9)
    drive = vdesc.Drive(road.bump(0.04, 0.6, start=4.0), road.bump(0.04, 0.6, start=4.0), 10.0, 1.2)
    runs = {c: veh.simulate_vehicle(spec, laws, drive, compiled=c, tolerance=1e-9)[0] for c in (False, True)}
    F = runs[True].front_left_force
    assert -F.min() > 1.3 * 0.5 * spec.axle_load("front")  # the bump loads the spring
    assert np.max(np.abs(runs[False].front_left_force - F)) < 1e-6 * np.ptp(F)
    a, b = (veh.simulate_vehicle(t, vdesc.vehicle_laws(t, "epls"), drive, compiled=True)[0] for t in trucks.values())
    np.testing.assert_allclose(a.seat_acceleration, b.seat_acceleration, atol=1e-9)
    assert not np.allclose(a.front_left_front_vertical, b.front_left_front_vertical, rtol=1e-3)  # hangers' split vs pins'


def test_bad_ends_refused(tmp_path, trucks):
    d = json.loads((FOLDER / "truck_4x2_shackle.json").read_text())
    for axle in vdesc.AXLES:
        for key in ("params", "params_variable", "params_masing"):
            d["axles"][axle]["spring"][key] = str((FOLDER / d["axles"][axle]["spring"][key]).resolve())
        beam = d["axles"][axle]["spring"]["beam"]
        for key in ("stack", "vertical_share"):
            beam[key] = str((FOLDER / beam[key]).resolve())
    d["axles"]["rear"]["spring"]["ends"]["shackle"]["kind"] = "sideways"
    p = tmp_path / "bad.json"
    p.write_text(json.dumps(d))
    with pytest.raises(ExleafError, match="tension"):
        vdesc.load_vehicle(p)
    d["axles"]["rear"]["spring"]["ends"] = 3
    p.write_text(json.dumps(d))
    with pytest.raises(ExleafError, match="spring.ends"):
        vdesc.load_vehicle(p)
