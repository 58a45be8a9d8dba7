r"""Neural-network leaf-spring models (seed §5), as force laws with explicit state.

Three model kinds share one building block, a feed-forward multilayer perceptron
(:class:`~exleaf.laws.network_mlp.MLP`): ``N`` inputs, one or more ``tansig`` (``tanh``) hidden layers, one ``purelin``
output; inputs and target scaled to ``[-1, 1]`` by their training ranges (the classic
``mapminmax``).  They differ in what they are fed.

``nn-velocity`` (:class:`VelocityNetwork`, seed §5.1, the 2-35-1 and 2-15-1 networks)
    Inputs: displacement ``x`` [m] and velocity ``v`` [m/s].  The velocity is the backward
    difference of the displacement, smoothed by a trailing ``w``-point moving average
    (``w = 4``: the four-point moving average of §5.1.1; ``w = 1``: raw difference)::

        v_n = (1/w) · sum_{k=0}^{w-1} (x_{n-k} - x_{n-k-1}) / (t_{n-k} - t_{n-k-1})

    The average is causal so that the same input exists inside a time integration.  State:
    the last ``w`` displacements and their times, ``[x_{n-1} .. x_{n-w}, t_{n-1} .. t_{n-w}]``.
    At rest (:meth:`~VelocityNetwork.initial_state`) all past displacements equal ``x0``, so
    the velocity starts at zero.  This network is rate dependent by construction: the seed's
    Fig. 3.41.

``nn-recurrent`` (:class:`RecurrentNetworkPair`, Ghazi Zadeh et al. 2000)
    Two networks (default 3-10-20-1), one for loading (``|x|`` grows) and one for unloading,
    switched by the direction of the last step.  Inputs: ``x_n``, ``|x_n - x_{n-1}|`` and the
    network's own previous force ``F_{n-1}`` (the recurrent terminal).  State:
    ``[x_{n-1}, F_{n-1}, loading]``.  The model is discrete in time: ``|Δx|`` depends on the
    sample interval, so it is valid at the sample rate it was trained at.  At rest the
    previous force is ``k0·x0`` with ``k0`` the loading secant stiffness of the training
    records' first samples; a sample without motion keeps the previous force (so evaluating
    the initial state again changes nothing, and such samples are left out of training).

``nn-rate-independent`` (:class:`TurningPointNetwork`, beyond the seed)
    Inputs: ``x``, ``x - x_tp`` and ``F_tp``, with ``(x_tp, F_tp)`` the last turning point;
    ``F_tp`` is the network's own force there (recurrent, as ``F_tp`` is in EPLS).  These are
    the quantities on which an EPLS branch depends, and none of them depends on time or on
    the sample interval, so the law is rate independent.  The sign of ``x - x_tp`` carries the
    direction; at ``x = x_tp`` the force is ``F_tp`` whichever way the spring moves next, so
    the mapping can be continuous, and the law makes it so exactly: the force is the
    *anchored* network ``F = F_tp + net(x, x - x_tp, F_tp) - net(x_tp, 0, F_tp)``, which
    equals ``F_tp`` at the turning point whatever the weights (it is trained in this form, see
    :func:`exleaf.fit.training.fit_mlp`).  A jump at a reversal, even one of the size of the
    training error, would stall Newton iterations in a time integration.  A reversal is
    declared when the spring moves back by more than ``reversal_tolerance`` [m] from the
    extreme of the current branch; the turning point is that extreme (a tolerance above the
    displacement noise keeps noise from creating turning points; 0 reproduces the EPLS rule
    exactly).  State: ``[x_ext, F_ext, x_tp, F_tp, d, c]`` with the anchor offset
    ``c = F_tp - net(x_tp, 0, F_tp)``, evaluated once per reversal; at rest the turning point
    is the free shape ``(0, 0)``, as for EPLS, so the first branch is the virgin loading
    branch.  With a :class:`ForceBand` (what :func:`exleaf.fit.training.train_network` gives it)
    the force is clipped between the loading and unloading envelopes seen in training, so
    its own turning-point force can never carry an extrapolation into the next branch.

Every network law reports the share of a force history outside its training force range
(:meth:`NetworkLaw.out_of_range`); ``exleaf train`` and ``exleaf simulate`` warn on it.

Models are stored as JSON (``model`` key, weights as lists of floats that round-trip
exactly) or ``.npz`` (weights as arrays, the rest as a JSON string); never pickle
(:mod:`exleaf.laws.network_files`).  Model files of the three kinds are read by
:mod:`exleaf.laws.registry`.  The inputs computed from records are in
:mod:`exleaf.laws.network_inputs`.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numba import njit

from ..errors import ExleafError
from .base import ForceLaw, check_history
from .network_inputs import check_tolerance, check_window, is_loading, smoothed_velocity, tp_update
from .network_mlp import MLP, mlp_eval

FORMAT_VERSION = 1
MODEL_VELOCITY = "nn-velocity"
MODEL_RECURRENT = "nn-recurrent"
MODEL_RATE_INDEPENDENT = "nn-rate-independent"
NETWORK_MODELS = (MODEL_VELOCITY, MODEL_RECURRENT, MODEL_RATE_INDEPENDENT)


# The three laws
# --------------------------------------------------------------------------------------------


class NetworkLaw(ForceLaw):
    """Common part of the network laws: metadata, JSON and ``.npz`` round trip."""

    model = ""

    def __init__(self, source: str = "", training: dict | None = None):
        self.source = str(source)
        self.training = dict(training or {})

    # subclasses: _spec() -> (dict without networks, {name: MLP}); _from_spec(d, nets)
    def to_dict(self) -> dict:
        spec, nets = self._spec()
        d = {
            "model": self.model,
            "format": FORMAT_VERSION,
            **spec,
            "networks": {k: v.to_dict() for k, v in nets.items()},
            "source": self.source,
            "training": self.training,
        }
        return d

    @property
    def networks(self) -> dict:
        return self._spec()[1]

    @property
    def force_range(self) -> tuple:
        """``(F_min, F_max)`` [N]: the range of the forces the law was trained on."""
        nets = list(self.networks.values())
        return min(n.output_min for n in nets), max(n.output_max for n in nets)

    def out_of_range(self, F) -> float:
        """Share of the forces ``F`` [N] (a simulated history) outside :attr:`force_range`.

        A network is an interpolator: where its output leaves the forces of its training
        records it extrapolates, and nothing bounds the error there.
        """
        F = np.asarray(F, dtype=float).reshape(-1)
        if F.size == 0:
            return 0.0
        lo, hi = self.force_range
        return float(np.mean((F < lo) | (F > hi) | ~np.isfinite(F)))


@njit(cache=True)
def _velocity_force(x, t, state, window, sizes, theta, in_lo, in_hi, out_lo, out_hi):
    dt = t - state[window]
    if dt <= 0.0:  # no time has passed (first call at t0): no motion, nothing to commit
        u = np.empty(2)
        u[0] = x
        u[1] = 0.0
        for k in range(window - 1):
            dtk = state[window + k] - state[window + k + 1]
            if dtk > 0.0:
                u[1] += (state[k] - state[k + 1]) / dtk
        u[1] /= window
        return mlp_eval(u, sizes, theta, in_lo, in_hi, out_lo, out_hi), state.copy()
    v = (x - state[0]) / dt
    for k in range(window - 1):
        dtk = state[window + k] - state[window + k + 1]
        if dtk > 0.0:
            v += (state[k] - state[k + 1]) / dtk
    u = np.empty(2)
    u[0] = x
    u[1] = v / window
    F = mlp_eval(u, sizes, theta, in_lo, in_hi, out_lo, out_hi)
    new = np.empty(2 * window)
    new[0] = x
    new[window] = t
    for k in range(window - 1):
        new[k + 1] = state[k]
        new[window + k + 1] = state[window + k]
    return F, new


class VelocityNetwork(NetworkLaw):
    """Displacement-and-velocity network, the seed's 2-35-1 / 2-15-1 (model ``nn-velocity``).

    Parameters
    ----------
    net : MLP
        Two inputs: displacement [m], smoothed velocity [m/s].
    velocity_window : int
        Points of the trailing moving average of the differentiated displacement.
    source, training : str, dict
        Provenance and the training report, stored with the weights.

    Examples
    --------
    A 2-1-1 network whose output is the scaled displacement plus the scaled velocity:

    >>> net = MLP((2, 1, 1), [0.5, 0.5, 0.0, 1.0, 0.0], [-1, -1], [1, 1], -1.0, 1.0)
    >>> law = VelocityNetwork(net, velocity_window=2)
    >>> s = law.initial_state(0.0, t0=0.0)       # at rest: past displacements are x0
    >>> law.state_size, s.tolist()
    (4, [0.0, 0.0, 0.0, -1.0])
    >>> F, s = law.force(0.2, s, t=1.0)          # v = (0.2/1 + 0)/2 = 0.1
    >>> bool(abs(F - np.tanh(0.5 * 0.2 + 0.5 * 0.1)) < 1e-12)
    True
    """

    model = MODEL_VELOCITY

    def __init__(self, net: MLP, velocity_window: int = 4, source: str = "", training=None):
        super().__init__(source, training)
        if net.sizes[0] != 2:
            raise ExleafError(f"nn-velocity needs a network with 2 inputs, got {net.architecture}")
        self.net = net
        self.velocity_window = check_window(velocity_window)
        self.state_size = 2 * self.velocity_window
        self.name = f"nn-velocity {net.architecture}"
        self._args = (self.velocity_window, net._sizes_arr, net.theta, net.input_min, net.input_max, net.output_min, net.output_max)

    def initial_state(self, x0: float, t0: float = 0.0) -> np.ndarray:
        w = self.velocity_window
        return np.concatenate([np.full(w, float(x0)), float(t0) - np.arange(w, dtype=float)])

    def force(self, x: float, state, t: float = 0.0):
        return _velocity_force(float(x), float(t), np.asarray(state, dtype=float), *self._args)

    def inputs(self, x, t) -> np.ndarray:
        """Network inputs (``n x 2``) along a history, as the law sees them step by step."""
        x, t = check_history(x, t)
        return np.column_stack([x, smoothed_velocity(x, t, self.velocity_window)])

    def simulate(self, x, t=None) -> np.ndarray:
        """Force history [N]; without ``t`` the samples are 1 s apart."""
        x, t = check_history(x, t)
        return self.net(self.inputs(x, t))

    def _spec(self):
        return {"inputs": ["displacement", "velocity"], "velocity_window": self.velocity_window}, {"network": self.net}


@njit(cache=True, inline="always")
def horner(coeffs, x):
    """The polynomial with ``coeffs`` (highest power first) at ``x`` (numba)."""
    y = 0.0
    for c in coeffs:
        y = y * x + c
    return y


@njit(cache=True)
def _tp_force(x, state, tol, lower, upper, sizes, theta, in_lo, in_hi, out_lo, out_hi):
    x_tp, F_tp, d, ahead = tp_update(x, state[0], state[1], state[2], state[3], state[4], tol)
    u = np.empty(3)
    c = state[5]
    if x_tp != state[2] or F_tp != state[3]:  # a reversal: anchor the new branch at its turning point
        u[0] = x_tp
        u[1] = 0.0
        u[2] = F_tp
        c = F_tp - mlp_eval(u, sizes, theta, in_lo, in_hi, out_lo, out_hi)
    u[0] = x
    u[1] = x - x_tp
    u[2] = F_tp
    F = c + mlp_eval(u, sizes, theta, in_lo, in_hi, out_lo, out_hi)
    if lower.size:  # the force band: max with the lower bound, then min with the upper one
        F = min(max(F, horner(lower, x)), horner(upper, x))
    new = np.empty(6)
    if ahead:
        new[0] = x
        new[1] = F
    else:
        new[0] = state[0]
        new[1] = state[1]
    new[2] = x_tp
    new[3] = F_tp
    new[4] = d
    new[5] = c
    return F, new


@njit(cache=True)
def _tp_simulate(x, state, tol, lower, upper, sizes, theta, in_lo, in_hi, out_lo, out_hi):
    out = np.empty(x.size)
    s = state.copy()
    for i in range(x.size):
        out[i], s = _tp_force(x[i], s, tol, lower, upper, sizes, theta, in_lo, in_hi, out_lo, out_hi)
    return out


@dataclass(frozen=True, eq=False)
class ForceBand:
    """Bounds on a network's force: ``lower(x) <= F <= upper(x)``, two polynomials in ``x``.

    The physical constraint behind it: a leaf spring's force lies between its loading and
    unloading envelopes, so a network that has seen both envelopes in training need never
    leave the band they span.  Clipping keeps a network whose turning-point force is its own
    output from feeding an extrapolation back into itself.  The bound is applied
    as ``min(max(F, lower(x)), upper(x))``, so where extrapolated polynomials cross the upper
    one wins.

    Attributes
    ----------
    lower, upper : numpy.ndarray
        Coefficients, highest power first (``numpy.polyval`` order) [N/m^i].
    """

    lower: np.ndarray
    upper: np.ndarray

    def __post_init__(self):
        for name in ("lower", "upper"):
            c = np.ascontiguousarray(getattr(self, name), dtype=float).reshape(-1)
            if c.size == 0 or not np.all(np.isfinite(c)):
                raise ExleafError(f"force band {name} bound needs finite polynomial coefficients")
            object.__setattr__(self, name, c)

    def clip(self, x, F) -> np.ndarray:
        """``F`` [N] clipped into the band at ``x`` [m]."""
        return np.minimum(np.maximum(F, np.polyval(self.lower, x)), np.polyval(self.upper, x))

    def to_dict(self) -> dict:
        return {"lower": self.lower.tolist(), "upper": self.upper.tolist()}

    @classmethod
    def from_dict(cls, d) -> "ForceBand":
        if not isinstance(d, dict) or set(d) != {"lower", "upper"}:
            raise ExleafError("force_band needs exactly the keys lower and upper (polynomial coefficients)")
        try:
            return cls(d["lower"], d["upper"])
        except (TypeError, ValueError):
            raise ExleafError("force_band coefficients must be lists of numbers") from None


_NO_BAND = np.empty(0)


class TurningPointNetwork(NetworkLaw):
    """Rate-independent network: inputs ``x``, ``x - x_tp``, ``F_tp`` (model ``nn-rate-independent``).

    Parameters
    ----------
    net : MLP
        Three inputs: displacement [m], displacement since the last turning point [m], force at
        the last turning point [N].
    reversal_tolerance : float
        Back-motion [m] that counts as a reversal (0: every sign change of the step).
    force_band : ForceBand, optional
        Bounds the force is clipped into (the envelopes seen in training); the clipped force
        is the one remembered at turning points.

    Examples
    --------
    Whatever the weights, the force does not depend on time:

    >>> net = MLP((3, 2, 1), np.linspace(-1, 1, 11), [-1, -1, -1], [0, 1, 1], -1.0, 1.0)
    >>> law = TurningPointNetwork(net)
    >>> x = np.array([-0.2, -0.5, -0.3, -0.6])
    >>> bool(np.array_equal(law.simulate(x, [0, 1, 2, 3]), law.simulate(x, [0, 10, 11, 50])))
    True
    """

    model = MODEL_RATE_INDEPENDENT
    state_size = 6

    def __init__(self, net: MLP, reversal_tolerance: float = 0.0, source: str = "", training=None, force_band: ForceBand | None = None):
        super().__init__(source, training)
        if net.sizes[0] != 3:
            raise ExleafError(f"nn-rate-independent needs a network with 3 inputs, got {net.architecture}")
        if force_band is not None and not isinstance(force_band, ForceBand):
            raise ExleafError("force_band must be a ForceBand")
        self.net = net
        self.reversal_tolerance = check_tolerance(reversal_tolerance)
        self.force_band = force_band
        self.name = f"nn-rate-independent {net.architecture}"
        band = (_NO_BAND, _NO_BAND) if force_band is None else (force_band.lower, force_band.upper)
        self._args = (self.reversal_tolerance, *band, net._sizes_arr, net.theta, net.input_min, net.input_max, net.output_min, net.output_max)

    def initial_state(self, x0: float, t0: float = 0.0) -> np.ndarray:
        x0 = float(x0)
        c = -self.net.eval_one(np.zeros(3))  # virgin branch, anchored at the free shape (0, 0)
        F0 = c + self.net.eval_one(np.array([x0, x0, 0.0]))
        if self.force_band is not None:
            F0 = float(self.force_band.clip(x0, F0))
        return np.array([x0, F0, 0.0, 0.0, 1.0 if x0 > 0.0 else -1.0, c])

    def force(self, x: float, state, t: float = 0.0):
        return _tp_force(float(x), np.asarray(state, dtype=float), *self._args)

    def simulate(self, x, t=None) -> np.ndarray:
        x, _ = check_history(x, t)
        return _tp_simulate(x, self.initial_state(x[0]), *self._args)

    def _spec(self):
        spec = {
            "inputs": ["displacement", "displacement since turning point", "force at turning point"],
            "reversal_tolerance": self.reversal_tolerance,
        }
        if self.force_band is not None:
            spec["force_band"] = self.force_band.to_dict()
        return spec, {"network": self.net}


class RecurrentNetworkPair(NetworkLaw):
    """Two recurrent networks, loading and unloading (Ghazi Zadeh et al. 2000; model ``nn-recurrent``).

    Parameters
    ----------
    loading, unloading : MLP
        Three inputs each: ``x_n`` [m], ``|x_n - x_{n-1}|`` [m], ``F_{n-1}`` [N].
    k0 : float
        Secant stiffness [N/m] that gives the force at rest, ``F = k0·x0``.
    sample_interval : float or None
        Sample interval [s] of the training records (informative: the model is discrete).
    """

    model = MODEL_RECURRENT
    state_size = 3

    def __init__(self, loading: MLP, unloading: MLP, k0: float, sample_interval=None, source: str = "", training=None):
        super().__init__(source, training)
        for net in (loading, unloading):
            if net.sizes[0] != 3:
                raise ExleafError(f"nn-recurrent needs networks with 3 inputs, got {net.architecture}")
        k0 = float(k0)
        if not np.isfinite(k0):
            raise ExleafError("nn-recurrent k0 must be finite")
        self.loading, self.unloading, self.k0 = loading, unloading, k0
        self.sample_interval = None if sample_interval is None else float(sample_interval)
        self.name = f"nn-recurrent 2x{loading.architecture}"
        self._args = tuple(
            a for net in (loading, unloading) for a in (net._sizes_arr, net.theta, net.input_min, net.input_max, net.output_min, net.output_max)
        )

    def initial_state(self, x0: float, t0: float = 0.0) -> np.ndarray:
        return np.array([float(x0), self.k0 * float(x0), 1.0])

    def force(self, x: float, state, t: float = 0.0):
        return _recurrent_force(float(x), np.asarray(state, dtype=float), *self._args)

    def simulate(self, x, t=None) -> np.ndarray:
        x, _ = check_history(x, t)
        return _recurrent_simulate(x, self.initial_state(x[0]), *self._args)

    def _spec(self):
        return {"inputs": ["displacement", "|displacement step|", "previous force"], "k0": self.k0, "sample_interval": self.sample_interval}, {
            "loading": self.loading,
            "unloading": self.unloading,
        }


@njit(cache=True)
def _recurrent_force(x, state, sL, thL, loL, hiL, oloL, ohiL, sU, thU, loU, hiU, oloU, ohiU):
    if x == state[0]:  # no motion: the force stays (keeps the law idempotent at rest)
        return state[1], state.copy()
    loading = is_loading(x, state[0], state[2] > 0.5)
    u = np.empty(3)
    u[0] = x
    u[1] = abs(x - state[0])
    u[2] = state[1]
    if loading:
        F = mlp_eval(u, sL, thL, loL, hiL, oloL, ohiL)
    else:
        F = mlp_eval(u, sU, thU, loU, hiU, oloU, ohiU)
    new = np.empty(3)
    new[0] = x
    new[1] = F
    new[2] = 1.0 if loading else 0.0
    return F, new


@njit(cache=True)
def _recurrent_simulate(x, state, sL, thL, loL, hiL, oloL, ohiL, sU, thU, loU, hiU, oloU, ohiU):
    out = np.empty(x.size)
    s = state.copy()
    for i in range(x.size):
        out[i], s = _recurrent_force(x[i], s, sL, thL, loL, hiL, oloL, ohiL, sU, thU, loU, hiU, oloU, ohiU)
    return out


# --------------------------------------------------------------------------------------------
# Files
