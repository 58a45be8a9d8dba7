"""Force laws in numpy only: EPLS (both formulations), linear baseline, Masing, the tabulated
exponential law of Fancher et al. (SAE 800905), Exudyn's native friction spring (a Jenkins element
beside a linear spring), networks.

Nothing in this package imports Exudyn.  Laws are built from parameters, model dicts and
model files by :mod:`exleaf.laws.registry` (:func:`make_law`, :func:`load_law`).
"""

from .base import ForceLaw, check_history, is_force_law
from .epls import EPLS
from .linear import LinearSpring
from .registry import law_from_dict, load_law, make_law

__all__ = ["EPLS", "ForceLaw", "LinearSpring", "check_history", "is_force_law", "law_from_dict", "load_law", "make_law"]
