"""The pieces of EPLS identification (:func:`exleaf.fit.identify.identify` puts them together).

- :mod:`.noise`: sensor-noise estimates that signal cannot inflate, and the noise-free path.
- :mod:`.features`: branches of a record and the seed's hand-picked features, done automatically.
- :mod:`.coordinates`: the unconstrained coordinates the least-squares refinement works in.
- :mod:`.report`: what the fit knows (standard errors, bounds) and what it writes.
"""
