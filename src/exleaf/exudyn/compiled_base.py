"""The base of every compiled connector: a symbolic (C++) force expression and the history it reads.

A compiled connector replaces the Python force function of a leaf spring
(:func:`exleaf.exudyn.connector.add_leaf_spring` with ``compiled=True``) by an
``exudyn.symbolic`` expression of the same law.  A symbolic function reads no data node and
writes nothing, so the law's committed history is published from Python into named
``exudyn.symbolic.Real`` s (or short Vectors) that the expression reads, and the registry's
post-step function (:mod:`exleaf.exudyn.connector_registry`), which Exudyn calls for accepted
steps only, commits each step.

What a compiled connector provides
----------------------------------
A subclass of :class:`CompiledSpring`, built as ``Class(mbs, spring, s0, read_output, ...)``
(``spring`` the :class:`~exleaf.exudyn.connector.LeafSpring`, ``s0`` the law's initial state,
``read_output`` a callable reading the connector's deflection output), must

- publish ``s0`` and call :meth:`CompiledSpring._install` with its symbolic ``force(x, t)``
  (``x`` the deflection [m], ``t`` the time [s], both symbolic; the result the force [N]);
- keep :attr:`hot`, a list ``[d·x_prev, d, d·x_next_event, publisher]``: the registry's fast
  path commits a deflection ``x`` by itself (``hot[0] = d·x`` and ``publisher(x)``) when
  ``hot[0] < d·x < hot[2]``, the usual step that moves on along the branch; a connector whose
  state changes every step sets ``hot`` so that the test never holds.  The publisher is
  ``set_x_prev``, or None while the expression does not read ``x_prev`` (the fast path then
  only moves ``hot[0]``);
- offer ``set_x_prev(x)``, publishing the last committed deflection [m];
- implement :meth:`CompiledSpring.commit_event` for every other step and return the
  registry's flags (:data:`TURNED` at a turning point, :data:`KINKED` where the stiffness
  changed, else 0);
- implement :meth:`CompiledSpring.publish_from_state` (put the published history on a law
  state vector, as at the start of a solve) and :attr:`CompiledSpring.state` (the committed law
  state, in the core law's layout).

The base gives :meth:`CompiledSpring.reader` (how the post-step reads the converged
deflection) and :attr:`CompiledSpring.read_time` (the time of that deflection [s]), and
:func:`next_symbol_id` numbers the symbol names uniquely for the whole process.
"""

from __future__ import annotations

import itertools
from functools import partial

import exudyn as exu

#: :meth:`CompiledSpring.commit_event` results (bit flags): the stiffness changed; a new branch
#: (a turning point) too.
KINKED = 1
TURNED = 3

_SYMBOL_IDS = itertools.count()


def next_symbol_id() -> int:
    """A number unique in this process for the symbol names of one compiled spring (an ``id()``
    can be reused after a model is freed, and Exudyn's named symbols are global)."""
    return next(_SYMBOL_IDS)


class CompiledSpring:
    """What every compiled spring shares: its symbolic force function and its readers.

    Subclasses provide :attr:`hot`, ``set_x_prev``, :meth:`commit_event`,
    :meth:`publish_from_state` and :attr:`state` (module notes).
    """

    #: ``[d·x_prev, d, d·x_next_event, publisher]``, read and written by the registry's fast path.
    hot: list

    def _install(self, mbs, spring, read_output, force) -> None:
        """Record ``force(x, t)`` as the connector's symbolic force function.

        Parameters
        ----------
        mbs : exudyn.MainSystem
        spring : LeafSpring
            The connector (its ``object``, ``kind`` and ``free_length`` [m]).
        read_output : callable
            Reads the connector's deflection output (solvers other than Newton's).
        force : callable
            ``force(x, t)`` of symbolic deflection [m] and time [s], the symbolic force [N].
        """
        from exudyn.advancedUtilities import CreateSymbolicUserFunction

        arguments = []
        if spring.kind == "coordinate":
            # the connector's offset is the free length; as a constant, and left out when zero, it
            # saves two expression nodes wherever x appears (Exudyn re-evaluates each appearance)
            free_length = float(spring.free_length)

            def leaf_spring_force(mbs, t, itemNumber, displacement, velocity, stiffness, damping, offset):
                arguments.append((displacement, t))
                return force(displacement - free_length if free_length else displacement, t)
        else:

            def leaf_spring_force(mbs, t, itemNumber, deltaL, deltaL_t, stiffness, damping, f):
                arguments.append((deltaL, t))
                return force(deltaL, t)

        self.symbolic = CreateSymbolicUserFunction(mbs, leaf_spring_force, "springForceUserFunction", spring.object)
        mbs.SetObjectParameter(spring.object, "springForceUserFunction", self.symbolic)
        self._argument = arguments[0][0].Evaluate
        self._argument_time = arguments[0][1].Evaluate
        self._argument_offset = spring.free_length if spring.kind == "coordinate" else 0.0
        self._output = read_output
        self._free_length = spring.free_length
        self._mbs = mbs
        self.read_time = self._argument_time

    def reader(self, from_argument: bool):
        """``(read, offset)``: the deflection is ``read() - offset`` [m].

        ``from_argument``: read the force function's last argument, a named symbolic Real that
        Exudyn sets at every evaluation; after an accepted step of a Newton solver it holds the
        converged deflection (the residual that showed convergence was the last evaluation),
        and reading it costs a third of ``GetObjectOutput``.  Otherwise the connector's output
        and the system time are read.
        """
        if from_argument:
            self.read_time = self._argument_time
            return self._argument, self._argument_offset
        self.read_time = partial(self._mbs.systemData.GetTime, exu.ConfigurationType.Current)
        return self._output, self._free_length

    def start_solve(self, clock, settings) -> None:
        """At the first post-step of a solve: ``clock[0]`` is the time [s] of the post-step in
        progress from now on, ``settings`` Exudyn's simulation settings (or None).  Nothing by
        default."""

    def publish_from_state(self, state) -> None:
        """Publish the law state vector ``state`` (the committed history starts there)."""
        raise NotImplementedError

    @property
    def state(self):
        """The committed law state, in the core law's layout."""
        raise NotImplementedError

    def commit_event(self, x: float, ahead: float) -> int:
        """Commit the deflection ``x`` [m] (``ahead = d·x``) of a step the fast path did not
        commit; return the registry's flags (:data:`TURNED`, :data:`KINKED` or 0)."""
        raise NotImplementedError
