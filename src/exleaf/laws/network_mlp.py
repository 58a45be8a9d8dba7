"""The multilayer perceptron of the network laws (:mod:`exleaf.laws.network`): weights, scaling
and the forward pass.

``N`` inputs, one or more ``tansig`` (``tanh``) hidden layers, one ``purelin`` output; inputs
and target scaled to ``[-1, 1]`` by their training ranges (the classic ``mapminmax``).  The
forward pass in numpy (with its Jacobian, for training) and in numba (one sample, for the laws'
kernels).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numba import njit

from ..errors import ExleafError

_MIN_RANGE = 1e-12  # an input constant over the training set is mapped as if its range were 1


def n_parameters(sizes) -> int:
    """Number of weights and biases of a network with layer sizes ``(n_in, h1, ..., 1)``."""
    return int(sum(a * b + b for a, b in zip(sizes[:-1], sizes[1:])))


def parse_architecture(text: str) -> tuple:
    """``"2-15-1"`` -> ``(2, 15, 1)``; one output, at least one hidden layer."""
    try:
        sizes = tuple(int(p) for p in str(text).split("-"))
    except ValueError:
        raise ExleafError(f"architecture must look like 2-15-1, got {text!r}") from None
    if len(sizes) < 3 or any(s < 1 for s in sizes):
        raise ExleafError(f"architecture needs inputs, hidden layer(s) and one output, e.g. 2-15-1; got {text!r}")
    if sizes[-1] != 1:
        raise ExleafError(f"networks have one output (the force); got {text!r}")
    return sizes


@dataclass(frozen=True, eq=False)
class MLP:
    """Feed-forward network: tansig hidden layers, purelin output, ``mapminmax`` scaling.

    Attributes
    ----------
    sizes : tuple of int
        Layer sizes ``(n_in, h1, ..., 1)``.
    theta : numpy.ndarray
        Weights and biases, layer by layer: the weight matrix (``n_out x n_in``, row major)
        then the bias vector.
    input_min, input_max : numpy.ndarray
        Training range of each input (units of the input); mapped to ``[-1, 1]``.
    output_min, output_max : float
        Training range of the output [N]; ``[-1, 1]`` is mapped back to it.
    """

    sizes: tuple
    theta: np.ndarray
    input_min: np.ndarray
    input_max: np.ndarray
    output_min: float
    output_max: float

    def __post_init__(self):
        sizes = tuple(int(s) for s in self.sizes)
        if len(sizes) < 3 or any(s < 1 for s in sizes) or sizes[-1] != 1:
            raise ExleafError(f"bad network layer sizes {sizes}")
        theta = np.ascontiguousarray(self.theta, dtype=float)
        if theta.shape != (n_parameters(sizes),):
            raise ExleafError(f"network {'-'.join(map(str, sizes))} needs {n_parameters(sizes)} weights and biases, got {theta.size}")
        lo = np.ascontiguousarray(self.input_min, dtype=float).reshape(-1)
        hi = np.ascontiguousarray(self.input_max, dtype=float).reshape(-1)
        if lo.shape != (sizes[0],) or hi.shape != (sizes[0],):
            raise ExleafError(f"network input ranges need {sizes[0]} values each")
        for name, arr in (
            ("weights", theta),
            ("input range", lo),
            ("input range", hi),
            ("output range", np.array([self.output_min, self.output_max], dtype=float)),
        ):
            if not np.all(np.isfinite(arr)):
                raise ExleafError(f"network {name} contain NaN or infinite values")
        if np.any(hi < lo) or self.output_max < self.output_min:
            raise ExleafError("network ranges need min <= max")
        hi = np.where(hi - lo < _MIN_RANGE, lo + 1.0, hi)
        out_max = self.output_max if self.output_max - self.output_min >= _MIN_RANGE else self.output_min + 1.0
        object.__setattr__(self, "sizes", sizes)
        object.__setattr__(self, "theta", theta)
        object.__setattr__(self, "input_min", lo)
        object.__setattr__(self, "input_max", hi)
        object.__setattr__(self, "output_min", float(self.output_min))
        object.__setattr__(self, "output_max", float(out_max))
        object.__setattr__(self, "_sizes_arr", np.array(sizes, dtype=np.int64))

    @property
    def architecture(self) -> str:
        return "-".join(str(s) for s in self.sizes)

    def scale_inputs(self, U) -> np.ndarray:
        """Inputs (``n x n_in``, physical units) mapped to ``[-1, 1]``."""
        return 2.0 * (np.asarray(U, dtype=float) - self.input_min) / (self.input_max - self.input_min) - 1.0

    def unscale_output(self, y) -> np.ndarray:
        """Scaled output back to newtons."""
        return self.output_min + 0.5 * (np.asarray(y) + 1.0) * (self.output_max - self.output_min)

    def scale_output(self, F) -> np.ndarray:
        return 2.0 * (np.asarray(F, dtype=float) - self.output_min) / (self.output_max - self.output_min) - 1.0

    def with_theta(self, theta) -> "MLP":
        return MLP(self.sizes, theta, self.input_min, self.input_max, self.output_min, self.output_max)

    def __call__(self, U) -> np.ndarray:
        """Output [N] for inputs ``U`` (``n x n_in`` or one row of ``n_in``)."""
        U = np.asarray(U, dtype=float)
        single = U.ndim == 1
        y = forward_scaled(self.sizes, self.theta, self.scale_inputs(np.atleast_2d(U)))
        F = self.unscale_output(y)
        return float(F[0]) if single else F

    def eval_one(self, u: np.ndarray) -> float:
        """Output [N] for one input vector, compiled (the per-step path)."""
        return mlp_eval(u, self._sizes_arr, self.theta, self.input_min, self.input_max, self.output_min, self.output_max)

    def to_dict(self, with_theta: bool = True) -> dict:
        d = {
            "architecture": self.architecture,
            "input_min": self.input_min.tolist(),
            "input_max": self.input_max.tolist(),
            "output_min": self.output_min,
            "output_max": self.output_max,
        }
        if with_theta:
            d["theta"] = self.theta.tolist()
        return d

    @classmethod
    def from_dict(cls, d: dict, theta=None) -> "MLP":
        if not isinstance(d, dict):
            raise ExleafError("network entry must be a JSON object")
        missing = [k for k in ("architecture", "input_min", "input_max", "output_min", "output_max") if k not in d]
        if theta is None and "theta" not in d:
            missing.append("theta")
        if missing:
            raise ExleafError(f"network entry misses {', '.join(missing)}")
        try:
            return cls(
                parse_architecture(d["architecture"]),
                d["theta"] if theta is None else theta,
                d["input_min"],
                d["input_max"],
                d["output_min"],
                d["output_max"],
            )
        except (TypeError, ValueError) as e:
            if isinstance(e, ExleafError):
                raise
            raise ExleafError(f"bad network entry: {e}") from None


def _dot(A, W):
    """``A @ W.T``, summed over the inputs in a fixed order with elementwise operations.

    BLAS and ``einsum`` kernels pick their summation order by memory alignment and thread
    state, so the same training could give weights that differ in the last bits, which
    Levenberg-Marquardt then amplifies; elementwise products and sums are exactly rounded
    whatever the layout, which makes training bitwise reproducible.
    """
    Z = A[:, :1] * W[:, 0]
    for i in range(1, A.shape[1]):
        Z += A[:, i : i + 1] * W[:, i]
    return Z


def _dot_transposed(D, W):
    """``D @ W`` in the same fixed order (backpropagation through a layer)."""
    Z = D[:, :1] * W[0]
    for j in range(1, D.shape[1]):
        Z += D[:, j : j + 1] * W[j]
    return Z


def forward_scaled(sizes, theta, A) -> np.ndarray:
    """Vectorised forward pass in scaled units: ``A`` (``n x n_in``) -> output (``n``)."""
    p = 0
    n_layers = len(sizes) - 1
    for layer, (n_in, n_out) in enumerate(zip(sizes[:-1], sizes[1:])):
        W = theta[p : p + n_in * n_out].reshape(n_out, n_in)
        b = theta[p + n_in * n_out : p + n_in * n_out + n_out]
        p += n_in * n_out + n_out
        Z = _dot(A, W) + b
        A = np.tanh(Z) if layer < n_layers - 1 else Z
    return A[:, 0]


def forward_and_jacobian(sizes, theta, A0):
    """Scaled output and its Jacobian with respect to ``theta`` (``n x n_params``), by backprop."""
    n = A0.shape[0]
    acts = [A0]
    Ws = []
    p = 0
    n_layers = len(sizes) - 1
    for layer, (n_in, n_out) in enumerate(zip(sizes[:-1], sizes[1:])):
        W = theta[p : p + n_in * n_out].reshape(n_out, n_in)
        b = theta[p + n_in * n_out : p + n_in * n_out + n_out]
        p += n_in * n_out + n_out
        Ws.append(W)
        Z = _dot(acts[-1], W) + b
        acts.append(np.tanh(Z) if layer < n_layers - 1 else Z)
    J = np.empty((n, p))
    delta = np.ones((n, 1))
    for layer in range(n_layers - 1, -1, -1):
        n_in, n_out = sizes[layer], sizes[layer + 1]
        p -= n_in * n_out + n_out
        a_prev = acts[layer]
        J[:, p : p + n_in * n_out] = (delta[:, :, None] * a_prev[:, None, :]).reshape(n, n_out * n_in)
        J[:, p + n_in * n_out : p + n_in * n_out + n_out] = delta
        if layer > 0:
            delta = _dot_transposed(delta, Ws[layer]) * (1.0 - a_prev * a_prev)
    return acts[-1][:, 0], J


@njit(cache=True)
def mlp_eval(u, sizes, theta, in_lo, in_hi, out_lo, out_hi):
    n0 = sizes[0]
    a = np.empty(n0)
    for i in range(n0):
        a[i] = 2.0 * (u[i] - in_lo[i]) / (in_hi[i] - in_lo[i]) - 1.0
    p = 0
    n_layers = sizes.size - 1
    for layer in range(n_layers):
        n_in = sizes[layer]
        n_out = sizes[layer + 1]
        z = np.empty(n_out)
        for j in range(n_out):
            s = theta[p + n_in * n_out + j]
            for i in range(n_in):
                s += theta[p + j * n_in + i] * a[i]
            z[j] = np.tanh(s) if layer < n_layers - 1 else s
        p += n_in * n_out + n_out
        a = z
    return out_lo + 0.5 * (a[0] + 1.0) * (out_hi - out_lo)
