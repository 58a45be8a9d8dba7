"""Networks rung: neural-network leaf-spring models, their generalisation, gray-box training.

Can a feed-forward network with displacement and velocity inputs (the seed's 2-35-1 and
2-15-1) emulate the multi-leaf spring; where does it fail to generalise; does training on
EPLS-generated data (gray-box) generalise better; does a network with rate-independent inputs
(``x``, ``x - x_tp``, ``F_tp``) remove the frequency dependence?  Seed §5.1; study 04.

:func:`run` computes the sub-experiments named in :attr:`Config.experiments` (in
:data:`EXPERIMENTS` order) on the rig records (:mod:`.records`); :func:`stage` is the
campaign's small case: the outer-loop-vs-all-loops comparison of one 2-15-1 network.
The ``seed_spread`` sub-experiment (:mod:`.spread`) trains the all-loops networks with five
seeds each and judges them on the unseen random record, also on springs kept aside.
"""

from __future__ import annotations

import time
from dataclasses import asdict, dataclass

import pandas as pd

from ...errors import ExleafError
from ...fit.training import FIVE_SEEDS, TrainingOptions, auto_reversal_tolerance, train_network
from ...laws import EPLS
from .. import Result, stage_result
from ..run_spec import decimate
from . import cases
from .records import identify_epls, measured_records
from .spread import seed_spreads

#: Sub-experiments in the order they run (metrics keys of the same names, ``models`` for
#: "every model on every record", ``cli_train_10k`` for ``cli_train``).
EXPERIMENTS = ("outer_vs_all", "noise", "toy", "neurons", "displacement", "frequency", "models", "graybox", "seed_spread", "cli_train")
#: Training options of the recurrent pair (two 3-10-20-1 networks, slower to train).
RECURRENT_OPTIONS = TrainingOptions(seed=0, restarts=2, max_epochs=100, max_samples=4000)
#: Model labels of the frequency table and of the every-record table.
VELOCITY, RATE_INDEPENDENT, RECURRENT, EPLS_LABEL = ("2-15-1 velocity input", "3-15-1 rate-independent", "recurrent 2x3-10-20-1", "EPLS (outer loop)")


#: The records :func:`run` reads from a user's ``data`` folder with the default :class:`Config`, as the
#: study's ``exleaf studies --data`` check reads them (:mod:`exleaf.studykit.needs`, without importing this).
NEEDS = {"all": ["multileaf_normal_{outer,signal1,random}"]}


@dataclass(frozen=True)
class Config:
    """The network rung's case (defaults: study 04).

    Attributes
    ----------
    spring : str
        Record name prefix in the data folder (``<spring>_outer.csv``, ...).
    experiments : tuple of str
        Sub-experiments to run (a subset of :data:`EXPERIMENTS`).
    architectures : tuple of str
        Velocity-input networks of the outer-loop-vs-all-loops comparison.
    hidden_neurons : tuple of int
        Hidden layer sizes of the neurons experiment (Fig 3.38).
    seed, restarts, max_epochs, max_samples : int
        Training options (:class:`exleaf.fit.training.TrainingOptions`) of every measured-record network.
    spread_networks : tuple of str
        Networks of the seed spread (of :data:`VELOCITY`, :data:`RATE_INDEPENDENT`,
        :data:`RECURRENT`); the rate-independent one is also judged on the aside springs.
    spread_seeds : tuple of int
        Training seeds of the seed spread.
    """

    spring: str = "multileaf_normal"
    experiments: tuple = EXPERIMENTS
    architectures: tuple = ("2-35-1", "2-15-1")
    hidden_neurons: tuple = (35, 25, 15, 9, 5, 3)
    seed: int = 0
    restarts: int = 3
    max_epochs: int = 200
    max_samples: int = 8000
    spread_networks: tuple = (RATE_INDEPENDENT, VELOCITY, RECURRENT)
    spread_seeds: tuple = FIVE_SEEDS

    def __post_init__(self):
        unknown = [e for e in self.experiments if e not in EXPERIMENTS]
        if unknown or not self.experiments:
            raise ExleafError(f"unknown network experiment(s) {unknown or '(none given)'}; known: {', '.join(EXPERIMENTS)}")
        if "seed_spread" in self.experiments and (
            RATE_INDEPENDENT not in self.spread_networks
            or not self.spread_seeds
            or not set(self.spread_networks) <= {VELOCITY, RECURRENT, RATE_INDEPENDENT}
        ):
            raise ExleafError(
                f"the seed spread needs seeds and networks among {VELOCITY!r}, {RATE_INDEPENDENT!r} "
                f"(required), {RECURRENT!r}; got {list(self.spread_networks)}"
            )

    @property
    def options(self) -> TrainingOptions:
        return TrainingOptions(seed=self.seed, restarts=self.restarts, max_epochs=self.max_epochs, max_samples=self.max_samples)


def all_loops_training(label, options, tol) -> dict:
    """Keywords of :func:`exleaf.fit.training.train_network` for the network ``label`` trained on
    the outer loop and signal 1 (``tol``: the rate-independent network's reversal tolerance [m])."""
    return {
        VELOCITY: dict(kind="velocity", architecture="2-15-1", options=options),
        RATE_INDEPENDENT: dict(kind="rate-independent", architecture="3-15-1", options=options, reversal_tolerance=tol),
        RECURRENT: dict(kind="recurrent", architecture="3-10-20-1", options=RECURRENT_OPTIONS),
    }[label]


def all_loops_model(label, recs, options, tol, epls_params):
    """The model ``label`` trained on the outer loop and signal 1 (EPLS: from the outer loop)."""
    if label == EPLS_LABEL:
        return EPLS(epls_params)
    return train_network([recs["outer"], recs["signal1"]], **all_loops_training(label, options, tol))[0]


def run(config: Config = Config(), data=None) -> Result:
    """Train and judge the networks of ``config`` on the records in ``data`` (default ``data/rig``).

    Returns
    -------
    Result
        ``metrics``: study 04's ``metrics.json``; ``tables``: ``nrmse`` (every model on every
        record), ``frequency``, ``neurons``; ``curves``: ``records`` (name -> Record) and one
        entry per sub-experiment (see :mod:`.cases`).
    """
    c, opts = config, config.options
    t_start = time.perf_counter()
    recs, source = measured_records(c.spring, data)
    tol = auto_reversal_tolerance([recs["outer"], recs["signal1"]])
    epls_params, epls_source = identify_epls(recs["outer"])
    rows, curves, tables = [], {"records": recs}, {}
    metrics = {
        "data_source": source,
        "epls": {"source": epls_source, **epls_params.to_dict()},
        "reversal_tolerance_m": tol,
        "training_options": asdict(opts),
    }
    trained = {}  # the all-loops models the later experiments share, each trained once
    chosen = set(c.experiments)
    if "outer_vs_all" in chosen:
        metrics["outer_vs_all"], curves["outer_vs_all"], nets = cases.outer_vs_all(recs, rows, opts, c.architectures)
        if ("2-15-1", "all loops") in nets:
            trained[VELOCITY] = nets[("2-15-1", "all loops")]
    if "noise" in chosen:
        metrics["noise"], curves["noise"] = cases.noise(recs, rows, opts)
    if "toy" in chosen:
        metrics["toy"], curves["toy"] = cases.toy()
    if "neurons" in chosen:
        metrics["neurons"], curves["neurons"], tables["neurons"] = cases.neurons(recs, rows, opts, c.hidden_neurons)

    def model(label):
        if label not in trained:
            trained[label] = all_loops_model(label, recs, opts, tol, epls_params)
        return trained[label]

    if "displacement" in chosen:
        metrics["displacement"], curves["displacement"] = cases.displacement(recs, rows, model(VELOCITY))
    if "frequency" in chosen:
        models = {label: model(label) for label in (VELOCITY, EPLS_LABEL, RATE_INDEPENDENT, RECURRENT)}
        metrics["frequency"], curves["frequency"], tables["frequency"] = cases.frequency(recs, rows, models)
    if "models" in chosen:
        models = {label: model(label) for label in (RATE_INDEPENDENT, RECURRENT, VELOCITY)}
        metrics["models"] = cases.every_record(recs, rows, models)
        curves["models"] = {n: cases.simulate(models[RATE_INDEPENDENT], recs[n]) for n in ("signal1", "random")}
    if "graybox" in chosen:
        metrics["graybox"], curves["graybox"] = cases.graybox(recs, rows, opts, epls_params, tol)
    if "seed_spread" in chosen:
        metrics["seed_spread"] = seed_spreads(
            recs,
            c.spring,
            epls_params,
            {label: all_loops_training(label, opts, tol) for label in c.spread_networks},
            RATE_INDEPENDENT,
            c.spread_seeds,
        )
    if "cli_train" in chosen:
        metrics["cli_train_10k"] = cases.time_cli_train()
    metrics["study_wall_time_s"] = time.perf_counter() - t_start
    tables["nrmse"] = pd.DataFrame(rows, columns=["experiment", "model", "record", "nrmse"])
    return Result(metrics=metrics, tables=tables, curves=curves)


def verdicts(m: dict) -> list:
    """The issue's "must show" items, each as ``(claim, measured, holds)`` (all experiments run)."""
    oa, f, gb = m["outer_vs_all"], m["frequency"], m["graybox"]["mean_nrmse"]
    e_all, e_outer = oa["2-15-1 all loops"]["signal1"], oa["2-15-1 outer loop only"]["signal1"]
    ratios = sorted(next(iter(f.values())), key=float)
    vel = [f[VELOCITY][r] for r in ratios]

    def flat(model):
        return max(f[model].values()) - min(f[model].values())

    out = [
        ("2-15-1 trained on all loops reproduces signal 1 within 3 % NRMSE", f"{100 * e_all:.2f} %", e_all < 0.03),
        (
            "trained on the outer loop only it does markedly worse on signal 1's inner loops",
            f"{100 * e_outer:.2f} % ({e_outer / e_all:.1f} x)",
            e_outer > 1.5 * e_all,
        ),
        (
            "velocity-input network's error grows with the frequency ratio",
            " -> ".join(f"{100 * v:.2f}" for v in vel) + " %",
            all(b > a for a, b in zip(vel, vel[1:])),
        ),
        ("EPLS's error does not grow with frequency", f"spread {100 * flat(EPLS_LABEL):.2f} points", flat(EPLS_LABEL) < 0.01),
        ("rate-independent network's error stays flat", f"spread {100 * flat(RATE_INDEPENDENT):.2f} points", flat(RATE_INDEPENDENT) < 0.01),
    ]
    for kind in ("velocity 2-15-1", "rate-independent 3-15-1"):
        a, b = gb[f"{kind}, gray-box (EPLS data)"], gb[f"{kind}, measured records"]
        out.append((f"gray-box {kind} generalises better than measured-only (mean held-out NRMSE)", f"{100 * a:.2f} % vs {100 * b:.2f} %", a < b))
    spread = m["seed_spread"]
    for label, case in spread["cases"].items():
        if case["target"]:
            records = label.split(":")[0]
            out.append(
                (
                    f"rate-independent 3-15-1 (outer loop + signal 1) within {100 * spread['target_nrmse']:g} % "
                    f"NRMSE on the unseen random record for every seed ({len(case['nrmse_by_seed'])}): {records}",
                    f"worst {100 * case['worst']:.2f} %",
                    case["every_seed_within_target"],
                )
            )
    t = m["cli_train_10k"]["wall_time_s"]
    # the page shows the verdict only: the seconds differ on every run (they are in timings.json)
    out.append(("`exleaf train` on a 10 000-sample record under a minute", "under 60 s" if t < 60 else "60 s or more", t < 60))
    return out


#: The campaign's small case: one 2-15-1 network trained on the outer loop and on all loops.
STAGE_CONFIG = Config(experiments=("outer_vs_all",), architectures=("2-15-1",), restarts=1)


def stage(spec: dict) -> dict:
    """Campaign stage ``networks``: :data:`STAGE_CONFIG` on the records of the run's spring and layout.

    The records are ``<spring>_<layout>_*.csv`` in ``data/rig`` (the rig's outer loop and
    signal 1).  Metrics: the NRMSE of the outer-loop-only and the all-loops network on each
    record (``nrmse`` is the all-loops network on signal 1, the inner loops); cost: the
    wall time of the rung.
    """
    config = Config(**{**asdict(STAGE_CONFIG), "spring": f"{spec['spring']}_{spec['layout']['name']}"})
    t0 = time.perf_counter()
    result = run(config)
    cost = time.perf_counter() - t0
    oa = result.metrics["outer_vs_all"]
    metrics = {"nrmse": oa["2-15-1 all loops"]["signal1"]}
    for label, key in (("outer loop only", "outer_only"), ("all loops", "all_loops")):
        for rec, e in oa[f"2-15-1 {label}"].items():
            metrics[f"nrmse_{key}_{rec}"] = e
    s1 = result.curves["records"]["signal1"]
    trace = None
    if spec.get("trace_points"):
        trace = decimate(
            spec["trace_points"],
            time=s1.time,
            displacement=s1.displacement,
            force=s1.force,
            predicted=result.curves["outer_vs_all"]["2-15-1 all loops"],
        )
    return stage_result(metrics, cost, row={"architecture": "2-15-1", "n_samples": int(s1.time.size)}, trace=trace)
