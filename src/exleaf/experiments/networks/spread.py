"""The networks' five-seed spread on a record they never saw, on the study's records and on
springs kept aside.

Every network is trained on the outer loop and signal 1 once per seed of
:data:`exleaf.fit.training.FIVE_SEEDS` (each seed its restarts) and simulated freely from rest on
the random record.  The springs kept aside (:mod:`exleaf.experiments.aside`, Fancher laws no network was
developed on) are logged at a few samples per reversal (:func:`aside_records`).
"""

from __future__ import annotations

import numpy as np

from ...analysis.signals import outer_loop, random_signal, signal1
from ...fit.training import FIVE_SEEDS, Record, seed_spread
from ...laws import EPLS
from ...laws.fancher import QuadraticFancher
from ..aside import ASIDE_SPRINGS
from ..seeds import spread_case, spread_metrics
from .cases import error
from .records import SENSOR_NOISE, identify_epls

#: The aside springs the rate-independent network is judged on, and their sample rate [Hz]
#: (5-14 samples per reversal).
ASIDE_CASES = ("multileaf-like", "parabolic-like")
ASIDE_RATE = 1.0
#: Every network is trained on these records and judged on ``random``.
TRAINED_ON = ("outer", "signal1")
EPLS_REFERENCE = "EPLS from the outer loop"


def aside_records(name: str, fs: float = ASIDE_RATE) -> dict:
    """Outer loop, signal 1 and a random record of the aside spring ``name`` logged at ``fs``.

    The outer loop is 2 cycles of 20 s over the spring's working range, signal 1 two cycles of
    10 s about four static loads (20-80 % of the range) at three amplitudes (4, 10, 18 %), the
    random record 600 s (cut-off 0.08 Hz); sensor noise 10 um / 50 N (one generator, seed 0,
    in that order).

    Returns
    -------
    dict
        ``{"outer", "signal1", "random"}`` -> Record.
    """
    params, (lo, hi), _ = ASIDE_SPRINGS[name]
    span = hi - lo
    law = QuadraticFancher(params)
    rng = np.random.default_rng(0)
    signals = {
        "outer": outer_loop(lo, hi, period=20.0, cycles=2, fs=fs),
        "signal1": signal1(lo + span * np.array([0.2, 0.4, 0.6, 0.8]), span * np.array([0.04, 0.1, 0.18]), period=10.0, cycles=2, fs=fs),
        "random": random_signal(lo, hi, duration=600.0, fs=fs, cutoff=0.08, seed=7),
    }
    out = {}
    for key, sig in signals.items():
        F = law.simulate(sig.displacement)
        out[key] = Record(sig.time, sig.displacement + rng.normal(0, SENSOR_NOISE[0], F.size), F + rng.normal(0, SENSOR_NOISE[1], F.size), key)
    return out


def _case(recs, records, network, training, epls_error, seeds, target):
    spread = seed_spread([recs[n] for n in TRAINED_ON], recs["random"], seeds, **training)
    return spread_case(spread, records, network, TRAINED_ON, "random", {EPLS_REFERENCE: epls_error}, target)


def seed_spreads(recs, spring: str, epls_params, networks: dict, target_network: str, seeds=FIVE_SEEDS) -> dict:
    """The spread of every network on the study's records, and of one on each aside spring.

    Parameters
    ----------
    recs : dict
        The study's records (``outer``, ``signal1``, ``random``, ...).
    spring : str
        Their name, for the case labels.
    epls_params : EPLSParams
        EPLS identified from the study's outer loop (the reference mark).
    networks : dict
        ``{network label: training}``, ``training`` the keywords of
        :func:`exleaf.fit.training.seed_spread` (``options``, ``kind``, ``architecture``, ...).
    target_network : str
        The label in ``networks`` that carries the target (the others are shown for comparison),
        also trained on each aside spring (its reversal tolerance ``"auto"``, from those records).
    seeds : sequence of int

    Returns
    -------
    dict
        :func:`exleaf.experiments.seeds.spread_metrics`, cases labelled ``"<records>: <network>"``.
    """
    epls_error = error(EPLS(epls_params), recs["random"])
    cases = {
        f"{spring}: {label}": _case(recs, spring, label, training, epls_error, seeds, label == target_network) for label, training in networks.items()
    }
    for name in ASIDE_CASES:
        aside = aside_records(name)
        params, _ = identify_epls(aside["outer"])
        training = dict(networks[target_network], reversal_tolerance="auto")
        records = f"aside {name} ({ASIDE_RATE:g} Hz)"
        cases[f"{records}: {target_network}"] = _case(aside, records, target_network, training, error(EPLS(params), aside["random"]), seeds, True)
    return spread_metrics(cases)
