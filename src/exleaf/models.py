"""Model files: one JSON file gives one force law.

A model file has a ``model`` key.  EPLS and linear parameter files (``elastic-linear``,
``elastic-nonlinear``, ``linear``) are read by :mod:`exleaf.params`; other model kinds (the
networks) register a loader in :data:`LOADERS` under their ``model`` value.
"""

from __future__ import annotations

from pathlib import Path

from .errors import ExleafError
from .params import MODELS, Layout, params_from_dict
from .validate import read_json

#: ``model`` value -> function(dict) -> force law, for model kinds beyond EPLS and linear.
LOADERS: dict = {}


def _read_json(path) -> dict:
    d = read_json(path, "model file")
    if not isinstance(d, dict) or "model" not in d:
        raise ExleafError(f"model file {path} must hold a JSON object with a 'model' key")
    return d


def load_law(path, layout: Layout | None = None):
    """The force law of a model file, optionally carried to another hanger layout (Eq. 3.8).

    Parameters
    ----------
    path : str or Path
        JSON model file.
    layout : Layout, optional
        Target layout; only physics-based models (EPLS, linear) can be moved.

    Returns
    -------
    ForceLaw
    """
    from .laws import make_law

    if Path(path).suffix.lower() == ".npz":  # a network saved with its weights as arrays
        from .laws.network import load_network

        if layout is not None:
            raise ExleafError("--layout needs a physics-based model; a network cannot be moved to another layout")
        return load_network(path)
    d = _read_json(path)
    model = d["model"]
    if model in MODELS:
        params = params_from_dict(d)
        if layout is not None:
            params = params.with_layout(layout)
        return make_law(params)
    _ensure_loaders()
    if model in LOADERS:
        if layout is not None:
            raise ExleafError(f"--layout needs a physics-based model; {model!r} cannot be moved to another layout")
        return LOADERS[model](d)
    known = sorted(set(MODELS) | set(LOADERS))
    raise ExleafError(f"unknown model {model!r} in {path}; known: {', '.join(known)}")


def _ensure_loaders() -> None:
    """Import the optional model kinds so that they register their loaders."""
    try:
        import exleaf.laws.network  # noqa: F401
    except ModuleNotFoundError as e:
        if e.name != "exleaf.laws.network":
            raise
