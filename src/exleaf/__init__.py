"""exleaf: leaf-spring models (EPLS, neural networks) and validation studies for Exudyn.

The force laws in :mod:`exleaf.laws` are plain numpy; only :mod:`exleaf.exudyn` imports
Exudyn.  Units are SI throughout and compression is negative.
"""

from .errors import ExleafError

__version__ = "0.1.0"
__all__ = ["ExleafError", "__version__"]
