"""The Exudyn adapter: the only part of exleaf that imports exudyn.

- :mod:`.connector`: :func:`add_leaf_spring` puts any exleaf force law between two markers or
  bodies, with its history in a data node.
- :mod:`.rig`: the spring-only test rig (:func:`simulate_record`).
- :mod:`.bench_model`: the quarter-car model that ``exleaf bench`` times.
"""

from .connector import LeafSpring, add_leaf_spring, leaf_springs, post_newton, post_step, sync_leaf_springs

__all__ = ["LeafSpring", "add_leaf_spring", "leaf_springs", "post_newton", "post_step", "sync_leaf_springs"]
