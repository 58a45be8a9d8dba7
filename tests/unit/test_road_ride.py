"""Road profiles (ISO 8608, bump, pothole) and ride measures (Wk, rms, rainflow, DEL)."""

import numpy as np
import pytest

from exleaf.analysis import ride, road
from exleaf.errors import ExleafError


@pytest.mark.parametrize("cls", ["A", "C", "E"])
def test_iso8608_profile_has_the_class_psd(cls):
    prof = road.iso8608_profile(cls, length=800.0, spacing=0.05, seed=3)
    # sum of cosines: the mean square is the PSD integral on the frequency grid, exactly
    n = np.arange(1, prof.s.size // 2 + 1) / (prof.s.size * prof.spacing)
    inside = (n >= road.ISO_BAND[0]) & (n <= road.ISO_BAND[1])
    expected = np.sum(road.iso8608_psd(n[inside], cls) / (prof.s.size * prof.spacing))
    assert np.mean(prof.h**2) == pytest.approx(expected, rel=1e-9)
    # and the periodogram puts it back in its class
    gd = road.estimate_gd_n0(prof)
    assert gd == pytest.approx(road.CLASS_PSD[cls], rel=0.35)
    assert road.iso8608_class(gd) == cls


def test_iso8608_class_psd_values():
    assert road.CLASS_PSD["A"] == pytest.approx(16e-6)
    assert road.CLASS_PSD["D"] == pytest.approx(1024e-6)
    assert road.iso8608_psd(0.2, "B") == pytest.approx(64e-6 / 4)


def test_profiles_are_reproducible_and_seeded():
    a = road.iso8608_profile("B", 200.0, seed=1)
    b = road.iso8608_profile("B", 200.0, seed=1)
    c = road.iso8608_profile("B", 200.0, seed=2)
    assert np.array_equal(a.h, b.h) and not np.allclose(a.h, c.h)
    lead = road.iso8608_profile("B", 200.0, seed=1, lead_in=10.0)
    assert np.all(lead.h[lead.s < 10.0] == 0.0) and np.ptp(lead.h) > 0


def test_bump_and_pothole_shapes():
    b = road.bump(0.05, 0.5, start=10.0)
    assert b.h.max() == pytest.approx(0.05)
    assert b.height(10.25) == pytest.approx(0.05)
    assert np.all(b.h[(b.s < 10.0) | (b.s > 10.5)] == 0.0)
    p = road.pothole(0.04, 0.6, edge=0.1, start=10.0)
    assert p.h.min() == pytest.approx(-0.04)
    assert np.all(np.isclose(p.height(np.linspace(10.1, 10.5, 9)), -0.04))
    assert p.height(9.9) == 0.0 and p.height(10.7) == 0.0
    with pytest.raises(ExleafError):
        road.pothole(0.04, 0.1, edge=0.1)


def test_road_under_a_moving_wheel():
    b = road.bump(0.05, 1.0, start=10.0)
    t = np.linspace(0.0, 2.0, 2001)
    r, rd = b.under_wheel(t, speed=10.0, offset=-0.5)
    assert r.max() == pytest.approx(0.05, rel=1e-3)
    assert np.argmax(r) == pytest.approx(1100, abs=2)  # s = -0.5 + 10 t = 10.5 at t = 1.1 s
    assert np.allclose(rd[1:-1], np.gradient(r, t)[1:-1], atol=0.05 * np.abs(rd).max())


# ISO 2631-1:1997, Table 3: Wk x 1000 at one-third-octave frequencies
WK_TABLE = [(0.5, 418), (1.0, 482), (2.0, 531), (4.0, 967), (8.0, 1036), (16.0, 768), (31.5, 405)]


@pytest.mark.parametrize("f, wk1000", WK_TABLE)
def test_wk_matches_the_standard_table(f, wk1000):
    assert abs(ride.wk_response(f)) * 1000 == pytest.approx(wk1000, rel=0.01)


def test_weighted_rms_of_sines():
    fs = 200.0
    t = np.arange(0, 20.0, 1 / fs)
    for f in (1.0, 8.0):
        a = 1.5 * np.sin(2 * np.pi * f * t)
        assert ride.rms(a) == pytest.approx(1.5 / np.sqrt(2), rel=1e-6)
        assert ride.weighted_rms(a, fs) == pytest.approx(1.5 / np.sqrt(2) * abs(ride.wk_response(f)), rel=1e-6)


def test_rainflow_and_damage_equivalent_load():
    # constant amplitude: the DEL over the number of cycles is the range itself
    t = np.linspace(0, 10, 2001)
    F = 5e3 * np.sin(2 * np.pi * t) - 2e4
    r, c = ride.rainflow_cycles(F)
    assert np.sum(c * (r > 9e3)) == pytest.approx(10.0, abs=0.5)
    assert ride.damage_equivalent_load(F, m=5, n_eq=10.0) == pytest.approx(1e4, rel=0.02)
    # ASTM E1049-85 example history: counts by range
    series = [-2, 1, -3, 5, -1, 3, -4, 4, -2]
    r, c = ride.rainflow_cycles(series)
    counted = {float(k): float(c[r == k].sum()) for k in np.unique(r)}
    assert counted == {3.0: 0.5, 4.0: 1.5, 6.0: 0.5, 8.0: 1.0, 9.0: 0.5}
    # doubling the loads doubles the DEL for any exponent
    assert ride.damage_equivalent_load(2 * F, m=3, duration=10) == pytest.approx(2 * ride.damage_equivalent_load(F, m=3, duration=10))
    with pytest.raises(ExleafError):
        ride.damage_equivalent_load(F)


@pytest.mark.parametrize("wavelength", [2.0, 5.0, 20.0])
def test_enveloping_passes_a_long_wave_with_the_moving_average_gain(wavelength):
    s = np.arange(0.0, 200.0, 0.005)
    prof = road.RoadProfile(s, 0.01 * np.cos(2 * np.pi * s / wavelength))
    length = 0.3
    env = road.enveloped(prof, length)
    mid = (s > 10) & (s < 190)
    gain = np.sinc(length / wavelength)  # sin(pi n l) / (pi n l)
    np.testing.assert_allclose(env.h[mid], gain * prof.h[mid], atol=2e-4 * 0.01)
    assert env.s is not None and env.s.size == s.size


def test_enveloping_removes_a_wave_as_long_as_the_contact_and_keeps_a_level():
    s = np.arange(0.0, 50.0, 0.005)
    length = 0.25
    wave = road.enveloped(road.RoadProfile(s, 0.02 * np.sin(2 * np.pi * s / length)), length)
    assert np.max(np.abs(wave.h[(s > 1) & (s < 49)])) < 1e-6
    level = road.enveloped(road.RoadProfile(s, np.full(s.size, 0.3)), length)
    np.testing.assert_allclose(level.h, 0.3)
    with pytest.raises(ExleafError, match="contact length"):
        road.enveloped(wave, 0.0)


def test_contact_length_is_the_chord_of_the_pressed_tyre():
    # R = 0.5 m pressed 20 mm: half chord sqrt(0.5**2 - 0.48**2) = 0.14 m
    assert road.contact_length(0.5, 0.02) == pytest.approx(0.28)
    with pytest.raises(ExleafError, match="not below its radius"):
        road.contact_length(0.5, 0.6)


def test_rainflow_means_of_a_sine_about_a_mean():
    t = np.linspace(0.0, 10.0, 2001)
    ranges, means, counts = ride.rainflow_cycles(5.0 + 2.0 * np.sin(2 * np.pi * t), with_means=True)
    inner = ranges > 3.0  # the first quarter wave is a smaller half cycle
    assert counts[inner].sum() == pytest.approx(9.5)
    np.testing.assert_allclose(ranges[inner], 4.0, rtol=1e-3)
    np.testing.assert_allclose(means[inner], 5.0, atol=1e-3)
    r2, c2 = ride.rainflow_cycles(5.0 + 2.0 * np.sin(2 * np.pi * t))
    np.testing.assert_array_equal(r2, ranges)
    np.testing.assert_array_equal(c2, counts)


#: ISO 2631-1:1997 Table 3: Wd weights x 1000 at one-third-octave centres [Hz].
WD_TABLE = [(0.5, 853), (1.0, 1011), (2.0, 890), (4.0, 512), (8.0, 253), (16.0, 125)]


@pytest.mark.parametrize("f, wd1000", WD_TABLE)
def test_wd_matches_the_standard_table(f, wd1000):
    assert abs(ride.wd_response(f)) * 1000 == pytest.approx(wd1000, rel=0.01)


def test_vibration_total_value_of_sines_on_three_axes():
    fs, t = 200.0, np.arange(0, 40.0, 1 / 200.0)
    fx, fy, fz = 1.0, 2.0, 5.0  # whole cycles in the record
    ax, ay, az = 0.3 * np.sin(2 * np.pi * fx * t), 0.2 * np.sin(2 * np.pi * fy * t), 0.5 * np.sin(2 * np.pi * fz * t)
    v = ride.seat_vibration(ax, ay, az, fs)
    expect = {"a_wx": 0.3 * abs(ride.wd_response(fx)), "a_wy": 0.2 * abs(ride.wd_response(fy)), "a_wz": 0.5 * abs(ride.wk_response(fz))}
    for key, value in expect.items():
        assert v[key] == pytest.approx(value / np.sqrt(2), rel=1e-6), key
    health = np.sqrt((1.4 * v["a_wx"]) ** 2 + (1.4 * v["a_wy"]) ** 2 + v["a_wz"] ** 2)
    assert v["a_v"] == pytest.approx(health, rel=1e-12)
    comfort = ride.seat_vibration(ax, ay, az, fs, ride.SEAT_COMFORT_FACTORS)["a_v"]
    assert comfort == pytest.approx(np.sqrt(v["a_wx"] ** 2 + v["a_wy"] ** 2 + v["a_wz"] ** 2), rel=1e-12)
    # a vertical signal alone: a_v is a_w(z)
    assert ride.vibration_total_value(0.0, 0.0, v["a_wz"]) == pytest.approx(v["a_wz"])
    with pytest.raises(ExleafError, match="weighting"):
        ride.weighted_rms(az, fs, "q")
