"""Descriptions of suspensions and vehicles with their file loaders (pure numpy, no Exudyn).

The springs (:mod:`exleaf.geometry.stack`), hangers (:mod:`exleaf.geometry.hanger`) and parameters
(:mod:`exleaf.params`) have their own modules; this package holds what is built from them:
:mod:`.suspension` (spring mount, rigid parts, the simplified suspension) and :mod:`.vehicle`.
"""
