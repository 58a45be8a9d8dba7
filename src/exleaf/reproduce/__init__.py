"""Reproducing the published results: what a run ran on, and how two results folders differ.

- :mod:`exleaf.reproduce.provenance` records the environment of an ``exleaf studies`` run
  (exleaf's commit, Python, the numerical libraries, the BLAS kernel) in
  ``<results>/provenance.json``;
- :mod:`exleaf.reproduce.compare` compares two results folders: the verdicts of the study pages
  and every number of every ``metrics.json``, with a tolerance (``exleaf studies --check``).

Both are core modules: they import neither Exudyn nor an experiment.
"""
