"""Rig input signals: prescribed seat displacement histories.

The seed (Chapter 2, used throughout Chapter 3) drives the spring on a test rig with three
kinds of displacement input: the outer loop (one large cycle between the extremes of the
working range), "input displacement signal 1" (sine cycles over a grid of static loads and
amplitudes) and "input displacement signal 3" (band-limited random).  All functions here
return a :class:`Signal` in SI units with compression negative: displacement is the seat
deflection from the free shape, so a loaded spring has ``x < 0``.

Every signal starts at its first sample with zero velocity, so the spring can be put on the
loading envelope there (the convention of ``exleaf simulate``).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy import signal as sps

from ..errors import ExleafError


@dataclass(frozen=True)
class Signal:
    """A sampled displacement history.

    Attributes
    ----------
    time : numpy.ndarray
        Sample times [s], strictly increasing.
    displacement : numpy.ndarray
        Seat displacement [m], compression negative.
    name : str
        Short name used in file names (``outer``, ``signal1``, ``random``...).
    """

    time: np.ndarray
    displacement: np.ndarray
    name: str = "signal"

    def __len__(self) -> int:
        return len(self.time)


def _check_range(x_min: float, x_max: float) -> None:
    if not (np.isfinite(x_min) and np.isfinite(x_max)) or x_min >= x_max:
        raise ExleafError(f"displacement range needs x_min < x_max, got {x_min} and {x_max}")


def _check_positive(**values: float) -> None:
    for name, value in values.items():
        if not (np.isfinite(value) and value > 0):
            raise ExleafError(f"{name} must be positive, got {value}")


def _cosine_cycles(x_hi: float, x_lo: float, period: float, cycles: float, fs: float):
    """Cycles of a cosine that start at ``x_hi`` with zero velocity and swing to ``x_lo``."""
    n = int(round(cycles * period * fs))
    t = np.arange(n + 1) / fs
    mid, amp = 0.5 * (x_hi + x_lo), 0.5 * (x_hi - x_lo)
    return t, mid + amp * np.cos(2.0 * np.pi * t / period)


def outer_loop(x_min: float, x_max: float, period: float = 20.0, cycles: float = 2.0, fs: float = 20.0, shape: str = "sine") -> Signal:
    """The outer force-displacement loop: full cycles over the whole working range.

    Parameters
    ----------
    x_min, x_max : float
        Most and least compressed displacement [m] (``x_min < x_max``).
    period : float
        Cycle period [s]; the frequency variants of the seed change only this.
    cycles : float
        Number of cycles.
    fs : float
        Sample rate [Hz].
    shape : {"sine", "triangle"}
        ``triangle`` gives a piecewise-linear path, for which EPLS is exact at any sampling.

    Returns
    -------
    Signal
        Starts at ``x_max`` (least compressed), first moves towards ``x_min``.
    """
    _check_range(x_min, x_max)
    _check_positive(period=period, cycles=cycles, fs=fs)
    if shape == "sine":
        t, x = _cosine_cycles(x_max, x_min, period, cycles, fs)
    elif shape == "triangle":
        n = int(round(cycles * period * fs))
        t = np.arange(n + 1) / fs
        phase = (t / period) % 1.0
        tri = np.where(phase < 0.5, 2.0 * phase, 2.0 - 2.0 * phase)
        x = x_max - (x_max - x_min) * tri
    else:
        raise ExleafError(f"unknown outer-loop shape {shape!r}; use 'sine' or 'triangle'")
    return Signal(t, x, "outer")


def signal1(offsets, amplitudes, period: float = 10.0, cycles: int = 2, fs: float = 20.0, ramp_time: float | None = None) -> Signal:
    """Input displacement signal 1: sine cycles over static loads x amplitudes.

    For each static offset (a displacement standing for a static load) and each amplitude,
    ``cycles`` sine cycles are run about the offset; consecutive blocks are joined by
    half-cosine ramps so that the path and its velocity are continuous.

    Parameters
    ----------
    offsets : sequence of float
        Static displacements [m], compression negative.
    amplitudes : sequence of float
        Displacement amplitudes [m], positive.
    period : float
        Period of the sine cycles [s].
    cycles : int
        Cycles per (offset, amplitude) block.
    fs : float
        Sample rate [Hz].
    ramp_time : float, optional
        Duration of each joining ramp [s]; half a period by default.

    Returns
    -------
    Signal
    """
    offsets = np.atleast_1d(np.asarray(offsets, dtype=float))
    amplitudes = np.atleast_1d(np.asarray(amplitudes, dtype=float))
    if offsets.size == 0 or amplitudes.size == 0:
        raise ExleafError("signal1 needs at least one offset and one amplitude")
    if np.any(amplitudes <= 0) or not np.all(np.isfinite(amplitudes)):
        raise ExleafError("signal1 amplitudes must be positive")
    _check_positive(period=period, cycles=cycles, fs=fs)
    ramp_time = 0.5 * period if ramp_time is None else ramp_time
    dt = 1.0 / fs
    pieces = []
    x_now = None
    for off in offsets:
        for amp in amplitudes:
            n = int(round(cycles * period * fs))
            tt = np.arange(n + 1) * dt
            block = off + amp * np.cos(2.0 * np.pi * tt / period)  # starts at off + amp
            if x_now is not None:
                nr = max(int(round(ramp_time * fs)), 2)
                s = np.arange(1, nr + 1) / nr
                pieces.append(x_now + (block[0] - x_now) * 0.5 * (1.0 - np.cos(np.pi * s)))
                block = block[1:]
            pieces.append(block)
            x_now = pieces[-1][-1]
    x = np.concatenate(pieces)
    return Signal(np.arange(len(x)) * dt, x, "signal1")


def random_signal(x_min: float, x_max: float, duration: float = 120.0, fs: float = 20.0, cutoff: float = 0.5, seed: int = 0) -> Signal:
    """Input displacement signal 3: band-limited random displacement.

    White Gaussian noise, low-pass filtered (4th-order Butterworth, zero phase), scaled so that
    it fills ``[x_min, x_max]``, and faded in from its mean with a half-cosine window over the
    first second so that it starts at rest.

    Parameters
    ----------
    x_min, x_max : float
        Displacement range [m] that the signal spans exactly.
    duration : float
        Length [s].
    fs : float
        Sample rate [Hz].
    cutoff : float
        Low-pass corner frequency [Hz], below ``fs / 2``.
    seed : int
        Seed of the random generator: the same seed gives the same signal.

    Returns
    -------
    Signal
    """
    _check_range(x_min, x_max)
    _check_positive(duration=duration, fs=fs, cutoff=cutoff)
    if cutoff >= 0.5 * fs:
        raise ExleafError(f"cutoff {cutoff} Hz must lie below half the sample rate {fs} Hz")
    rng = np.random.default_rng(seed)
    n = int(round(duration * fs)) + 1
    pad = int(4 * fs / cutoff)
    noise = rng.standard_normal(n + 2 * pad)
    b, a = sps.butter(4, cutoff / (0.5 * fs))
    y = sps.filtfilt(b, a, noise)[pad : pad + n]
    fade_n = min(n, max(int(round(fs / cutoff)), 2))
    w = np.ones(n)
    w[:fade_n] = 0.5 * (1.0 - np.cos(np.pi * np.arange(fade_n) / fade_n))
    y = (y - y.mean()) * w
    y = (y - y.min()) / (y.max() - y.min())
    x = x_min + (x_max - x_min) * y
    return Signal(np.arange(n) / fs, x, "random")


def with_period_scaled(sig: Signal, factor: float) -> Signal:
    """The same displacement path run ``factor`` times faster (frequency variant).

    Parameters
    ----------
    sig : Signal
        Source signal.
    factor : float
        Frequency ratio (> 1 is faster); the time axis is divided by it.

    Returns
    -------
    Signal
    """
    _check_positive(factor=factor)
    return Signal(sig.time / factor, sig.displacement.copy(), f"{sig.name}_f{factor:g}")


def piecewise_linear(points, fs: float = 20.0, rate: float = 0.005) -> Signal:
    """A path through the given displacements at a constant rate.

    Parameters
    ----------
    points : sequence of float
        Turning points [m], visited in order.
    fs : float
        Sample rate [Hz].
    rate : float
        Displacement rate [m/s].

    Returns
    -------
    Signal
        Each turning point is a sample, so EPLS is exact on it at any ``fs``.
    """
    pts = np.asarray(points, dtype=float)
    if pts.size < 2:
        raise ExleafError("a piecewise-linear path needs at least two points")
    _check_positive(fs=fs, rate=rate)
    xs = [pts[:1]]
    for x0, x1 in zip(pts[:-1], pts[1:]):
        n = max(int(np.ceil(abs(x1 - x0) / rate * fs)), 1)
        xs.append(x0 + (x1 - x0) * np.arange(1, n + 1) / n)
    x = np.concatenate(xs)
    return Signal(np.arange(len(x)) / fs, x, "path")


NAMED_SIGNALS = ("outer", "signal1", "random")


def named_signal(name: str, x_min: float, x_max: float, fs: float = 20.0, seed: int = 0) -> Signal:
    """One of the rig's standard signals scaled to a spring's working range.

    Parameters
    ----------
    name : {"outer", "signal1", "random"} or "outer_f<ratio>"
        ``outer_f2`` is the outer loop at twice the base frequency, and so on.  A frequency
        variant is also sampled ``ratio`` times more densely per cycle (so its time sample
        rate is ``fs·ratio²``): a quasi-static rig then also sees finer load steps, and a
        rate-independent law must still give the same loop.
    x_min, x_max : float
        Working range [m] (most and least compressed).
    fs : float
        Sample rate [Hz] at the base frequency.
    seed : int
        Seed for the random signal.

    Returns
    -------
    Signal
    """
    _check_range(x_min, x_max)
    span = x_max - x_min
    if name == "outer":
        return outer_loop(x_min, x_max, fs=fs)
    if name.startswith("outer_f"):
        try:
            factor = float(name[len("outer_f") :])
        except ValueError:
            raise ExleafError(f"bad frequency variant {name!r}; write e.g. outer_f2") from None
        if not factor > 0:
            raise ExleafError(f"signal {name!r}: the frequency ratio after outer_f must be positive, e.g. outer_f2 (twice the base frequency)")
        return with_period_scaled(outer_loop(x_min, x_max, fs=fs * factor), factor)
    if name == "signal1":
        offsets = x_min + span * np.array([0.3, 0.5, 0.7])
        amplitudes = span * np.array([0.05, 0.1, 0.2])
        return signal1(offsets, amplitudes, fs=fs)
    if name == "random":
        return random_signal(x_min, x_max, fs=fs, seed=seed)
    raise ExleafError(f"unknown signal {name!r}; known: {', '.join(NAMED_SIGNALS)}, outer_f<ratio>")
