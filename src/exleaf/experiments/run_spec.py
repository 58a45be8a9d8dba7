"""Readers of a campaign run spec, shared by the campaign's tasks and the rungs' stages.

A run spec (:mod:`exleaf.campaign.expand`) names a stage, a model, a spring, a layout and a
signal, and carries its inputs: the record's arrays, the identified or given parameters, the
paths of a model file or hanger file.  These functions turn it into the law and arrays an
experiment's ``stage`` uses.
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np

from ..errors import ExleafError
from ..geometry.hanger_files import load_geometry
from ..geometry.layout import Layout
from ..laws.registry import load_law, make_law
from ..params import params_from_dict

#: Parameters a campaign may set or scale, per physics-based model.
MODEL_PARAMETERS = {
    "elastic-linear": ("k", "k_L", "k_UL"),
    "elastic-nonlinear": ("k", "k_L", "k_UL", "yield_fraction"),
    "linear": ("k", "c"),
}


def scaled(name: str, value: float, factor: float) -> float:
    """``value * factor``, except that a yield fraction stays inside (0, 1): scaled to 1 or
    beyond it goes half way from ``value`` to 1 instead (a sensitivity run's ``+h`` step on a
    spring identified at f_y = 0.994 asked for 1.004, which no EPLS has).  The sensitivity
    table divides by the parameter values the runs used (:mod:`exleaf.campaign.analysis`)."""
    v = value * factor
    if name == "yield_fraction" and v >= 1.0 and value < 1.0:
        return value + 0.5 * (1.0 - value)
    return v


def physics_params(spec: dict):
    """The physics-based parameters of a run at the record's layout.

    ``spec["inputs"]["params"]`` (identified or from a parameter file, at its own layout) with
    ``spec["parameters"]`` (absolute values) and ``spec["factors"]`` (multipliers) applied
    there, then carried to the run's layout by Eq. 3.8.  Every step re-validates, so an
    impossible combination raises :class:`ExleafError`.
    """
    base = params_from_dict(spec["inputs"]["params"])
    absolute = dict(spec.get("parameters") or {})
    factors = dict(spec.get("factors") or {})
    allowed = MODEL_PARAMETERS[base.model]
    for name in list(absolute) + list(factors):
        if name not in allowed:
            raise ExleafError(f"parameter {name!r} does not apply to model {base.model!r} (has {', '.join(allowed)})")
    if absolute:
        base = replace(base, **{n: float(v) for n, v in absolute.items()})
    if factors:
        base = replace(base, **{n: scaled(n, float(getattr(base, n)), float(f)) for n, f in factors.items()})
    layout = Layout(spec["layout"]["a"], spec["layout"]["b"])
    if layout != base.layout:
        base = base.with_layout(layout)
    return base


def build_law(spec: dict):
    """``(law, parameter columns)`` for a run: a physics-based law or a model file's law."""
    model = spec["model"]
    if model["kind"] == "file":
        return load_law(spec["inputs"]["model_path"]), {}
    params = physics_params(spec)
    columns = {n: getattr(params, n) for n in MODEL_PARAMETERS[params.model]}
    hangers = spec.get("hangers")
    geometry = None
    if hangers:
        geometry = load_geometry(
            spec["inputs"]["hangers_path"],
            camber_radius=hangers["camber_radius"],
            seat=hangers["seat"],
            clamp_half_length=hangers["clamp_half_length"],
        )
    return make_law(params, geometry), columns


def record_arrays(spec: dict):
    rec = spec["inputs"]["record"]
    return (np.asarray(rec["time"], dtype=float), np.asarray(rec["displacement"], dtype=float), np.asarray(rec["force"], dtype=float))


def decimate(n_points: int, **series) -> dict | None:
    """At most ``n_points`` evenly spaced samples of each series (lists of floats)."""
    if not n_points:
        return None
    n = len(next(iter(series.values())))
    idx = np.unique(np.linspace(0, n - 1, min(n, int(n_points))).round().astype(int))
    return {k: [float(v) for v in np.asarray(s)[idx]] for k, s in series.items()}
