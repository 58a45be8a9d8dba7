"""Imported once by the local pool's fork server: every worker is forked already warm.

Importing this module imports the identification (scipy) and compiles (or loads from numba's
cache) the force-law kernels; workers forked from the server inherit both, so a new pool is
ready in milliseconds instead of each worker paying the imports and the JIT again.
"""

from .tasks import warm_up

warm_up()
