"""Force laws in numpy only: EPLS (both formulations), linear baseline, networks.

Nothing in this package imports Exudyn.  :func:`make_law` turns a parameter object into its
law.
"""

from .base import ForceLaw, check_history, is_force_law
from .epls import EPLS
from .linear import LinearSpring


def make_law(params):
    """The force law for a parameter object (EPLS or linear)."""
    from ..params import EPLSParams, LinearParams

    if isinstance(params, EPLSParams):
        return EPLS(params)
    if isinstance(params, LinearParams):
        return LinearSpring(params)
    raise TypeError(f"no force law for {type(params).__name__}")


__all__ = ["EPLS", "ForceLaw", "LinearSpring", "check_history", "is_force_law", "make_law"]
