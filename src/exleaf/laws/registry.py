"""The one way to get a force law: from parameters, from a model dict, or from a model file.

- :func:`make_law`: a parameter object (:class:`~exleaf.params.EPLSParams`,
  :class:`~exleaf.params.LinearParams`, :class:`~exleaf.laws.masing.MasingParams` or
  :class:`~exleaf.laws.fancher.FancherParams` or
  :class:`~exleaf.laws.friction.FrictionParams`) gives its
  law; with a hanger geometry (given, or the
  parameters' own ``continuous_length``) an EPLS spring gets its continuous loaded length
  (:class:`~exleaf.laws.epls_variable.EPLSVariable`, the stiffness ratio from the
  parameters' layout law).
- :func:`law_from_dict`: a model description as a model file holds it (``model`` key:
  ``elastic-linear``, ``elastic-nonlinear``, ``linear``, ``masing``, ``fancher``, ``exudyn-friction`` or a
  network kind).
- :func:`load_law`: a model file (``.json``, or ``.npz`` for a network with array weights),
  optionally carried to another hanger layout (Eq. 3.8; physics-based models only).

The command line, the campaign tasks and the suspension and vehicle descriptions all build
their laws here.
"""

from __future__ import annotations

from pathlib import Path

from ..errors import ExleafError
from ..params import MODELS, EPLSParams, Layout, LinearParams, params_from_dict
from ..validate import read_json
from .epls import EPLS
from .epls_variable import EPLSVariable
from .fancher import MODEL as FANCHER_MODEL
from .fancher import Fancher, FancherParams
from .friction import MODEL as FRICTION_MODEL
from .friction import ExudynFriction, FrictionParams
from .linear import LinearSpring
from .masing import MODEL as MASING_MODEL
from .masing import Masing, MasingParams
from .network import NETWORK_MODELS
from .network_files import load_network, network_from_dict

#: Every ``model`` value a model file may hold.
MODEL_NAMES = MODELS + (MASING_MODEL, FANCHER_MODEL, FRICTION_MODEL) + NETWORK_MODELS


def make_law(params, geometry=None):
    """The force law of a parameter object.

    Parameters
    ----------
    params : EPLSParams, LinearParams, MasingParams, FancherParams or FrictionParams
    geometry : object with ``spans(x) -> (a, b)``, optional
        Hanger geometry (e.g. :class:`exleaf.geometry.hanger.HangerGeometry`): the EPLS spring's loaded
        length follows the hanger contacts; ``params`` hold at ``params.layout``.  Default:
        the parameters' ``continuous_length`` (carried to its hangers' layout first), if any.

    Returns
    -------
    EPLS, EPLSVariable, LinearSpring, Masing, Fancher or ExudynFriction
    """
    if geometry is None and isinstance(params, EPLSParams) and params.continuous_length is not None:
        if params.continuous_length.layout != params.layout:
            params = params.with_layout(params.continuous_length.layout)
        geometry = params.continuous_length.geometry
    if geometry is not None:
        if not isinstance(params, EPLSParams):
            raise ExleafError("a hanger geometry needs an EPLS model (continuous loaded length)")
        return EPLSVariable(params, geometry, law=params.layout_law)
    if isinstance(params, EPLSParams):
        return EPLS(params)
    if isinstance(params, LinearParams):
        return LinearSpring(params)
    if isinstance(params, MasingParams):
        return Masing(params)
    if isinstance(params, FancherParams):
        return Fancher(params)
    if isinstance(params, FrictionParams):
        return ExudynFriction(params)
    raise TypeError(f"no force law for {type(params).__name__}")


def law_from_dict(d: dict, layout: Layout | None = None, base="."):
    """The force law of a model description (the JSON object of a model file).

    ``layout`` carries a physics-based model to another hanger layout (by its layout law); a
    network cannot be moved and is refused with a layout.  ``base``: the folder relative paths
    of the description start from.
    """
    if not isinstance(d, dict) or "model" not in d:
        raise ExleafError("a model description must be a JSON object with a 'model' key")
    model = d["model"]
    if model in MODELS:
        params = params_from_dict(d, base)
        return make_law(params if layout is None else params.with_layout(layout))
    if model == MASING_MODEL:  # its reversal curve has no layout law
        _refuse_layout(layout, "a Masing law")
        return Masing(MasingParams.from_dict(d))
    if model == FANCHER_MODEL:  # tables measured at one layout: no layout law
        _refuse_layout(layout, "a Fancher law")
        return Fancher(FancherParams.from_dict(d))
    if model == FRICTION_MODEL:  # no layout law
        _refuse_layout(layout, "an Exudyn friction law")
        return ExudynFriction(FrictionParams.from_dict(d))
    if model in NETWORK_MODELS:
        _refuse_layout(layout, repr(model))
        return network_from_dict(d)
    raise ExleafError(f"unknown model {model!r}; known: {', '.join(sorted(MODEL_NAMES))}")


def load_law(path, layout: Layout | None = None):
    """The force law of a model file, optionally carried to another hanger layout (its layout law).

    Parameters
    ----------
    path : str or Path
        JSON model file, or a network's ``.npz``.
    layout : Layout, optional
        Target layout; only physics-based models (EPLS, linear) can be moved.

    Returns
    -------
    ForceLaw
    """
    if Path(path).suffix.lower() == ".npz":  # a network saved with its weights as arrays
        _refuse_layout(layout, "a network")
        return load_network(path)
    d = read_json(path, "model file")
    if not isinstance(d, dict) or "model" not in d:
        raise ExleafError(f"model file {path} must hold a JSON object with a 'model' key")
    if d["model"] not in MODEL_NAMES:
        raise ExleafError(f"unknown model {d['model']!r} in {path}; known: {', '.join(sorted(MODEL_NAMES))}")
    return law_from_dict(d, layout, Path(path).parent)


def _refuse_layout(layout, what: str) -> None:
    if layout is not None:
        raise ExleafError(f"--layout needs a physics-based model; {what} cannot be moved to another layout")
