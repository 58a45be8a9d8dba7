"""Test springs of families exleaf's identification was not developed on, and their records.

Three families, pure numpy, reproducible by seed:

- ``fancher-*``: tabulated curves (Fancher et al., SAE 800905; :mod:`exleaf.laws.fancher`)
  whose envelopes stiffen towards both ends of the stroke, with a narrow band (a gap of a few
  per cent of the force) and a decay length ``β`` of 1, 3 or 8 mm.
- ``iwan-*``: an Iwan model: a linear spring in parallel with ``N`` Jenkins elements (a spring
  in series with a Coulomb slider), the slip forces drawn from a distribution; the elements
  slip one after the other after a reversal (progressive slip, a Masing-type loop).
- ``boucwen-*``: a Bouc–Wen hysteretic spring in its rate-independent form, integrated in
  displacement: ``F = α·k·x + (1 − α)·k·z`` with
  ``dz/dx = A − (γ + β_bw·sign(dz·z))·|z|^n`` (``dz`` the displacement increment's sign),
  sub-stepped so that every substep moves ``z`` by a small part of its range.

Each spring has an outer loop, sine cycles about static loads and a band-limited random record,
with sensor noise (10 µm displacement, 0.3 % of the force range force), sized like the shipped
springs (stroke −100 … −20 mm, forces of tens of kilonewtons, compression negative).

:data:`ASIDE` names the springs kept out of development: fixed when this module was written,
before any identification was run on them; the benchmark
(``benchmarks/identification_families.py``) reports on those.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ..analysis.signals import Signal, outer_loop, random_signal, signal1
from ..laws.fancher import Fancher, FancherParams, Table

#: Working range [m] of every test spring's records (most and least compressed).
RANGE = (-0.10, -0.02)
#: Sensor noise: displacement [m] and force as a share of the record's force range.
DISPLACEMENT_NOISE, FORCE_NOISE = 1e-5, 0.003


@dataclass(frozen=True)
class IwanSpring:
    """A linear spring ``k0`` [N/m] in parallel with Jenkins elements (stiffness ``k`` [N/m] and
    slip force ``slip`` [N] each; every element starts unloaded at the record's first sample)."""

    k0: float
    k: tuple
    slip: tuple

    def simulate(self, x) -> np.ndarray:
        """Force [N] along displacement ``x`` [m]."""
        x = np.asarray(x, dtype=float)
        k, fs = np.asarray(self.k), np.asarray(self.slip)
        f = np.zeros_like(k)
        out = np.empty_like(x)
        prev = x[0]
        for i, xi in enumerate(x):
            f = np.clip(f + k * (xi - prev), -fs, fs)
            prev = xi
            out[i] = self.k0 * xi + f.sum()
        return out


@dataclass(frozen=True)
class BoucWenSpring:
    """Rate-independent Bouc–Wen spring (module notes): stiffness ``k`` [N/m], share ``alpha`` of the
    elastic part, ``A`` [-], ``beta``, ``gamma`` [1/m^n], exponent ``n``; ``z`` [m] starts at 0."""

    k: float
    alpha: float
    A: float
    beta: float
    gamma: float
    n: float
    substep: float = 2e-5

    @property
    def z_max(self) -> float:
        """The hysteretic displacement's limit ``(A / (β + γ))^(1/n)`` [m]."""
        return (self.A / (self.beta + self.gamma)) ** (1.0 / self.n)

    def simulate(self, x) -> np.ndarray:
        """Force [N] along displacement ``x`` [m] (explicit midpoint substeps of at most ``substep``)."""
        x = np.asarray(x, dtype=float)
        z, out = 0.0, np.empty_like(x)

        def rate(z, d):
            return self.A - (self.gamma + self.beta * np.sign(d * z)) * abs(z) ** self.n

        out[0] = self.k * self.alpha * x[0]
        for i in range(1, x.size):
            dx = x[i] - x[i - 1]
            m = max(1, int(np.ceil(abs(dx) / self.substep)))
            h = dx / m
            for _ in range(m):
                z_mid = z + 0.5 * h * rate(z, h)
                z = z + h * rate(z_mid, h)
            out[i] = self.k * (self.alpha * x[i] + (1.0 - self.alpha) * z)
        return out


def _fancher_spring(beta: float, gap_share: float, stiffening: float) -> FancherParams:
    """Tables over −110 … −10 mm: 0.8 MN/m at mid-stroke, ``stiffening`` more at either end (cubic
    in the distance from mid-stroke), the band's gap ``gap_share`` of the force plus 1 kN."""
    x = np.linspace(-0.11, -0.01, 13)
    mid, half = -0.06, 0.05
    middle = 0.8e6 * x + 0.8e6 * stiffening * half * ((x - mid) / half) ** 3 / 3.0
    gap = 1000.0 + gap_share * np.abs(middle)
    return FancherParams(
        Table(tuple(x), tuple(middle - 0.5 * gap), "loading"),
        Table(tuple(x), tuple(middle + 0.5 * gap), "unloading"),
        beta,
        "closed-form",
        f"exleaf test spring: stiffening ends, narrow band, beta {1e3 * beta:g} mm",
    )


def _iwan(n: int, k_total: float, share: float, median: float, spread: float, seed: int) -> IwanSpring:
    """``n`` equal Jenkins elements sharing ``share`` of ``k_total`` [N/m]; each slips after a
    displacement drawn lognormal about ``median`` [m] (log standard deviation ``spread``)."""
    rng = np.random.default_rng(seed)
    k = share * k_total / n
    slip = np.sort(k * median * np.exp(spread * rng.standard_normal(n)))
    return IwanSpring(k0=(1.0 - share) * k_total, k=tuple(np.full(n, k)), slip=tuple(slip))


@dataclass(frozen=True)
class TestSpring:
    """A test spring: its family, a short character, and the law (``simulate(x) -> F``)."""

    family: str
    character: str
    law: object = field(repr=False)

    def force(self, x) -> np.ndarray:
        """Noise-free force [N] along displacement ``x`` [m]."""
        if isinstance(self.law, FancherParams):
            return Fancher(self.law).simulate(x)
        return self.law.simulate(x)


#: The test springs by name.
TEST_SPRINGS = {
    "fancher-b1": TestSpring("fancher", "stiffening ends (+40 %), gap 3 % + 1 kN, beta 1 mm", _fancher_spring(0.001, 0.03, 0.4)),
    "fancher-b3": TestSpring("fancher", "stiffening ends (+60 %), gap 5 % + 1 kN, beta 3 mm", _fancher_spring(0.003, 0.05, 0.6)),
    "fancher-b8": TestSpring("fancher", "stiffening ends (+80 %), gap 4 % + 1 kN, beta 8 mm", _fancher_spring(0.008, 0.04, 0.8)),
    "iwan-uniform": TestSpring(
        "iwan", "20 Jenkins elements, 40 % of 0.9 MN/m, slip after 6 mm x e^(0.5 N(0,1))", _iwan(20, 0.9e6, 0.4, 0.006, 0.5, seed=1)
    ),
    "iwan-multileaf": TestSpring(
        "iwan", "multi-leaf-like: 40 elements, 60 % of 1.0 MN/m, slip after 10 mm x e^(0.8 N(0,1))", _iwan(40, 1.0e6, 0.6, 0.010, 0.8, seed=2)
    ),
    "boucwen-soft": TestSpring(
        "bouc-wen", "k 0.8 MN/m, alpha 0.85, n 1, z_max 5 mm", BoucWenSpring(k=0.8e6, alpha=0.85, A=1.0, beta=100.0, gamma=100.0, n=1.0)
    ),
    "boucwen-progressive": TestSpring(
        "bouc-wen",
        "progressive slip: k 1.0 MN/m, alpha 0.8, n 0.6, z_max 8 mm",
        BoucWenSpring(k=1.0e6, alpha=0.8, A=1.0, beta=12.0, gamma=6.0, n=0.6),
    ),
}

#: Springs kept out of development (fixed before any result was seen): the benchmark reports on these.
ASIDE = ("fancher-b8", "iwan-multileaf", "boucwen-progressive")


def test_signal(kind: str, seed: int = 0, fs: float = 25.0, duration: float = 100.0) -> Signal:
    """A displacement record [m]: ``"outer"`` (two cycles of 20 s over :data:`RANGE`), ``"sine"``
    (2 cycles of 10 s at amplitudes 5 and 15 mm about −75, −60 and −45 mm) or ``"random"``
    (band-limited, 0.5 Hz, ``duration`` [s], random seed ``seed``); ``fs`` [Hz] sample rate."""
    lo, hi = RANGE
    if kind == "outer":
        return outer_loop(lo, hi, period=20.0, cycles=2, fs=fs)
    if kind == "sine":
        return signal1([-0.075, -0.06, -0.045], [0.005, 0.015], period=10.0, cycles=2, fs=fs)
    if kind == "random":
        return random_signal(lo, hi, duration=duration, fs=fs, seed=1000 + seed)
    raise ValueError(f"test-spring records are 'outer', 'sine' or 'random', not {kind!r}")


def test_record(name: str, kind: str, seed: int = 0, noise: bool = True, fs: float = 25.0, duration: float = 100.0):
    """A record ``(Signal, force [N], force without noise [N])`` of test spring ``name``.

    Parameters
    ----------
    name : str
        A key of :data:`TEST_SPRINGS`.
    kind : {"outer", "sine", "random"}
        The displacement signal (:func:`test_signal`).
    seed : int
        Seed of the random input and of the noise: the same seed gives the same record.
    noise : bool
        Add the sensor noise (:data:`DISPLACEMENT_NOISE`, :data:`FORCE_NOISE`).
    fs : float
        Sample rate [Hz].
    duration : float
        Length of a random record [s].
    """
    if name not in TEST_SPRINGS:
        raise ValueError(f"no test spring {name!r}; known: {', '.join(TEST_SPRINGS)}")
    sig = test_signal(kind, seed, fs, duration)
    F = TEST_SPRINGS[name].force(sig.displacement)
    if not noise:
        return sig, F, F
    rng = np.random.default_rng(seed)
    x = sig.displacement + rng.normal(0.0, DISPLACEMENT_NOISE, F.size)
    return Signal(sig.time, x, sig.name), F + rng.normal(0.0, FORCE_NOISE * float(np.ptp(F)), F.size), F
