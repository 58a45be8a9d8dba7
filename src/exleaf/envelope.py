r"""Monotone envelope curves of a leaf spring: tabulated force-displacement pairs.

A spring's loading and unloading envelopes come from test data as tables (the form
vehicle-dynamics tools take them in), so a :class:`Curve` is a table of compression points
``(x_i, F_i)``, ``x_i < 0``, ``F_i < 0``, both strictly increasing, with the origin implied.
Between the points, and from the last one to the origin, it is *piecewise linear*; beyond the
deepest point the outermost segment is extended (linear extrapolation).  Tension mirrors
compression: ``F(x) = −F(−x)`` for ``x > 0``.

Why piecewise linear (and not a monotone cubic): it keeps every property the EPLS law relies
on exactly.  Monotonicity of the table is monotonicity of the curve; every slope is a segment
slope, so "the solid beam is stiffer than the envelopes" is a finite check (``k >`` every
segment slope), which makes the elastic-linear return mapping ``clip(F + k·Δx, band)`` equal
its closed form and hence rate independent; "loading beyond unloading" needs checking only at
the knots; the compiled Exudyn connector evaluates it exactly with one ``IfThenElse`` per knot.
A table of straight lines through the origin (one point) is evaluated as ``s·x`` exactly, so
the seed's lines go through the same code with unchanged numbers.

Evaluation anchors each segment at its knot nearer the origin (``F = F_a + s·(x − x_a)``), so
the mirror image is exact and the segment to the origin reads ``s·x``.

:func:`curve_knots` gives the arrays ``(x, F, s)`` over both sides that the compiled kernels
(:func:`curve_value`; :func:`curve_values` over arrays) take.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from numba import njit

from .errors import ExleafError
from .validate import number


def check_increasing_points(displacement, force, what: str) -> None:
    """Refuse point lists that are not a strictly increasing force-displacement curve.

    Parameters
    ----------
    displacement, force : tuple of float
        The points [m] and [N], already numbers.
    what : str
        The curve's name in the error (``"loading"``, ``"unloading table"``).

    Raises
    ------
    ExleafError
        Lengths that differ, fewer than two points, or a displacement or force that does not increase
        strictly from one point to the next.
    """
    xs, Fs = displacement, force
    if len(xs) != len(Fs):
        raise ExleafError(f"{what}: displacement and force lengths differ ({len(xs)} vs {len(Fs)})")
    if len(xs) < 2:
        raise ExleafError(f"{what} needs at least 2 points, got {len(xs)}")
    for i in range(1, len(xs)):
        if not xs[i] > xs[i - 1]:
            raise ExleafError(f"{what} is not monotone: displacement must increase strictly ({xs[i - 1]} then {xs[i]} m)")
        if not Fs[i] > Fs[i - 1]:
            raise ExleafError(
                f"{what} is not monotone: force must increase strictly with displacement ({Fs[i - 1]} then {Fs[i]} N at {xs[i - 1]}, {xs[i]} m)"
            )


@dataclass(frozen=True)
class Curve:
    """One envelope: compression points, origin implied (see the module docstring).

    Attributes
    ----------
    displacement : tuple of float
        Knots [m], all negative, strictly increasing; at least two.
    force : tuple of float
        Forces [N] at the knots, all negative, strictly increasing.
    name : str
        What the curve is (``"envelope.loading"``...), for error messages only.
    """

    displacement: tuple
    force: tuple
    name: str = field(default="curve", compare=False, repr=False)

    def __post_init__(self):
        n = self.name
        try:
            xs = tuple(number(f"{n} displacement", v) for v in self.displacement)
            Fs = tuple(number(f"{n} force", v) for v in self.force)
        except TypeError:
            raise ExleafError(f"{n} needs lists 'displacement' and 'force'") from None
        check_increasing_points(xs, Fs, n)
        if max(xs) >= 0.0:
            raise ExleafError(f"{n}: displacements must be negative (compression; the origin is implied), got {max(xs)} m")
        if max(Fs) >= 0.0:
            raise ExleafError(f"{n}: forces must be negative (compression), got {max(Fs)} N")
        object.__setattr__(self, "displacement", xs)
        object.__setattr__(self, "force", Fs)

    @classmethod
    def from_dict(cls, d, name: str) -> "Curve":
        """A curve from ``{"displacement": [...], "force": [...]}`` (SI)."""
        if not isinstance(d, dict) or set(d) != {"displacement", "force"}:
            raise ExleafError(f'{name} must be an object {{"displacement": [m...], "force": [N...]}}')
        if not all(isinstance(d[key], list) for key in d):
            raise ExleafError(f"{name} needs lists 'displacement' and 'force'")
        return cls(tuple(d["displacement"]), tuple(d["force"]), name)

    def to_dict(self) -> dict:
        return {"displacement": list(self.displacement), "force": list(self.force)}

    def scaled(self, ratio: float) -> "Curve":
        """The curve with every force multiplied by ``ratio`` (> 0)."""
        return Curve(self.displacement, tuple(F * ratio for F in self.force), self.name)

    def secant(self, x: float | None = None) -> float:
        """Secant stiffness ``F/x`` [N/m] at ``x`` [m] (< 0; default the deepest knot)."""
        if x is None:
            return self.force[0] / self.displacement[0]
        return self(x) / x

    def slopes(self) -> np.ndarray:
        """Segment slopes [N/m], deepest first, the last one the segment to the origin."""
        x = np.append(self.displacement, 0.0)
        F = np.append(self.force, 0.0)
        return np.diff(F) / np.diff(x)

    def __call__(self, x):
        """Force [N] at ``x`` [m] (scalar or array)."""
        out = curve_values(x, *curve_knots(self))
        return out if np.ndim(x) else float(out)


@dataclass(frozen=True)
class Envelope:
    """Loading and unloading envelopes; loading lies beyond unloading at every ``x ≠ 0``.

    Attributes
    ----------
    loading, unloading : Curve
    """

    loading: Curve
    unloading: Curve

    def __post_init__(self):
        if not (isinstance(self.loading, Curve) and isinstance(self.unloading, Curve)):
            raise ExleafError("envelope needs a loading and an unloading Curve")
        # the difference of two piecewise-linear curves is linear between the union of knots and
        # zero at the origin: checking the knots and the outermost slopes covers every x
        knots = np.array(sorted(set(self.loading.displacement) | set(self.unloading.displacement)))
        loading, unloading = self.loading(knots), self.unloading(knots)
        beyond = loading < unloading
        if not beyond.all():
            i = int(np.argmin(beyond))
            x, F_L, F_U = float(knots[i]), float(loading[i]), float(unloading[i])
            raise ExleafError(f"envelope: loading curve not beyond unloading at x = {x} m ({F_L:g} N vs {F_U:g} N)")
        if self.loading.slopes()[0] < self.unloading.slopes()[0]:
            raise ExleafError(
                "envelope: loading curve not beyond unloading beyond the tables (outermost loading segment flatter than the unloading one)"
            )

    @classmethod
    def from_dict(cls, d) -> "Envelope":
        """An envelope from ``{"loading": {...}, "unloading": {...}}`` (see :meth:`Curve.from_dict`)."""
        if not isinstance(d, dict) or set(d) != {"loading", "unloading"}:
            raise ExleafError('envelope must be an object {"loading": {...}, "unloading": {...}}')
        return cls(Curve.from_dict(d["loading"], "envelope.loading"), Curve.from_dict(d["unloading"], "envelope.unloading"))

    def to_dict(self) -> dict:
        return {"loading": self.loading.to_dict(), "unloading": self.unloading.to_dict()}

    def scaled(self, ratio: float) -> "Envelope":
        """Both curves' forces multiplied by ``ratio``."""
        return Envelope(self.loading.scaled(ratio), self.unloading.scaled(ratio))

    def depth(self) -> float:
        """The deepest knot of either table [m]: where the envelope's secants are taken."""
        return min(self.loading.displacement[0], self.unloading.displacement[0])

    def max_slope(self) -> float:
        """Steepest segment of either curve [N/m]."""
        return float(max(self.loading.slopes().max(), self.unloading.slopes().max()))


def curve_knots(curve) -> tuple:
    """``(x, F, s)`` arrays over both sides: knots [m], forces [N], segment slopes [N/m].

    ``curve`` is a :class:`Curve` or a slope [N/m] (a line through the origin, one segment per
    side).  The knots run from the deepest compression point through 0 to its mirror image.
    """
    if isinstance(curve, Curve):
        xc = np.asarray(curve.displacement, dtype=float)
        Fc = np.asarray(curve.force, dtype=float)
    else:
        xc = np.array([-1.0])
        Fc = np.array([-float(curve)])
    x = np.concatenate((xc, [0.0], -xc[::-1]))
    F = np.concatenate((Fc, [0.0], -Fc[::-1]))
    return x, F, np.diff(F) / np.diff(x)


def curve_values(x, xs, Fs, ss) -> np.ndarray:
    """:func:`curve_value` over an array ``x`` [m] (numpy, the same arithmetic)."""
    x = np.asarray(x, dtype=float)
    i = np.clip(np.searchsorted(xs, x) - 1, 0, xs.size - 2)
    a = np.where(xs[i + 1] <= 0.0, i + 1, i)
    return Fs[a] + ss[i] * (x - xs[a])


@njit(cache=True, inline="always")
def _segment(x, xs):
    i = np.searchsorted(xs, x) - 1
    if i < 0:
        return 0
    if i > xs.size - 2:
        return xs.size - 2
    return i


@njit(cache=True, inline="always")
def curve_value(x, xs, Fs, ss):
    """Force [N] of the curve with knots ``(xs, Fs, ss)`` (:func:`curve_knots`) at ``x`` [m]."""
    i = _segment(x, xs)
    a = i + 1 if xs[i + 1] <= 0.0 else i  # anchor: the segment's knot nearer the origin
    return Fs[a] + ss[i] * (x - xs[a])
