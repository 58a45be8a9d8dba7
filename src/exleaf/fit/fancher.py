r"""Identification of the tabulated exponential law (Fancher et al., SAE 800905) from a record.

The law (:mod:`exleaf.laws.fancher`) is a loading and an unloading table and a decay length
``β``; this module finds them from any record kind (outer loop, sine cycles, random input;
densely logged or coarse; with or without noise), in the steps of the EPLS identification
(:mod:`exleaf.fit.identify`):

1. Noise (:func:`exleaf.fit.noise.noise_std`) and the displacement made monotone between
   reversals larger than the noise (:func:`exleaf.fit.noise.monotone_path`).
2. The tables' knots: ``knots`` displacements spread evenly over the record's range, the same
   for both tables (a table is only known where the record went).
3. Start: each table a least-squares piecewise-linear fit (hat functions on the knots) of the
   samples moving in its direction, far from their last reversal where the record has enough
   of them; made monotone and ordered.  Three decay lengths (:data:`BETA_STARTS`, fractions of
   the displacement span) make the fixed, deterministic start set.
4. Least squares over the knot forces and ``β`` on the force residual, from the first turning
   point on (its measured force is the initial state, corrected by one more unknown).  The
   coordinates keep every candidate valid: the loading forces rise by ``exp`` increments, the
   band's gap ``g_j = F_U,j − F_L,j`` is ``exp`` above the smallest value that keeps the
   unloading table rising (``max(0, g_{j−1} − ΔF_L,j−1)``), ``β = span·exp(b)``.  The band's gap
   is taken to be smooth: its second differences over the knots enter the residual
   (:data:`GAP_SMOOTHING`).  Without that an outer loop, whose reversals are all at the ends of
   the range, lets the end knots of the tables trade against ``β`` (4.6 mm found for 3 mm on a
   noise-free record, and 1.2 % NRMSE instead of 0.1 % on the random record).
5. Speed: the law is rate independent and depends on the path only through its turning
   points, so the force at the samples kept is the same whether the others are simulated or
   not.  The least squares runs on every reversal of the path and an even subsample
   (:data:`FIT_SAMPLES` in all), the report on the whole record.
6. Report (:class:`exleaf.fit.report.FitReport`): NRMSE, dissipated-energy error, noise,
   standard errors from the least-squares Jacobian, coordinates at a bound.
"""

from __future__ import annotations

import math

import numpy as np

from ..analysis.metrics import energy_error, nrmse, turning_indices
from ..errors import ExleafError
from ..laws.fancher import APPROACHES, Fancher, FancherParams, Table, _simulate, kernel_arrays
from .covariance import covariance_block, covariance_from_jacobian, delta_method
from .identify import check_record
from .noise import bounded_by_residual, monotone_path, noise_std
from .report import FitReport, standard_errors

#: Knots per table unless told otherwise.
DEFAULT_KNOTS = 12
#: Start values of ``β`` as fractions of the record's displacement span.
BETA_STARTS = (0.005, 0.02, 0.06)
#: Samples of each chunk the noise of a long record is estimated on (:func:`chunked_noise_std`).
NOISE_CHUNK = 20_000
#: Weight of the band's smoothness (module notes, step 4): the second differences of the gap
#: between the tables, each counted as often as a knot interval holds samples.
GAP_SMOOTHING = 1.0
#: Samples the least squares runs on (every reversal of the path, the rest an even subsample).
FIT_SAMPLES = 30_000
#: Bounds of the log coordinates (increments and gaps in units of the force range; ``β`` in
#: units of the span): wide enough never to bind on a spring, the at-bound test reads them.
_LOG_LO, _LOG_HI = -25.0, 5.0
_BETA_LO, _BETA_HI = math.log(1e-4), math.log(2.0)
#: Distance from a bound [coordinate units] within which a coordinate counts as at the bound.
BOUND_MARGIN = 0.05


def _check(time, displacement, force, approach, knots):
    if approach not in APPROACHES:
        raise ExleafError(f"unknown approach {approach!r}; known: {', '.join(APPROACHES)}")
    if not (isinstance(knots, int) and 3 <= knots <= 40):
        raise ExleafError(f"knots must be a whole number from 3 to 40, got {knots!r}")
    x, F = check_record(time, displacement, force)
    if np.ptp(F) <= 0:
        raise ExleafError("record has no loop: the force never changes")
    return x, F


class Coordinates:
    """The unconstrained coordinates θ of two tables on one grid and ``β`` (module notes, step 4).

    ``θ = [F_L,0 / f, log(ΔF_L,j / f) (j < n−1), log(g_0 / f), log((g_j − lo_j) / f) (j >= 1), log(β / span)]``
    with ``f`` the record's force range.
    """

    def __init__(self, knots, force_unit: float, span: float):
        self.knots = np.asarray(knots, dtype=float)
        self.n = self.knots.size
        self.f = float(force_unit)
        self.span = float(span)
        n = self.n
        self.size = 2 * n + 1
        self.lower = np.full(self.size, _LOG_LO)
        self.upper = np.full(self.size, _LOG_HI)
        self.lower[0], self.upper[0] = -np.inf, np.inf
        self.lower[-1], self.upper[-1] = _BETA_LO, _BETA_HI

    def tables(self, theta):
        """``(F_L, F_U, β)``: the knot forces [N] and the decay length [m] of ``theta``."""
        n, f = self.n, self.f
        F_L = f * np.concatenate(([theta[0]], theta[0] + np.cumsum(np.exp(theta[1:n]))))
        F_U = np.empty(n)
        g = f * math.exp(theta[n])
        F_U[0] = F_L[0] + g
        for j in range(1, n):
            lo = max(0.0, g - (F_L[j] - F_L[j - 1]))
            g = lo + f * math.exp(theta[n + j])
            F_U[j] = F_L[j] + g
        return F_L, F_U, self.span * math.exp(theta[-1])

    def theta(self, F_L, F_U, beta):
        """Coordinates of knot forces and ``β``, moved into the admissible set where they are not in it."""
        n, f = self.n, self.f
        tiny = 1e-6 * f
        F_L = np.maximum.accumulate(np.asarray(F_L, dtype=float))
        rises = np.maximum(np.diff(F_L), tiny)
        th = np.empty(self.size)
        th[0] = F_L[0] / f
        th[1:n] = np.log(rises / f)
        F_L = F_L[0] + np.concatenate(([0.0], np.cumsum(rises)))
        g = max(F_U[0] - F_L[0], tiny)
        th[n] = math.log(g / f)
        for j in range(1, n):
            lo = max(0.0, g - (F_L[j] - F_L[j - 1]))
            g_j = max(F_U[j] - F_L[j] - lo, tiny)
            th[n + j] = math.log(g_j / f)
            g = lo + g_j
        th[-1] = math.log(min(max(beta / self.span, math.exp(_BETA_LO + 0.1)), math.exp(_BETA_HI - 0.1)))
        return np.clip(th, self.lower, self.upper)

    def params(self, theta, approach: str, source: str = "") -> FancherParams:
        F_L, F_U, beta = self.tables(theta)
        x = tuple(self.knots.tolist())
        return FancherParams(Table(x, tuple(F_L.tolist()), "loading"), Table(x, tuple(F_U.tolist()), "unloading"), beta, approach, source)

    def reported(self, theta) -> dict:
        """``{name: value}`` of the reported parameters: ``beta`` [m] and the knot forces [N]."""
        F_L, F_U, beta = self.tables(theta)
        out = {"beta": beta}
        out.update({f"loading_force_{j}": float(v) for j, v in enumerate(F_L)})
        out.update({f"unloading_force_{j}": float(v) for j, v in enumerate(F_U)})
        return out

    def at_bound(self, theta) -> list[str]:
        """Reported parameters whose coordinate ended within :data:`BOUND_MARGIN` of a bound."""
        n = self.n
        names = ["loading_force_0"] + [f"loading_force_{j}" for j in range(1, n)] + [f"unloading_force_{j}" for j in range(n)] + ["beta"]
        near = (theta - self.lower < BOUND_MARGIN) | (self.upper - theta < BOUND_MARGIN)
        return [name for name, hit in zip(names, near) if hit]


def chunked_noise_std(y, chunk: int = NOISE_CHUNK, chunks: int = 4) -> float:
    """:func:`exleaf.fit.noise.noise_std` of a long record from a few contiguous chunks spread
    over it (the median of their estimates): white noise is the same in every chunk, and the
    estimator's cost grows with the samples times the difference orders."""
    y = np.asarray(y, dtype=float)
    if y.size <= chunks * chunk:
        return noise_std(y)
    starts = np.linspace(0, y.size - chunk, chunks).astype(int)
    return float(np.median([noise_std(y[a : a + chunk]) for a in starts]))


def oversampling(x, sigma_x: float, most: int) -> int:
    """Samples per block over which an oversampled record can be averaged: how many samples
    the displacement takes to move by its noise (``σ_x`` [m]) at its median speed, at most
    ``most`` and at least 1.

    Averaging ``k`` samples divides the noise by ``sqrt(k)``; on a record logged far faster than
    it moves (an outer loop at kHz rates), the noise otherwise makes the path near each reversal
    a long flat stretch whose end the monotone path puts a few noise deviations too far, and the
    exponential approach starts from there.
    """
    x = np.asarray(x, dtype=float)
    lag = max(1, x.size // 2000)
    moves = np.abs(x[lag:] - x[:-lag])
    speed = max(float(np.median(moves)) - math.sqrt(2.0) * sigma_x, 0.0) / lag  # [m per sample]
    if speed <= 0.0:
        return max(1, int(most))
    return int(max(1, min(most, math.floor(sigma_x / speed))))


def _path_reversals(path) -> np.ndarray:
    """Indices of every sample where the path's direction changes (its extremes)."""
    dx = np.diff(path)
    moving = np.flatnonzero(dx != 0.0)
    if moving.size < 2:
        return np.empty(0, dtype=int)
    sign = np.sign(dx[moving])
    change = np.flatnonzero(sign[1:] != sign[:-1])
    return moving[change] + 1


def _hat_fit(x, F, knots):
    """Least-squares piecewise-linear fit (hat functions on ``knots``) of ``F(x)``; knot forces [N]."""
    n = knots.size
    i = np.clip(np.searchsorted(knots, x) - 1, 0, n - 2)
    w = (x - knots[i]) / (knots[i + 1] - knots[i])
    A = np.zeros((x.size, n))
    rows = np.arange(x.size)
    A[rows, i] += 1.0 - w
    A[rows, i + 1] += w
    reg = 1e-6 * np.eye(n) * max(1.0, float(np.sum(A * A)) / n)
    # a weak second-difference penalty fills knots the record hardly reached
    D = np.diff(np.eye(n), 2, axis=0) * math.sqrt(1e-3 * x.size / n)
    M = np.vstack([A, D, reg])
    rhs = np.concatenate([F, np.zeros(D.shape[0]), np.zeros(n)])
    return np.linalg.lstsq(M, rhs, rcond=None)[0]


def _start_tables(path, F, knots, span):
    """Loading and unloading knot forces [N] fitted to the samples moving in their direction."""
    dx = np.diff(path)
    x1, F1 = path[1:], F[1:]
    direction = np.sign(dx)
    # distance travelled since the last reversal, per sample
    moving = np.flatnonzero(direction != 0.0)
    starts = moving[np.flatnonzero(np.diff(np.concatenate(([0.0], direction[moving]))) != 0.0)]
    last = np.zeros(x1.size, dtype=int)
    last[starts] = starts
    last = np.maximum.accumulate(last)
    u = np.abs(x1 - path[last])
    out = []
    for d in (-1.0, 1.0):
        moving = direction == d
        far = moving & (u > 0.1 * span)
        use = far if np.count_nonzero(far) >= 4 * knots.size else moving
        if np.count_nonzero(use) < 2:
            raise ExleafError("record has no loop: it does not move both ways")
        out.append(_hat_fit(x1[use], F1[use], knots))
    F_L, F_U = out
    mid = 0.5 * (F_L + F_U)
    half = np.maximum(0.5 * (F_U - F_L), 1e-3 * np.ptp(F))
    return mid - half, mid + half


class _Problem:
    """The force residual on the fit samples from the first turning point, as a function of
    ``z = [θ, δ]`` (``δ`` corrects the measured force at that turning point, in 1 % of the force
    range; :class:`exleaf.fit.identify` does the same)."""

    def __init__(self, coords, approach, x, F, d_before, smoothing=GAP_SMOOTHING):
        self.coords, self.approach = coords, approach
        # the band's gap is smooth: its second differences as residual rows, each weighing as
        # many samples as one knot interval holds
        self.gap_weight = smoothing * math.sqrt(x.size / coords.n)
        self.x, self.F, self.d_before = x, F, d_before
        self.force_unit = 0.01 * float(np.ptp(F)) if np.ptp(F) > 0 else 1.0
        self.lower = np.append(coords.lower, -np.inf)
        self.upper = np.append(coords.upper, np.inf)

    def simulate(self, params, delta=0.0, x=None, F0=None):
        x = self.x if x is None else x
        F0 = (self.F[0] if F0 is None else F0) + delta * self.force_unit
        return Fancher(params).simulate(x, state=np.array([x[0], F0, x[0], F0, self.d_before]))

    def residual(self, z):
        # the kernel on the knot arrays directly: no parameter objects in the inner loop
        F_L, F_U, beta = self.coords.tables(z[:-1])
        grid = self.coords.knots
        F0 = self.F[0] + z[-1] * self.force_unit
        state = np.array([self.x[0], F0, self.x[0], F0, self.d_before])
        r = _simulate(self.x, state, self.approach == "integrated", beta, *kernel_arrays(grid, F_L, grid, F_U)) - self.F
        if self.gap_weight == 0.0:
            return r
        return np.concatenate((r, self.gap_weight * np.diff(F_U - F_L, 2)))

    def cost(self, z) -> float:
        return float(np.sum(self.residual(z) ** 2))

    def reported(self, z) -> dict:
        return self.coords.reported(z[:-1])

    def jacobian(self, z, r=None) -> np.ndarray:
        """Difference Jacobian of the residual [N per unit of z], steps kept inside the bounds:
        forward differences from ``r`` (the residual at ``z``) when given, else central ones."""
        cols = []
        for i in range(z.size):
            h = 1e-5 * max(1.0, abs(z[i]))
            up, dn = z.copy(), z.copy()
            up[i] = min(z[i] + h, self.upper[i])
            if r is not None and up[i] > z[i]:
                cols.append((self.residual(up) - r) / (up[i] - z[i]))
                continue
            dn[i] = max(z[i] - h, self.lower[i])
            cols.append((self.residual(up) - self.residual(dn)) / (up[i] - dn[i]))
        return np.column_stack(cols)

    def solve(self, z0, iterations: int = 60):
        """Levenberg–Marquardt from ``z0``, steps projected onto the bounds; ``(z, cost)``.

        Written out (no dense factorisation of the Jacobian: the normal equations are
        ``p × p``, formed by ``einsum``), because a threaded BLAS on a loaded machine made
        SciPy's trust-region solver spend seconds per iteration in the SVD of a thin matrix.
        """
        z = np.clip(np.asarray(z0, dtype=float), self.lower, self.upper)
        r = self.residual(z)
        cost = float(r @ r)
        lam = 1e-3
        for _ in range(iterations):
            J = self.jacobian(z, r)
            A = np.einsum("ij,ik->jk", J, J)
            g = np.einsum("ij,i->j", J, r)
            scale = np.diag(A) + 1e-12 * (np.max(np.diag(A)) + 1e-300)
            accepted = False
            for _ in range(12):
                try:
                    step = np.linalg.solve(A + lam * np.diag(scale), -g)
                except np.linalg.LinAlgError:
                    lam *= 10.0
                    continue
                z_new = np.clip(z + step, self.lower, self.upper)
                r_new = self.residual(z_new)
                c_new = float(r_new @ r_new)
                if c_new < cost:
                    accepted = True
                    gain = (cost - c_new) / cost
                    z, r, cost = z_new, r_new, c_new
                    lam = max(lam / 3.0, 1e-10)
                    break
                lam *= 4.0
            if not accepted or gain < 1e-9:
                break
        return z, cost


def _standard_errors(problem, z) -> tuple[dict, dict]:
    """:func:`exleaf.fit.report.standard_errors` of the fit, through the ``p × p`` factor ``R`` of
    the Jacobian (``RᵀR = JᵀJ``, by ``einsum`` and an eigendecomposition; the SVD of the thin
    Jacobian is what a threaded BLAS makes slow) and the residual scaled so that the
    estimator's ``Σr²/(n − p)`` stays that of the whole residual; and the covariance block of the
    reported parameters and of θ (:func:`exleaf.fit.covariance.covariance_block`, the fitted
    force at the first turning point marginalised out)."""
    r = problem.residual(z)
    J = problem.jacobian(z, r)
    n, p = J.shape
    w, V = np.linalg.eigh(np.einsum("ij,ik->jk", J, J))
    R = np.sqrt(np.clip(w, 0.0, None))[:, None] * V.T
    scaled = r * math.sqrt(1.0 / max(n - p, 1))
    cov_z = covariance_from_jacobian(R, scaled)
    names, cov = delta_method(problem.reported, z, cov_z)
    theta_names = [f"theta[{i}]" for i in range(p - 1)]
    block = covariance_block(names, cov, theta_names, z[:-1], cov_z[:-1, :-1])
    return standard_errors(problem.reported, z, R, scaled), block


def identify_fancher(
    time, displacement, force, approach: str = "closed-form", knots: int = DEFAULT_KNOTS, refine: bool = True, source: str | None = None
):
    """Identify the tabulated exponential law from a record (module notes).

    Parameters
    ----------
    time : array_like
        Sample times [s] (only checked: the law is rate independent).
    displacement : array_like
        Seat displacement [m], compression negative.
    force : array_like
        Spring force [N], compression negative.
    approach : {"closed-form", "integrated"}
        The form of the exponential approach the tables are identified for.
    knots : int
        Knots per table, over the record's displacement range.
    refine : bool
        Run the least squares (without it: the start with the best of :data:`BETA_STARTS`).
    source : str, optional
        Text for the parameters' ``source`` field.

    Returns
    -------
    params : FancherParams
    report : FitReport

    Raises
    ------
    ExleafError
        Unknown option, bad arrays, or a record without a loop.
    """
    x, F = _check(time, displacement, force, approach, knots)
    n_samples = int(x.size)
    notes: list[str] = []
    sigma_x, sigma_F = chunked_noise_std(x), chunked_noise_std(F)
    k = oversampling(x, sigma_x, x.size // FIT_SAMPLES)
    if k > 1:  # an oversampled record: its block means (the law is rate independent)
        m = x.size // k
        x, F = x[: m * k].reshape(m, k).mean(axis=1), F[: m * k].reshape(m, k).mean(axis=1)
        notes.append(
            f"oversampled record: fitted and reported on the means of blocks of {k} samples "
            f"(displacement noise {sigma_x:.3g} m against {sigma_x / math.sqrt(k):.3g} m)"
        )
    sigma_path = sigma_x / math.sqrt(k)
    span = float(np.ptp(x))
    path, _ = monotone_path(x, tol=6.0 * sigma_path)
    if np.any(path != x):
        notes.append(f"displacement noise {sigma_path:.3g} m: simulated on the displacement made monotone between reversals larger than the noise")
    tps = turning_indices(path, tol=max(8.0 * sigma_path, 0.05 * span))
    if tps.size < 2:
        raise ExleafError(f"record has no loop: found {tps.size} turning point(s), need at least 2")
    grid = np.linspace(float(np.min(path)), float(np.max(path)), knots)
    coords = Coordinates(grid, float(np.ptp(F)), span)

    # the law from the first turning point on; the fit samples keep every reversal of the path
    i0 = int(tps[0])
    d_before = 1.0 if path[i0] > path[0] else -1.0
    xs, Fs = path[i0:], F[i0:]
    step = max(1, xs.size // FIT_SAMPLES)
    keep = np.union1d(np.arange(0, xs.size, step), _path_reversals(xs))
    keep = np.union1d(keep, [0, xs.size - 1]).astype(int)
    if keep.size > 2 * FIT_SAMPLES:  # a record that reverses all the time: every reversal still kept
        notes.append(f"fitted on {keep.size} of {xs.size} samples (every reversal of the path)")
    problem = _Problem(coords, approach, xs[keep], Fs[keep], d_before)

    F_L0, F_U0 = _start_tables(path, F, grid, span)
    starts = sorted((np.append(coords.theta(F_L0, F_U0, f * span), 0.0) for f in BETA_STARTS), key=problem.cost)
    z = starts[0]
    refined = False
    if refine:
        z_best, c_best = min((problem.solve(z0) for z0 in starts[:2]), key=lambda r: r[1])
        if c_best < problem.cost(z):
            z, refined = z_best, True
    src = source or f"identified by exleaf (fancher, {approach}) from a record of {x.size} samples"
    theta = z[:-1]
    params = coords.params(theta, approach, src)

    F_fit = problem.simulate(params, z[-1], x=xs, F0=Fs[0])
    residual = F_fit - Fs
    errors, covariance = _standard_errors(problem, z)
    parameters = {name: {"value": value, "std_error": errors[name]} for name, value in coords.reported(theta).items()}
    slopes = np.concatenate([params.loading.arrays()[2], params.unloading.arrays()[2]])
    report = FitReport(
        model="fancher",
        envelope="table",
        transition=approach,
        parameters=parameters,
        nrmse=nrmse(Fs, F_fit),
        energy_error=energy_error(F, np.concatenate([F[:i0], F_fit]), path),
        rms_residual=float(np.sqrt(np.mean(residual**2))),
        n_samples=n_samples,
        n_turning_points=int(tps.size),
        n_major_branches=int(tps.size - 1),
        noise_displacement=bounded_by_residual(sigma_x, residual * math.sqrt(k), gain=float(np.min(slopes))),
        noise_force=bounded_by_residual(sigma_F, residual * math.sqrt(k)),
        at_bound=coords.at_bound(theta) if refine else [],
        refined=refined,
        notes=notes,
        identified_range={"displacement": [float(np.min(x)), float(np.max(x))], "force": [float(np.min(F)), float(np.max(F))]},
        covariance=covariance,
    )
    return params, report
