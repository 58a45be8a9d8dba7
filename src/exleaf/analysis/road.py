r"""Road profiles: ISO 8608 random roads, a bump and a pothole (no Exudyn here).

ISO 8608 random profiles
------------------------
ISO 8608 classes roads by the one-sided displacement power spectral density of the profile
height in spatial frequency ``n`` [cycles/m]::

    G_d(n) = G_d(n0) · (n / n0)^(−w),      n0 = 0.1 cycles/m,  w = 2

with ``G_d(n0)`` the class's geometric mean (``CLASS_PSD``, m³): A 16·10⁻⁶, B 64·10⁻⁶, C 256·10⁻⁶,
… doubling twice per class up to H.  A profile of length ``L`` sampled every ``ds`` is generated
as a sum of cosines on the discrete frequencies ``n_k = k/L`` inside the band
``[n_min, n_max]`` (the standard's band is 0.011–2.83 cycles/m)::

    h(s) = Σ_k √(2·G_d(n_k)·Δn) · cos(2π·n_k·s + φ_k),      Δn = 1/L,  φ_k uniform in [0, 2π)

evaluated with one inverse real FFT.  Its mean square is exactly ``Σ G_d(n_k)·Δn`` (the
band's PSD integral on that grid); the profile is periodic in ``L``.  A point-contact tyre model
sees the profile as it is; :func:`enveloped` gives what a tyre's contact patch passes.

Tyre enveloping
---------------
A tyre does not follow a short wave: its contact patch bridges it.  The simplest model of this
(a line contact of uniform pressure, one of the linear enveloping filters of Bereś, "Linear
models of tyre enveloping properties", *Int. J. Vehicle Design* 8(4/5/6):485–503, 1987,
doi:10.1504/IJVD.1987.061214) is the moving average of the height over the contact length
``ℓ``::

    h_e(s) = (1/ℓ) ∫ h(u) du over [s − ℓ/2, s + ℓ/2],     |H(n)| = |sin(π·n·ℓ)/(π·n·ℓ)|

which passes long waves, halves the amplitude at ``n ≈ 0.6/ℓ`` and removes the wave of length
``ℓ`` (its first zero).  Over a step it gives a ramp of length ``ℓ`` where a tyre gives a
rounded one: the tandem-cam model of Schmeitz (TU Delft thesis, 2004) is the better filter
for sharp obstacles and is not implemented.  :func:`contact_length` gives ``ℓ`` as the chord
of the deflected tyre, ``2·√(2Rδ − δ²)`` (radius ``R``, deflection ``δ``).

Discrete obstacles
------------------
:func:`bump`: a cosine bump ``h = H/2·(1 − cos(2π(s − s0)/ℓ))`` over its length ``ℓ``.
:func:`pothole`: a dip of depth ``D`` with a flat bottom and cosine edges of length ``edge``
(a sharp-edged pothole is a step the point-contact tyre could not roll over smoothly).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..errors import ExleafError

#: Reference spatial frequency of ISO 8608 [cycles/m] and the waviness exponent.
N0 = 0.1
WAVINESS = 2.0
#: Geometric-mean ``G_d(n0)`` of each ISO 8608 class [m³].
CLASS_PSD = {c: 16e-6 * 4.0**i for i, c in enumerate("ABCDEFGH")}
#: The standard's spatial-frequency band [cycles/m].
ISO_BAND = (0.011, 2.83)


@dataclass(frozen=True)
class RoadProfile:
    """A road height profile sampled along the road.

    Attributes
    ----------
    s : ndarray
        Distance along the road [m], increasing, evenly spaced.
    h : ndarray
        Height [m] (up positive).
    name : str
    """

    s: np.ndarray
    h: np.ndarray
    name: str = "road"

    def __post_init__(self):
        s = np.asarray(self.s, dtype=float)
        h = np.asarray(self.h, dtype=float)
        if s.ndim != 1 or s.shape != h.shape or s.size < 2:
            raise ExleafError("a road profile needs 1-D distance and height arrays of equal length >= 2")
        if not (np.all(np.isfinite(s)) and np.all(np.isfinite(h))) or np.any(np.diff(s) <= 0):
            raise ExleafError("road distances must increase strictly and heights be finite")
        object.__setattr__(self, "s", s)
        object.__setattr__(self, "h", h)

    @property
    def spacing(self) -> float:
        return float(self.s[1] - self.s[0])

    @property
    def length(self) -> float:
        return float(self.s[-1] - self.s[0])

    def height(self, s) -> np.ndarray:
        """Height [m] at distances ``s`` [m] (linear interpolation; flat beyond the ends)."""
        return np.interp(s, self.s, self.h)

    def slope(self, s) -> np.ndarray:
        """Slope dh/ds [-] at distances ``s`` (of the piecewise-linear profile)."""
        dh = np.diff(self.h) / np.diff(self.s)
        i = np.clip(np.searchsorted(self.s, s, side="right") - 1, 0, dh.size - 1)
        inside = (np.asarray(s) >= self.s[0]) & (np.asarray(s) < self.s[-1])
        return np.where(inside, dh[i], 0.0)

    def under_wheel(self, t, speed: float, offset: float = 0.0):
        """Height [m] and its rate [m/s] under a wheel at ``s = offset + speed·t``."""
        s = offset + float(speed) * np.asarray(t, dtype=float)
        return self.height(s), float(speed) * self.slope(s)

    def shifted(self, distance: float) -> "RoadProfile":
        """The same profile starting ``distance`` [m] further down the road (a flat lead-in)."""
        return RoadProfile(self.s + float(distance), self.h, self.name)


def _check(name: str, value: float, positive: bool = True) -> float:
    v = float(value)
    if not np.isfinite(v) or (positive and v <= 0):
        raise ExleafError(f"{name} must be a positive finite number, got {value!r}")
    return v


def iso8608_psd(n, road_class: str | None = None, gd_n0: float | None = None) -> np.ndarray:
    """``G_d(n)`` [m³] of an ISO 8608 class (or of a given ``G_d(n0)``) at ``n`` [cycles/m]."""
    if (road_class is None) == (gd_n0 is None):
        raise ExleafError("give either road_class or gd_n0")
    if road_class is not None:
        if road_class not in CLASS_PSD:
            raise ExleafError(f"unknown ISO 8608 class {road_class!r}; known: {', '.join(CLASS_PSD)}")
        gd_n0 = CLASS_PSD[road_class]
    return _check("gd_n0", gd_n0) * (np.asarray(n, dtype=float) / N0) ** (-WAVINESS)


def iso8608_profile(road_class: str, length: float, spacing: float = 0.05, band=ISO_BAND, seed: int = 0, lead_in: float = 0.0) -> RoadProfile:
    """A random ISO 8608 profile (see the module notes).

    Parameters
    ----------
    road_class : str
        ``"A"`` … ``"H"``.
    length : float
        Profile length [m] (also the lowest frequency step, ``Δn = 1/length``).
    spacing : float
        Sample spacing [m]; ``n_max`` is capped at the Nyquist frequency ``1/(2·spacing)``.
    band : (float, float)
        Spatial-frequency band [cycles/m].
    seed : int
        Seed of the random phases.
    lead_in : float
        Flat road [m] before the profile starts; with a lead-in the profile is faded in over
        its first 5 m (and is no longer exactly periodic).

    Returns
    -------
    RoadProfile
    """
    length = _check("length", length)
    spacing = _check("spacing", spacing)
    n_lo, n_hi = (float(v) for v in band)
    if not 0 < n_lo < n_hi:
        raise ExleafError(f"band must satisfy 0 < n_min < n_max, got {band}")
    N = int(round(length / spacing))
    if N < 8:
        raise ExleafError("road too short for its spacing (fewer than 8 samples)")
    n = np.arange(N // 2 + 1) / (N * spacing)
    dn = 1.0 / (N * spacing)
    inside = (n >= n_lo) & (n <= min(n_hi, 0.5 / spacing)) & (n > 0)
    amp = np.zeros_like(n)
    amp[inside] = np.sqrt(2.0 * iso8608_psd(n[inside], road_class) * dn)
    if inside.any() and n[inside][-1] == 0.5 / spacing:  # the Nyquist line is real-valued
        amp[np.flatnonzero(inside)[-1]] = 0.0
    phase = np.random.default_rng(seed).uniform(0.0, 2.0 * np.pi, n.size)
    h = np.fft.irfft(0.5 * N * amp * np.exp(1j * phase), N)
    if lead_in > 0:
        fade = np.clip(np.arange(N) * spacing / 5.0, 0.0, 1.0)
        h = np.concatenate((np.zeros(int(round(lead_in / spacing))), h * 0.5 * (1 - np.cos(np.pi * fade))))
    return RoadProfile(np.arange(h.size) * spacing, h, f"ISO 8608 class {road_class}")


def contact_length(radius: float, deflection: float) -> float:
    """Contact length [m] of a tyre of ``radius`` [m] pressed by ``deflection`` [m]: the chord
    ``2·√(2Rδ − δ²)`` of the undeformed circle at the road (see the module notes)."""
    R, d = _check("tyre radius", radius), _check("tyre deflection", deflection)
    if d >= R:
        raise ExleafError(f"tyre deflection {d} m is not below its radius {R} m")
    return float(2.0 * np.sqrt(2.0 * R * d - d * d))


def enveloped(profile: RoadProfile, length: float) -> RoadProfile:
    """The profile as a tyre of contact length ``length`` [m] passes it: its moving average
    over ``length`` (see the module notes), on the same samples.

    The average is exact for the piecewise-linear profile (differences of its running
    integral); beyond the ends the profile is taken flat at its end heights.
    """
    length = _check("contact length", length)
    s, h = profile.s, profile.h
    area = np.concatenate(([0.0], np.cumsum(0.5 * (h[1:] + h[:-1]) * np.diff(s))))

    def integral(u):
        u = np.asarray(u, dtype=float)
        inside = np.interp(u, s, area)
        return inside + np.where(u < s[0], (u - s[0]) * h[0], 0.0) + np.where(u > s[-1], (u - s[-1]) * h[-1], 0.0)

    h_e = (integral(s + 0.5 * length) - integral(s - 0.5 * length)) / length
    return RoadProfile(s, h_e, f"{profile.name}, enveloped over {length:.3g} m")


def estimate_gd_n0(profile: RoadProfile, band=(0.05, 1.0)) -> float:
    """``G_d(n0)`` [m³] of a profile: the w = 2 line fitted to its periodogram in ``band``.

    The periodogram ``2·|H_k|²·ds/N`` averaged in log space times ``(n/n0)²``.
    """
    h = profile.h - profile.h.mean()
    N = h.size
    ds = profile.spacing
    H = np.fft.rfft(h)
    n = np.arange(H.size) / (N * ds)
    G = 2.0 * np.abs(H) ** 2 * ds / N
    sel = (n >= band[0]) & (n <= band[1])
    if sel.sum() < 5:
        raise ExleafError("profile too short to estimate its ISO 8608 level in that band")
    return float(np.exp(np.mean(np.log(G[sel] * (n[sel] / N0) ** WAVINESS))))


def iso8608_class(gd_n0: float) -> str:
    """ISO 8608 class whose band (between the geometric means' midpoints) holds ``gd_n0``."""
    gd_n0 = _check("gd_n0", gd_n0)
    letters = list(CLASS_PSD)
    i = int(np.clip(np.round(np.log(gd_n0 / CLASS_PSD["A"]) / np.log(4.0)), 0, len(letters) - 1))
    return letters[i]


def bump(height: float, length: float, start: float = 10.0, total: float = 30.0, spacing: float = 0.01) -> RoadProfile:
    """A cosine bump of ``height`` [m] and ``length`` [m] starting at ``start`` [m] on a flat road."""
    height = float(height)
    length = _check("bump length", length)
    s = np.arange(0.0, _check("total", total) + 0.5 * spacing, _check("spacing", spacing))
    u = (s - start) / length
    h = np.where((u >= 0) & (u <= 1), 0.5 * height * (1 - np.cos(2 * np.pi * u)), 0.0)
    return RoadProfile(s, h, f"bump {height * 1e3:g} mm x {length:g} m")


def pothole(depth: float, length: float, edge: float = 0.1, start: float = 10.0, total: float = 30.0, spacing: float = 0.01) -> RoadProfile:
    """A pothole ``depth`` [m] deep and ``length`` [m] long with cosine edges of length ``edge``."""
    depth = _check("pothole depth", depth)
    length = _check("pothole length", length)
    edge = _check("pothole edge", edge)
    if 2 * edge > length:
        raise ExleafError("pothole edges longer than half the pothole")
    s = np.arange(0.0, _check("total", total) + 0.5 * spacing, _check("spacing", spacing))
    u = s - start
    down = np.clip(u / edge, 0.0, 1.0)
    up = np.clip((length - u) / edge, 0.0, 1.0)
    shape = 0.5 * (1 - np.cos(np.pi * np.minimum(down, up)))
    return RoadProfile(s, -depth * shape, f"pothole {depth * 1e3:g} mm x {length:g} m")
