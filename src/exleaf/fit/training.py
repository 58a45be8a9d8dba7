r"""Training the network leaf-spring models: Levenberg–Marquardt with early stopping.

The algorithm is the classic ``trainlm`` recipe (seed §5.1, Hagan et al. 1996):

- inputs and target scaled to ``[-1, 1]`` over the whole data set (``mapminmax``);
- a random split into training and validation samples (``validation_fraction``);
- Nguyen–Widrow initial weights from a seeded generator;
- Levenberg–Marquardt on the training residuals in scaled units,
  :func:`scipy.optimize.least_squares` with ``method='lm'`` (MINPACK) and the analytic
  Jacobian of :func:`exleaf.laws.network.forward_and_jacobian`.  An epoch is one LM
  iteration; MINPACK offers no callback but evaluates the Jacobian once per accepted iterate,
  so the validation error is checked there, and training stops after ``max_fail`` epochs
  without improvement (MATLAB's ``max_fail = 6``), after ``max_epochs``, or when LM
  converges.  The weights with the lowest validation error are kept;
- ``restarts`` independent initialisations with seeds ``seed, seed + 1, ...``; the one with
  the lowest validation error wins, except for the laws that feed back their own force (the
  rate-independent network and the recurrent pair), whose restarts are judged by their
  free-run error on the training records (teacher-forced errors do not show instability).
  All seeds and errors are recorded in the report, so a run can be repeated exactly: the same
  seed gives the same weights, whatever ran before in the process (see :func:`_lm_run`).
  Nothing on the way calls the linear-algebra library: the layers sum in a fixed order
  (:func:`exleaf.laws.network.forward_scaled`), MINPACK has its own QR, and the force band is
  fitted by :func:`_polyfit`; so the weights do not depend on the BLAS kernel either.
- the rate-independent network is trained in its anchored form (see
  :class:`~exleaf.laws.network.TurningPointNetwork`), ``F = F_tp + net(u) - net(u_tp)``, and
  its force is clipped into the band of the training records' envelopes
  (:func:`enclosing_band`); its restarts are judged with the band on;
- held-out records (``validation``) replace the training records as the judge of restarts.

What makes the rate-independent network generalise whatever the seed is measured by
``python benchmarks/network_generalisation.py`` (five seeds, records never trained on, four
cases; its table, with the figures, is ``benchmarks/network_generalisation.md``): the force
band is what does it.  The reversal tolerance that does not take a coarsely sampled signal's
curvature for noise changes nothing on the current springs' records; selecting among restarts
on a held-out record instead of training on it does far worse, and a median of three networks
does no better at three times the cost.  :func:`seed_spread` measures such a spread.

MINPACK needs at least as many residuals as parameters (the weights and one guard parameter,
see :func:`_lm_run`).  A network with more weights than training samples (the 1-9-1 of the
seed's Fig. 3.36) gets zero residuals appended, which does not change the objective.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass, replace
from typing import NamedTuple

import numpy as np
from scipy.optimize import least_squares

from ..analysis.metrics import nrmse
from ..errors import ExleafError
from ..laws.network import (
    MODEL_RATE_INDEPENDENT,
    MODEL_RECURRENT,
    MODEL_VELOCITY,
    RecurrentNetworkPair,
    TurningPointNetwork,
    VelocityNetwork,
)
from ..laws.network_inputs import recurrent_inputs, smoothed_velocity, turning_point_inputs
from ..laws.network_mlp import MLP, forward_and_jacobian, forward_scaled, n_parameters, parse_architecture
from .force_band import enclosing_band
from .noise import noise_std

#: ``--kind`` value -> (model name, default architecture)
KINDS = {
    "velocity": (MODEL_VELOCITY, "2-15-1"),
    "rate-independent": (MODEL_RATE_INDEPENDENT, "3-15-1"),
    "recurrent": (MODEL_RECURRENT, "3-10-20-1"),
}


class Record(NamedTuple):
    """A measured record: time [s], displacement [m], force [N] (compression negative)."""

    time: np.ndarray
    displacement: np.ndarray
    force: np.ndarray
    name: str = "record"


@dataclass(frozen=True)
class TrainingOptions:
    """Settings of :func:`fit_mlp`, validated on construction.

    Attributes
    ----------
    seed : int
        Seed of the first initialisation and of the validation split.
    restarts : int
        Independent initialisations (seeds ``seed .. seed + restarts - 1``).
    validation_fraction : float
        Share of samples held out for early stopping, ``0 <= f < 0.9``; 0 trains to
        convergence (no early stopping).
    max_epochs : int
        Upper bound on LM iterations (epochs) per restart.
    max_fail : int
        Epochs without validation improvement before stopping.
    max_nfev : int
        Upper bound on residual evaluations per restart (MINPACK's own limit).
    max_samples : int or None
        Train on a seeded random subset of at most this many samples (the input and output
        ranges still come from all samples); None uses all.
    """

    seed: int = 0
    restarts: int = 3
    validation_fraction: float = 0.15
    max_epochs: int = 200
    max_fail: int = 6
    max_nfev: int = 2000
    max_samples: int | None = None

    def __post_init__(self):
        for name, low in (("seed", 0), ("restarts", 1), ("max_epochs", 1), ("max_fail", 1), ("max_nfev", 2)):
            v = getattr(self, name)
            if isinstance(v, bool) or not isinstance(v, (int, np.integer)) or v < low:
                raise ExleafError(f"{name} must be an integer >= {low}, got {v!r}")
            object.__setattr__(self, name, int(v))
        if self.max_samples is not None:
            m = self.max_samples
            if isinstance(m, bool) or not isinstance(m, (int, np.integer)) or m < 10:
                raise ExleafError(f"max_samples must be an integer >= 10 or None, got {m!r}")
            object.__setattr__(self, "max_samples", int(m))
        f = float(self.validation_fraction)
        if not 0.0 <= f < 0.9:
            raise ExleafError(f"validation_fraction must lie in [0, 0.9), got {f}")
        object.__setattr__(self, "validation_fraction", f)


def nguyen_widrow(sizes, rng: np.random.Generator) -> np.ndarray:
    """Initial weights: Nguyen–Widrow for tansig layers, small uniform for the output layer."""
    parts = []
    n_layers = len(sizes) - 1
    for layer, (n_in, n_out) in enumerate(zip(sizes[:-1], sizes[1:])):
        if layer < n_layers - 1:
            beta = 0.7 * n_out ** (1.0 / n_in)
            W = rng.uniform(-1.0, 1.0, (n_out, n_in))
            W *= beta / np.linalg.norm(W, axis=1, keepdims=True)
            b = beta * np.linspace(-1.0, 1.0, n_out) * np.sign(W[:, 0]) if n_out > 1 else rng.uniform(-beta, beta, 1)
        else:
            W = rng.uniform(-0.5, 0.5, (n_out, n_in))
            b = rng.uniform(-0.5, 0.5, n_out)
        parts += [W.ravel(), b]
    return np.concatenate(parts)


def fit_mlp(U, F, sizes, options: TrainingOptions = TrainingOptions(), anchor=None, return_all=False):
    """Train a feed-forward network ``sizes`` on inputs ``U`` and target ``F``.

    Parameters
    ----------
    U : array_like
        ``n x n_in`` inputs (physical units).
    F : array_like
        ``n`` targets [N].
    sizes : tuple of int or str
        Layer sizes, e.g. ``(2, 15, 1)`` or ``"2-15-1"``.
    options : TrainingOptions
    anchor : (U0, F0), optional
        Train the anchored model ``F0 + net(U) - net(U0)`` instead of ``net(U)``: the model
        passes exactly through ``F0`` where ``U = U0`` (used by the rate-independent network,
        whose branch must start at its turning point).
    return_all : bool
        Also return the network of every restart (in seed order).

    Returns
    -------
    net : MLP
        The restart with the lowest validation error (training error without validation).
    report : dict
        Seeds, epochs, errors (scaled mean squared error) of every restart, and the winner.
    nets : list of MLP
        Only with ``return_all``.
    """
    sizes = parse_architecture(sizes) if isinstance(sizes, str) else tuple(int(s) for s in sizes)
    U, F = _check_xy(U, F, sizes)
    U_all = U
    if anchor is not None:
        U0, F0 = _check_xy(anchor[0], anchor[1], sizes)
        if U0.shape != U.shape:
            raise ExleafError("anchor inputs need one row per training sample")
        U_all = np.vstack([U, U0])
    template = MLP(sizes, np.zeros(n_parameters(sizes)), U_all.min(axis=0), U_all.max(axis=0), float(F.min()), float(F.max()))
    A = template.scale_inputs(U)
    if anchor is None:
        A0, y = None, template.scale_output(F)
    else:
        A0, y = template.scale_inputs(U0), template.scale_output(F) - template.scale_output(F0)
    n_total = F.size
    if options.max_samples is not None and F.size > options.max_samples:
        keep = np.sort(np.random.default_rng(options.seed + 7919).choice(F.size, options.max_samples, replace=False))
        A, y = A[keep], y[keep]
        A0 = None if A0 is None else A0[keep]
    n = y.size
    split = np.random.default_rng(options.seed).permutation(n)
    n_val = int(round(options.validation_fraction * n))
    val, trn = np.sort(split[:n_val]), np.sort(split[n_val:])
    pick = lambda idx: (A[idx], None if A0 is None else A0[idx], y[idx])  # noqa: E731
    runs, thetas = [], []
    best = None
    for r in range(options.restarts):
        seed = options.seed + r
        theta, run = _lm_run(sizes, pick(trn), pick(val), seed, options)
        runs.append(run)
        thetas.append(theta)
        score = run["validation_mse"] if n_val else run["training_mse"]
        if best is None or score < best[0]:
            best = (score, theta, seed)
    report = {
        "architecture": "-".join(map(str, sizes)),
        "n_samples": int(n_total),
        "n_used": int(n),
        "n_training": int(trn.size),
        "n_validation": int(n_val),
        "anchored": anchor is not None,
        "options": asdict(options),
        "restarts": runs,
        "chosen_seed": best[2],
        "selected_by": "validation error",
    }
    if return_all:
        return template.with_theta(best[1]), report, [template.with_theta(t) for t in thetas]
    return template.with_theta(best[1]), report


def _check_xy(U, F, sizes):
    U = np.asarray(U, dtype=float)
    if U.ndim == 1:
        U = U[:, None]
    F = np.asarray(F, dtype=float).reshape(-1)
    if U.ndim != 2 or U.shape[1] != sizes[0] or U.shape[0] != F.size:
        raise ExleafError(f"training data need {sizes[0]} input column(s) and one target per row")
    if F.size < 2 or not (np.all(np.isfinite(U)) and np.all(np.isfinite(F))):
        raise ExleafError("training data need at least 2 finite samples")
    return U, F


def _model(sizes, theta, A, A0):
    y = forward_scaled(sizes, theta, A)
    return y if A0 is None else y - forward_scaled(sizes, theta, A0)


def _model_jacobian(sizes, theta, A, A0):
    J = forward_and_jacobian(sizes, theta, A)[1]
    return J if A0 is None else J - forward_and_jacobian(sizes, theta, A0)[1]


class _EarlyStop(Exception):
    """Raised inside MINPACK's Jacobian call to end a run (MINPACK has no callback)."""


def _lm_run(sizes, trn, val, seed, options):
    """One initialisation: one LM run, stopped early on the validation set.

    ``trn`` and ``val`` are ``(A, A0, y)``: scaled inputs, anchor inputs (or None), targets.
    MINPACK evaluates the Jacobian once per accepted iterate, so the Jacobian call is where
    an epoch ends: the validation error is checked there and the run is ended by an
    exception after ``max_fail`` epochs without improvement.

    MINPACK is given one parameter more than the network has, a guard that no residual
    depends on, whose Jacobian column (the last) is zero.  SciPy's C translation of ``qrfac``
    (seen in scipy 1.17.1 with valgrind) recomputes a column norm over one element too many;
    for the last column that element lies past the end of the Jacobian buffer, so a step, and
    the training after it, depended on whatever the heap held there (reruns of study 04 moved
    a few networks' errors).  A zero column never has its norm recomputed and stays last
    (pivoting moves only a strictly larger norm forward), so no read leaves the buffer; the
    over-read of the column before it reads the guard's zero.
    """
    A, A0, y = trn
    A_val, A0_val, y_val = val
    theta0 = nguyen_widrow(sizes, np.random.default_rng(seed))
    n_pad = max(0, theta0.size + 1 - y.size)
    track = {"best_theta": theta0, "best_val": np.inf, "fails": 0, "epochs": 0}

    def val_mse(th):
        return float(np.mean((_model(sizes, th, A_val, A0_val) - y_val) ** 2))

    def residuals(x):
        r = _model(sizes, x[:-1], A, A0) - y
        return np.concatenate([r, np.zeros(n_pad)]) if n_pad else r

    def jacobian(x):
        th = x[:-1]
        track["epochs"] += 1
        track["last"] = th.copy()
        if y_val.size:
            v = val_mse(th)
            if v < track["best_val"]:
                track.update(best_theta=th.copy(), best_val=v, fails=0)
            else:
                track["fails"] += 1
                if track["fails"] >= options.max_fail:
                    raise _EarlyStop
        if track["epochs"] > options.max_epochs:
            raise _EarlyStop
        J = np.zeros((y.size + n_pad, x.size))
        J[: y.size, :-1] = _model_jacobian(sizes, th, A, A0)
        return J

    stop = "converged"
    try:
        res = least_squares(residuals, np.append(theta0, 0.0), jac=jacobian, method="lm", x_scale="jac", max_nfev=options.max_nfev)
        theta = res.x[:-1]
        if res.status == 0:
            stop = "max_nfev"
    except _EarlyStop:
        theta = None
        stop = "validation" if track["fails"] >= options.max_fail else "max_epochs"
    if y_val.size:
        if theta is not None and val_mse(theta) < track["best_val"]:
            track.update(best_theta=theta, best_val=val_mse(theta))
        theta = track["best_theta"]
    elif theta is None:
        theta = track.get("last", theta0)
    train = float(np.mean((_model(sizes, theta, A, A0) - y) ** 2))
    return theta, {
        "seed": int(seed),
        "epochs": track["epochs"],
        "stop": stop,
        "training_mse": train,
        "validation_mse": track["best_val"] if y_val.size else None,
    }


# --------------------------------------------------------------------------------------------
# Leaf-spring networks from records
# --------------------------------------------------------------------------------------------


def as_records(records) -> list:
    """Records from :class:`Record` objects or ``(t, x, F[, name])`` tuples, checked."""
    out = []
    for i, r in enumerate(records):
        if not isinstance(r, Record):
            r = Record(*r) if len(r) == 4 else Record(*r, name=f"record{i + 1}")
        t, x, F = (np.ascontiguousarray(a, dtype=float) for a in r[:3])
        if not (t.shape == x.shape == F.shape) or t.ndim != 1:
            raise ExleafError(f"record {r.name}: time, displacement and force need the same length")
        if t.size < 5:
            raise ExleafError(f"record {r.name} has {t.size} sample(s); training needs at least 5")
        if not (np.all(np.isfinite(t)) and np.all(np.isfinite(x)) and np.all(np.isfinite(F))):
            raise ExleafError(f"record {r.name} contains NaN or infinite values")
        if np.any(np.diff(t) <= 0):
            raise ExleafError(f"record {r.name}: time must increase strictly")
        out.append(Record(t, x, F, str(r.name)))
    if not out:
        raise ExleafError("training needs at least one record")
    return out


def _free_run_nrmse(law, record: Record) -> float:
    """NRMSE of ``law`` run freely on ``record``; NaN for a record whose force is constant
    (a training record at rest is allowed, its error just cannot be scaled)."""
    if np.ptp(record.force) == 0:
        return float("nan")
    return nrmse(record.force, law.simulate(record.displacement, record.time))


def train_network(
    records,
    kind: str = "velocity",
    architecture: str | None = None,
    options: TrainingOptions = TrainingOptions(),
    velocity_window: int = 4,
    reversal_tolerance: float = 0.0,
    source: str = "",
    validation=(),
    force_band: bool = True,
):
    """Train a network leaf-spring law on measured records.

    Parameters
    ----------
    records : sequence of Record or (t, x, F[, name])
        Time [s], displacement [m], force [N]; each record starts at rest.
    kind : {"velocity", "rate-independent", "recurrent"}
        Model kind (see :mod:`exleaf.laws.network`).
    architecture : str, optional
        Layer sizes, e.g. ``"2-15-1"``; default per kind (2-15-1, 3-15-1, 3-10-20-1).
    options : TrainingOptions
    velocity_window : int
        Moving-average length of the velocity input (kind ``velocity``).
    reversal_tolerance : float or "auto"
        Turning-point dead band [m] (kind ``rate-independent``); ``"auto"``: see
        :func:`auto_reversal_tolerance`.
    source : str
        Provenance, stored in the model file.
    validation : sequence of Record or (t, x, F[, name])
        Held-out records, never trained on.  When given, the restart kept is the one with
        the lowest free-run NRMSE on them (instead of on the training records for the laws
        that feed back their own force, or the validation samples for the velocity kind),
        and their NRMSE is reported as ``validation_nrmse``.
    force_band : bool
        Kind ``rate-independent``: clip the force into the band that encloses every training
        sample (:func:`enclosing_band`, the loading and unloading envelopes seen in training).
        This keeps the network's own turning-point force from feeding an extrapolation back:
        on records it was not trained on, the largest error over five seeds fell from
        0.5-49 % to 0.4-2.0 % (``benchmarks/network_generalisation.md``).

    Returns
    -------
    law : VelocityNetwork, TurningPointNetwork or RecurrentNetworkPair
    report : dict
        Training report plus the simulated NRMSE on every training record (free run: the
        recurrent laws feed back their own force) and, with ``validation``, on every
        validation record.
    """
    if kind not in KINDS:
        raise ExleafError(f"unknown network kind {kind!r}; known: {', '.join(KINDS)}")
    records = as_records(records)
    held_out = as_records(validation) if len(validation) else []
    judged_on = held_out or records
    arch = parse_architecture(architecture or KINDS[kind][1])
    n_in = 2 if kind == "velocity" else 3
    if arch[0] != n_in:
        raise ExleafError(f"kind {kind!r} has {n_in} inputs; architecture {'-'.join(map(str, arch))} must start with {n_in}")
    meta = {"source": source}
    if kind == "velocity":
        U = np.vstack([np.column_stack([r.displacement, smoothed_velocity(r.displacement, r.time, velocity_window)]) for r in records])
        F = np.concatenate([r.force for r in records])
        net, rep, nets = fit_mlp(U, F, arch, options, return_all=True)
        law = VelocityNetwork(net, velocity_window, **meta)
        if held_out:
            law, rep = _select_free_run(
                [VelocityNetwork(n, velocity_window, **meta) for n in nets], held_out, rep, [r["seed"] for r in rep["restarts"]]
            )
    elif kind == "rate-independent":
        if isinstance(reversal_tolerance, str):
            if reversal_tolerance != "auto":
                raise ExleafError(f"reversal tolerance must be a length in m or 'auto', got {reversal_tolerance!r}")
            reversal_tolerance = auto_reversal_tolerance(records)
        rows, anchors = [], []
        for r in records:
            x_tp, F_tp = turning_point_inputs(r.displacement, r.force, reversal_tolerance)
            rows.append(np.column_stack([r.displacement, r.displacement - x_tp, F_tp]))
            anchors.append(np.column_stack([x_tp, np.zeros_like(x_tp), F_tp]))
        anchors = np.vstack(anchors)
        _, rep, nets = fit_mlp(
            np.vstack(rows), np.concatenate([r.force for r in records]), arch, options, anchor=(anchors, anchors[:, 2]), return_all=True
        )
        band = enclosing_band(records) if force_band else None
        law, rep = _select_free_run(
            [TurningPointNetwork(n, reversal_tolerance, **meta, force_band=band) for n in nets], judged_on, rep, [r["seed"] for r in rep["restarts"]]
        )
    else:
        law, rep = _train_recurrent(records, arch, options, meta, judged_on)
    rep = {
        "kind": kind,
        "model": law.model,
        "records": [r.name for r in records],
        **rep,
        "fit_nrmse": {r.name: _free_run_nrmse(law, r) for r in records},
    }
    if held_out:
        rep["validation_nrmse"] = {r.name: _free_run_nrmse(law, r) for r in held_out}
    law.training = rep
    return law, rep


def auto_reversal_tolerance(records) -> float:
    """Turning-point dead band [m] from the records: four displacement noise deviations.

    The noise is what :func:`exleaf.fit.noise.noise_std` (the identification's estimator, which
    does not read a coarse record's curvature as noise) finds in each record; the largest counts.
    """
    return 4.0 * max(noise_std(r.displacement) for r in records)


#: Training seeds of a five-seed spread: each run tries ``restarts`` initialisations from its
#: seed, so with 3 restarts the five runs use disjoint seeds 0-14.
FIVE_SEEDS = (0, 3, 6, 9, 12)


def seed_spread(records, test, seeds=FIVE_SEEDS, options: TrainingOptions = TrainingOptions(), **kwargs) -> dict:
    """NRMSE on a record not trained on, for a network trained with each of several seeds.

    Parameters
    ----------
    records : sequence of Record or (t, x, F[, name])
        Training records.
    test : Record or (t, x, F[, name])
        The record the networks are judged on (simulated freely from rest).
    seeds : sequence of int
        ``options.seed`` of each training run.
    options : TrainingOptions
        Everything else of the runs.
    **kwargs
        Passed to :func:`train_network` (``kind``, ``architecture``, ``validation``,
        ``force_band``, ``reversal_tolerance``...).

    Returns
    -------
    dict
        ``{seed: NRMSE}`` in the order of ``seeds``.
    """
    (test,) = as_records([test])
    out = {}
    for seed in seeds:
        law, _ = train_network(records, options=replace(options, seed=int(seed)), **kwargs)
        out[int(seed)] = nrmse(test.force, law.simulate(test.displacement, test.time))
    return out


def _train_recurrent(records, arch, options, meta, judged_on):
    x0 = np.array([r.displacement[0] for r in records])
    F0 = np.array([r.force[0] for r in records])
    k0 = float(np.dot(F0, x0) / np.dot(x0, x0)) if np.any(x0 != 0) else 0.0
    U_all, F_all, L_all = [], [], []
    for r in records:
        U, loading = recurrent_inputs(r.displacement, r.force, k0)
        moved = np.concatenate([[False], np.diff(r.displacement) != 0])  # the law holds F when x stays
        U_all.append(U[moved])
        F_all.append(r.force[moved])
        L_all.append(loading[moved])
    U, F, L = np.vstack(U_all), np.concatenate(F_all), np.concatenate(L_all)
    nets, reports = {}, {}
    for name, mask, offset in (("loading", L, 0), ("unloading", ~L, 1000)):
        if mask.sum() < 10:
            raise ExleafError(f"the records hold fewer than 10 {name} samples; the recurrent pair needs both")
        opts = TrainingOptions(**{**asdict(options), "seed": options.seed + offset})
        _, reports[name], nets[name] = fit_mlp(U[mask], F[mask], arch, opts, return_all=True)
    dt = float(np.median(np.concatenate([np.diff(r.time) for r in records])))
    pairs = [(a, b) for a in range(len(nets["loading"])) for b in range(len(nets["unloading"]))]
    laws = [RecurrentNetworkPair(nets["loading"][a], nets["unloading"][b], k0, dt, **meta) for a, b in pairs]
    seeds = [(reports["loading"]["restarts"][a]["seed"], reports["unloading"]["restarts"][b]["seed"]) for a, b in pairs]
    rep = {"architecture": "-".join(map(str, arch)), "networks": reports, "k0": k0}
    return _select_free_run(laws, judged_on, rep, seeds)


def _select_free_run(laws, records, report, seeds):
    """The law (one per restart, or per restart pair) with the lowest free-run error on ``records``.

    Laws that feed back their own force are chosen by what they will be used for: simulation
    from the initial state, not the teacher-forced validation error of each sample.
    """
    errors = [float(np.mean([_free_run_nrmse(law, r) for r in records])) for law in laws]
    errors = [e if np.isfinite(e) else np.inf for e in errors]
    i = int(np.argmin(errors))
    report = {
        **report,
        "selected_by": f"free-run NRMSE on {', '.join(r.name for r in records)}",
        "free_run_nrmse": [{"seed": s, "nrmse": e} for s, e in zip(seeds, errors)],
        "chosen_seed": seeds[i],
    }
    return laws[i], report


# --------------------------------------------------------------------------------------------
# Gray-box training data (seed, end of §5.1.2)
# --------------------------------------------------------------------------------------------


def graybox_records(law, x_min: float, x_max: float, fs: float = 20.0, ratios=(1.0, 2.0, 4.0, 8.0), seed: int = 11) -> list:
    """Training records generated by a physics-based law over the whole working range.

    For every frequency ratio ``r``: sine cycles over a grid of static loads (4 offsets at 20,
    40, 60 and 80 % of the range) and amplitudes (4, 10 and 18 % of the range), base period
    10 s, and one outer loop, base period 20 s, both run ``r`` times faster with the same
    samples per cycle; plus 300 s of band-limited random input (0.3 Hz) at ``fs``.

    Parameters
    ----------
    law : force law
        The generator, typically EPLS identified from the outer loop.
    x_min, x_max : float
        Working range [m].
    fs : float
        Sample rate [Hz] at ratio 1.
    ratios : sequence of float
        Frequency ratios to cover.
    seed : int
        Seed of the random input.

    Returns
    -------
    list of Record
    """
    from ..analysis.signals import outer_loop, random_signal, signal1, with_period_scaled

    span = x_max - x_min
    out = []
    for r in ratios:
        grid = signal1(x_min + span * np.array([0.2, 0.4, 0.6, 0.8]), span * np.array([0.04, 0.1, 0.18]), period=10.0, cycles=1, fs=fs)
        for sig in (grid, outer_loop(x_min, x_max, period=20.0, cycles=1, fs=fs)):
            sig = with_period_scaled(sig, r)
            out.append(Record(sig.time, sig.displacement, law.simulate(sig.displacement, sig.time), sig.name))
    rnd = random_signal(x_min, x_max, duration=300.0, fs=fs, cutoff=min(0.3, 0.2 * fs), seed=seed)
    out.append(Record(rnd.time, rnd.displacement, law.simulate(rnd.displacement, rnd.time), "random"))
    return out


def graybox_network(
    law,
    x_min: float,
    x_max: float,
    kind: str = "velocity",
    architecture=None,
    options: TrainingOptions = TrainingOptions(),
    fs: float = 20.0,
    ratios=(1.0, 2.0, 4.0, 8.0),
    **kwargs,
):
    """A network trained on :func:`graybox_records` of ``law``; returns ``(network, report)``."""
    records = graybox_records(law, x_min, x_max, fs=fs, ratios=ratios)
    net, report = train_network(
        records,
        kind,
        architecture,
        options,
        source=f"gray-box: trained on {getattr(law, 'name', 'law')} data over [{x_min:g}, {x_max:g}] m, frequency ratios {list(ratios)}",
        **kwargs,
    )
    return net, report
