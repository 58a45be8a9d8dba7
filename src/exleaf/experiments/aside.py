"""Records kept aside: springs that are *not* EPLS, for checking identification.

Each is a Fancher-type law (:class:`exleaf.laws.fancher.QuadraticFancher`: exponential transitions, optionally
curved envelopes), sized like the shipped springs.  Identification must carry from the
outer loop of such a spring to its random-input record; these records are generated with
fixed seeds, so the check is reproducible.  ``"progressive"`` is a spring whose envelopes
stiffen by about 36 % over the working stroke (slope 0.88 → 1.20 MN/m loading from -20 to
-100 mm), the kind of spring vehicle-dynamics tools describe by tabulated curves: EPLS with
lines through the origin reads its curvature as hysteresis.
"""

from __future__ import annotations

import numpy as np

from ..analysis.signals import Signal, outer_loop, random_signal
from ..laws.fancher import QuadraticFancher, QuadraticFancherParams

#: name -> (law parameters, working range [m], character)
ASIDE_SPRINGS = {
    "multileaf-like": (
        QuadraticFancherParams(k_L=1.0e6, k_UL=0.8e6, beta=0.006),
        (-0.10, -0.02),
        "wide loop, slow transition (decay length 6 mm), straight envelopes",
    ),
    "parabolic-like": (
        QuadraticFancherParams(k_L=0.62e6, k_UL=0.58e6, beta=0.0015, c_L=4e5, c_UL=4e5),
        (-0.10, -0.02),
        "narrow loop, fast transition (1.5 mm), envelopes stiffening by ~6 % at -100 mm",
    ),
    "progressive": (
        QuadraticFancherParams(k_L=0.8e6, k_UL=0.7e6, beta=0.004, c_L=2.0e6, c_UL=1.75e6),
        (-0.10, -0.02),
        "progressive: envelopes stiffening by ~36 % over the stroke, transition 4 mm",
    ),
}


def aside_record(name: str, signal: str, noise: bool = True, seed: int = 0, fs: float = 25.0):
    """A record ``(Signal, force)`` of an aside spring for ``signal`` "outer" or "random".

    Noise, when on: displacement 10 µm and force 50 N standard deviation (LVDT and load cell).
    ``fs`` [Hz] is the sample rate (a coarsely logging rig: a few Hz; the random input's
    band reaches 0.5 Hz, so ``fs`` must exceed 1 Hz).
    """
    if name not in ASIDE_SPRINGS:
        raise ValueError(f"no aside spring {name!r}; known: {', '.join(ASIDE_SPRINGS)}")
    params, (x_min, x_max), _ = ASIDE_SPRINGS[name]
    if signal == "outer":
        sig = outer_loop(x_min, x_max, period=20.0, cycles=2, fs=fs)
    elif signal == "random":
        sig = random_signal(x_min, x_max, duration=200.0, fs=fs, seed=seed + 7)
    else:
        raise ValueError(f"aside records exist for 'outer' and 'random', not {signal!r}")
    F = QuadraticFancher(params).simulate(sig.displacement)
    if noise:
        rng = np.random.default_rng(seed)
        sig = Signal(sig.time, sig.displacement + rng.normal(0, 1e-5, len(F)), sig.name)
        F = F + rng.normal(0, 50.0, len(F))
    return sig, F
