"""A progressive trailer leaf spring known by tabulated curves, and its records.

A spring of a family none of exleaf's identification was developed on: a trailer spring whose
helper leaf comes into contact about 65 mm into the stroke, so that the curves stiffen sharply
there (0.35 MN/m before, 1.25 MN/m after, over a few millimetres), with a friction band that
widens with the load (3 kN at the free position plus 17 % of the force: about 8 % of the
force range at mid-stroke), given as the tools give such springs: a loading and an unloading
table on an uneven grid (denser where the helper leaf engages) and a decay length of 2.5 mm,
the tabulated exponential law of Fancher et al. (SAE 800905; :mod:`exleaf.laws.fancher`).

:func:`trailer_record` gives its records as a rig would log them: an outer loop (25 s at
100 Hz) and random inputs, with 0.5 % of the force range of force noise and 50 µm of
displacement noise.
"""

from __future__ import annotations

import math

import numpy as np

from ..analysis.signals import Signal, outer_loop, random_signal
from ..laws.fancher import Fancher, FancherParams, Table

#: Compression [m] of the table's knots (denser where the helper leaf engages).
KNOTS = (0.0, 0.01, 0.02, 0.03, 0.04, 0.05, 0.058, 0.062, 0.066, 0.07, 0.074, 0.08, 0.09, 0.10, 0.115)
#: Stiffness [N/m] before the helper leaf and the helper leaf's own; where it engages [m] and
#: over how long [m].
MAIN_STIFFNESS, HELPER_STIFFNESS, CONTACT, CONTACT_WIDTH = 3.5e5, 9.0e5, 0.065, 0.003
#: The band's gap: a constant [N] and a share of the force.
GAP_CONSTANT, GAP_SHARE = 3000.0, 0.17
#: Decay length [m].
BETA = 0.0025
#: Working range [m] of the records (most and least compressed).
RANGE = (-0.105, -0.005)
#: Sensor noise: force as a share of the record's force range, displacement [m].
FORCE_NOISE, DISPLACEMENT_NOISE = 0.005, 50e-6


def _middle(c: float) -> float:
    """The curves' middle [N] at compression ``c`` [m] (compression negative)."""
    z = (c - CONTACT) / CONTACT_WIDTH
    softplus = z + math.log1p(math.exp(-z)) if z > 0 else math.log1p(math.exp(z))
    return -(MAIN_STIFFNESS * c + HELPER_STIFFNESS * CONTACT_WIDTH * softplus)


def trailer_spring(approach: str = "closed-form") -> FancherParams:
    """The trailer spring's tables and decay length (module notes)."""
    x = tuple(-c for c in reversed(KNOTS))
    middle = [_middle(-v) for v in x]
    gap = [GAP_CONSTANT + GAP_SHARE * abs(F) for F in middle]
    return FancherParams(
        Table(x, tuple(F - 0.5 * g for F, g in zip(middle, gap)), "loading"),
        Table(x, tuple(F + 0.5 * g for F, g in zip(middle, gap)), "unloading"),
        BETA,
        approach,
        "exleaf test spring: progressive trailer spring with a helper leaf",
    )


def trailer_record(signal: str, seed: int = 0, approach: str = "closed-form", noise: bool = True, fs: float = 100.0, duration: float | None = None):
    """A record ``(Signal, force [N], force without noise [N])`` of the trailer spring.

    Parameters
    ----------
    signal : {"outer", "random"}
        The outer loop (two cycles of 12.5 s, 25 s) or a band-limited random input (0.5 Hz,
        200 s unless ``duration`` says otherwise).
    seed : int
        Seed of the random input and of the noise.
    approach : {"closed-form", "integrated"}
        The law's form.
    noise : bool
        Add the sensor noise (:data:`FORCE_NOISE`, :data:`DISPLACEMENT_NOISE`).
    fs : float
        Sample rate [Hz].
    duration : float, optional
        Length [s] (the outer loop: whole cycles of 12.5 s).
    """
    lo, hi = RANGE
    if signal == "outer":
        cycles = 2.0 if duration is None else duration / 12.5
        sig = outer_loop(lo, hi, period=12.5, cycles=cycles, fs=fs)
    elif signal == "random":
        sig = random_signal(lo, hi, duration=200.0 if duration is None else duration, fs=fs, cutoff=0.5, seed=100 + seed)
    else:
        raise ValueError(f"trailer records exist for 'outer' and 'random', not {signal!r}")
    F = Fancher(trailer_spring(approach)).simulate(sig.displacement)
    if not noise:
        return sig, F, F
    rng = np.random.default_rng(seed)
    x_measured = sig.displacement + rng.normal(0.0, DISPLACEMENT_NOISE, F.size)
    F_measured = F + rng.normal(0.0, FORCE_NOISE * float(np.ptp(F)), F.size)
    return Signal(sig.time, x_measured, sig.name), F_measured, F
