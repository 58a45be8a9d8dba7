r"""Ride and durability measures: rms acceleration, ISO 2631-1 Wk and Wd weightings, the vibration
total value, rainflow, DEL.

ISO 2631-1 frequency weightings Wk and Wd
-----------------------------------------
Wk weights vertical whole-body vibration (seated, standing, recumbent, z axis) for comfort and
health, Wd horizontal vibration (x and y axes; ISO 2631-1:1997 Table 1 names the weighting of
each axis).  ISO 2631-1:1997 Annex A builds them from four analog filters, ``p = j·2πf``::

    band limit   H_h = p² / (p² + ω1·p/Q1 + ω1²),     H_l = ω2² / (p² + ω2·p/Q1 + ω2²)
    transition   H_t = (1 + p/ω3) / (1 + p/(Q4·ω4) + p²/ω4²)
    upward step  H_s = (p² + ω5·p/Q5 + ω5²) / (p² + ω6·p/Q6 + ω6²)

with, for Wk, f1 = 0.4 Hz, f2 = 100 Hz, Q1 = 1/√2, f3 = f4 = 12.5 Hz, Q4 = 0.63, f5 = 2.37 Hz,
Q5 = 0.91, f6 = 3.35 Hz, Q6 = 0.91, and ``W_k = H_h·H_l·H_t·H_s``; for Wd the same band limits,
f3 = f4 = 2.0 Hz, Q4 = 0.63 and no upward step (``H_s = 1``).  A weighting is applied here in the
frequency domain (FFT of the record, product with ``W(f)``, inverse FFT), which treats the
record as periodic: use records that start and end at rest.  ``|W_k|`` is about 0.5 between
0.5 and 2 Hz (``(f5/f6)²``) and about 1 between 4 and 10 Hz; ``|W_d|`` is about 1 between 0.5
and 2 Hz and falls as ``2 Hz/f`` above; the tests check both against the standard's tables of
weights.  The weighting
fits a chassis (seat-base) acceleration as an approximation of what a seat occupant feels;
a seat and cushion model would change it (not modelled).

Vibration total value
---------------------
ISO 2631-1:1997 §6.5 combines the weighted rms accelerations of the three axes of one point as
``a_v = √(k_x²·a_wx² + k_y²·a_wy² + k_z²·a_wz²)`` (:func:`vibration_total_value`) with
multiplying factors ``k`` that depend on the point and the purpose.  For a seated person's seat
surface they are ``k_x = k_y = 1.4``, ``k_z = 1`` in the health evaluation (§7.2) and
``k_x = k_y = k_z = 1`` in the comfort evaluation (§8.2); Wd weights x and y, Wk weights z
(Table 1).  :data:`SEAT_HEALTH_FACTORS` and :data:`SEAT_COMFORT_FACTORS` hold them.

Rainflow and damage-equivalent loads
------------------------------------
Cycles are counted by ASTM E1049-85 rainflow with the ``rainflow`` package (PyPI).  The
damage-equivalent load of a force history for a Wöhler (S–N) exponent ``m`` is the constant
range that does the same Palmgren–Miner damage in ``n_eq`` cycles::

    DEL = (Σ_i n_i·S_i^m / n_eq)^(1/m)

``n_i`` the (half-)cycle counts, ``S_i`` their ranges; by default ``n_eq`` is one cycle per
second of record (a 1 Hz DEL).
"""

from __future__ import annotations

import math

import numpy as np

from ..errors import ExleafError

#: ISO 2631-1:1997 Annex A parameters of Wk: f [Hz] and Q.
WK = {"f1": 0.4, "f2": 100.0, "Q1": 1.0 / math.sqrt(2.0), "f3": 12.5, "f4": 12.5, "Q4": 0.63, "f5": 2.37, "Q5": 0.91, "f6": 3.35, "Q6": 0.91}
#: ISO 2631-1:1997 Annex A parameters of Wd (horizontal, x and y): f [Hz] and Q; no upward step.
WD = {"f1": 0.4, "f2": 100.0, "Q1": 1.0 / math.sqrt(2.0), "f3": 2.0, "f4": 2.0, "Q4": 0.63}
#: Multiplying factors (k_x, k_y, k_z) of the vibration total value on a seat surface:
#: ISO 2631-1:1997 §7.2 (health) and §8.2 (comfort).
SEAT_HEALTH_FACTORS = (1.4, 1.4, 1.0)
SEAT_COMFORT_FACTORS = (1.0, 1.0, 1.0)
WEIGHTINGS = {"k": WK, "d": WD}


def _series(a, name="signal") -> np.ndarray:
    a = np.asarray(a, dtype=float)
    if a.ndim != 1 or a.size < 2 or not np.all(np.isfinite(a)):
        raise ExleafError(f"{name} must be a finite 1-D array of >= 2 samples")
    return a


def rms(a) -> float:
    """Root mean square of a signal (same unit)."""
    a = _series(a)
    return float(np.sqrt(np.mean(a * a)))


def weighting_response(f, weighting: str = "k") -> np.ndarray:
    """Complex ISO 2631-1 weighting ``"k"`` (Wk, z axis) or ``"d"`` (Wd, x and y axes) at
    frequencies ``f`` [Hz] (Annex A, module notes)."""
    if weighting not in WEIGHTINGS:
        raise ExleafError(f"weighting must be one of {', '.join(WEIGHTINGS)}, got {weighting!r}")
    par = WEIGHTINGS[weighting]
    p = 2j * np.pi * np.asarray(f, dtype=float)
    w = {k: 2 * np.pi * v for k, v in par.items() if k.startswith("f")}
    Q1, Q4 = par["Q1"], par["Q4"]
    Hh = p**2 / (p**2 + w["f1"] * p / Q1 + w["f1"] ** 2)
    Hl = w["f2"] ** 2 / (p**2 + w["f2"] * p / Q1 + w["f2"] ** 2)
    Ht = (1 + p / w["f3"]) / (1 + p / (Q4 * w["f4"]) + (p / w["f4"]) ** 2)
    if "f5" not in w:
        return Hh * Hl * Ht
    Q5, Q6 = par["Q5"], par["Q6"]
    Hs = (p**2 + w["f5"] * p / Q5 + w["f5"] ** 2) / (p**2 + w["f6"] * p / Q6 + w["f6"] ** 2)
    return Hh * Hl * Ht * Hs


def wk_response(f) -> np.ndarray:
    """Complex Wk weighting at frequencies ``f`` [Hz] (ISO 2631-1 Annex A)."""
    return weighting_response(f, "k")


def wd_response(f) -> np.ndarray:
    """Complex Wd weighting at frequencies ``f`` [Hz] (ISO 2631-1 Annex A)."""
    return weighting_response(f, "d")


def weighted(a, fs: float, weighting: str = "k") -> np.ndarray:
    """Acceleration ``a`` [m/s²] sampled at ``fs`` [Hz], weighted by Wk (``"k"``) or Wd
    (``"d"``) in the frequency domain."""
    a = _series(a, "acceleration")
    fs = float(fs)
    if not (fs > 0 and math.isfinite(fs)):
        raise ExleafError(f"sample rate must be positive, got {fs}")
    A = np.fft.rfft(a - a.mean())
    f = np.fft.rfftfreq(a.size, 1.0 / fs)
    return np.fft.irfft(A * weighting_response(f, weighting), a.size)


def wk_weighted(a, fs: float) -> np.ndarray:
    """Acceleration ``a`` [m/s²] sampled at ``fs`` [Hz], Wk-weighted (frequency domain)."""
    return weighted(a, fs, "k")


def weighted_rms(a, fs: float, weighting: str = "k") -> float:
    """ISO 2631-1 frequency-weighted rms acceleration ``a_w`` [m/s²]: Wk (``"k"``, z axis, the
    default) or Wd (``"d"``, x and y axes)."""
    return rms(weighted(a, fs, weighting))


def vibration_total_value(a_wx: float, a_wy: float, a_wz: float, factors=SEAT_HEALTH_FACTORS) -> float:
    """ISO 2631-1:1997 §6.5 vibration total value ``a_v = √(Σ (k_i·a_wi)²)`` [m/s²].

    Parameters
    ----------
    a_wx, a_wy, a_wz : float
        Weighted rms accelerations of the three axes [m/s²] (Wd for x and y, Wk for z on a
        seat surface).
    factors : tuple of float
        ``(k_x, k_y, k_z)``; default :data:`SEAT_HEALTH_FACTORS` (1.4, 1.4, 1), the seat
        surface's in the health evaluation; :data:`SEAT_COMFORT_FACTORS` for comfort.
    """
    kx, ky, kz = (float(k) for k in factors)
    return float(math.sqrt((kx * a_wx) ** 2 + (ky * a_wy) ** 2 + (kz * a_wz) ** 2))


def seat_vibration(ax, ay, az, fs: float, factors=SEAT_HEALTH_FACTORS) -> dict:
    """Weighted rms accelerations of a seat surface [m/s²] and their vibration total value.

    ``ax``, ``ay``, ``az``: the seat's longitudinal, lateral and vertical accelerations [m/s²]
    sampled at ``fs`` [Hz]; x and y weighted by Wd, z by Wk.  Returns ``{"a_wx", "a_wy",
    "a_wz", "a_v"}``.
    """
    out = {"a_wx": weighted_rms(ax, fs, "d"), "a_wy": weighted_rms(ay, fs, "d"), "a_wz": weighted_rms(az, fs, "k")}
    out["a_v"] = vibration_total_value(out["a_wx"], out["a_wy"], out["a_wz"], factors)
    return out


def rainflow_cycles(series, with_means: bool = False):
    """Rainflow cycles ``(ranges, counts)`` of a load history (counts 0.5 for half cycles);
    ``(ranges, means, counts)`` with ``with_means``."""
    import rainflow

    series = _series(series, "load history")
    rows = [(rng, mean, cnt) for rng, mean, cnt, _i, _j in rainflow.extract_cycles(series)]
    r, mean, c = np.array(rows, dtype=float).reshape(-1, 3).T
    return (r, mean, c) if with_means else (r, c)


def damage_equivalent_load(series, m: float = 5.0, n_eq: float | None = None, duration: float | None = None) -> float:
    """Damage-equivalent load range (same unit as ``series``) for Wöhler exponent ``m``.

    Parameters
    ----------
    series : array_like
        Load history.
    m : float
        S–N exponent (5 is usual for steel components under variable amplitude; 3 for welds).
    n_eq : float, optional
        Number of equivalent cycles; default ``duration`` × 1 Hz.
    duration : float, optional
        Record duration [s], needed when ``n_eq`` is not given.
    """
    m = float(m)
    if not (m > 0 and math.isfinite(m)):
        raise ExleafError(f"Wöhler exponent must be positive, got {m}")
    if n_eq is None:
        if duration is None or not duration > 0:
            raise ExleafError("give n_eq or a positive duration [s] (1 Hz equivalent cycles)")
        n_eq = float(duration)
    r, c = rainflow_cycles(series)
    return float((np.sum(c * r**m) / float(n_eq)) ** (1.0 / m))
