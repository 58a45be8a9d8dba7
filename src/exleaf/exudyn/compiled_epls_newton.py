"""Committing compiled EPLS springs from the post-Newton function: no publish on the usual step.

The post-step commit (:mod:`exleaf.exudyn.connector_registry`) publishes ``x_prev`` after every
accepted step on an envelope, because a reversal in the next step leaves from there.  Here the
history lives in Python only, and a reversal is caught after the Newton solve of its step
instead, with Exudyn's discontinuous iteration (the mechanism of contact switching):

- While a spring is committed here, its expression reads ``x_prev`` far behind (its reversal
  test never holds, :attr:`CompiledEPLS.quiet`), so it evaluates the committed branch; that is
  the core law's step for every deflection that does not move back behind the committed
  ``x_prev``.
- After each Newton solve the converged deflection is compared with the committed ``x_prev``
  and the next kink.  Usually it lies between them: it becomes the step's commit (one float, no
  publish).  A deflection behind ``x_prev`` was solved with the wrong branch: the committed
  ``x_prev`` is published (the expression then is the core law's step for any deflection) and a
  discontinuous error above Exudyn's tolerance makes the solver repeat the step's Newton solve,
  which then converges on the core law's step.  Past a kink, or at a turning point so solved,
  the new branch is worked out (:meth:`CompiledEPLS.commit_event`) and published for the next
  step, the committed history kept aside until the next step shows this one accepted.
- Acceptance is read from the time Exudyn passes: a later time is the next step (the last one
  was accepted), the same time a repeated Newton solve of the step, an earlier one a shorter
  step after a rejection, or a new solve (told apart by the start-of-step time).  Repeated and
  rejected steps go back to the history committed at their start, whatever they published.

So the history is the core law's on the accepted step-end deflections, as with the post-step
commit, at the cost of one extra Newton solve per turning point on an envelope; where those
come more often than about one in :data:`REPEAT_SPACING` steps, the springs go back to the
post-step commit for the rest of the solve.  It needs
Exudyn's discontinuous iterations (at least :data:`MIN_DISCONTINUOUS_ITERATIONS`); with fewer,
and for explicit solvers (which call no post-Newton function), the post-step commit stays.
What it costs is measured by ``python benchmarks/compiled_connector_cost.py`` (figures on the
adapter page, ``docs/exudyn_adapter.md``).
"""

from __future__ import annotations

from collections import deque

import exudyn as exu

_SOS = exu.ConfigurationType.StartOfStep
_INF = float("inf")
#: The discontinuous error [-] that makes Exudyn repeat a step's Newton solve (far above any
#: tolerance of its discontinuous iteration).
REPEAT = 1e10
#: Fewest discontinuous iterations per step this commit needs: a turning point takes one
#: repeat, a repeated or rejected step another; with fewer the post-step commit is used.
MIN_DISCONTINUOUS_ITERATIONS = 3
#: Fewest steps per repeated Newton solve for this commit to pay: a repeat costs about one
#: step's Newton solve, a publish saved about a quarter of a native spring's step, so where
#: turning points on the envelopes come more often (a four-spring truck on a rough road with
#: large steps: one repeat in about two steps) the springs go back to the post-step commit for
#: the rest of the solve.  Judged over the last :data:`REPEATS_KEPT` repeats.
REPEAT_SPACING = 50
REPEATS_KEPT = 10


class SpringCommit:
    """The post-Newton commit of one compiled EPLS spring (module notes).

    ``before`` is ``d·x_prev`` committed at the start of the step in progress; ``spring.hot[0]``
    the step's own commit so far.  While an event of the step waits for acceptance,
    ``pending = (snapshot, d·next kink)`` and ``hot[2]`` is ``-inf``, so that the fast path
    always hands the spring to :meth:`check` and :meth:`commit`.
    """

    def __init__(self, spring, read, offset):
        self.spring = spring
        self.hot = spring.hot
        self.read = read
        self.offset = offset
        self.before = spring.hot[0]
        self.pending = None
        self.exact_at = None  # the d·x_prev published itself (reversal test active), or None

    def begin(self) -> None:
        """At a solve's start: publish ``x_prev`` far behind and commit here from now on."""
        spring = self.spring
        if self.pending is not None:
            self.hot[2] = self.pending[1]
        spring.set_quiet(True)
        self.before = self.hot[0]
        self.pending = self.exact_at = None

    def end(self) -> None:
        """Hand the spring back to the post-step commit (its published ``x_prev`` as there)."""
        if self.pending is not None:
            self.hot[2] = self.pending[1]
            self.pending = None
        self.spring.set_quiet(False)

    def check(self, new: bool, x: float) -> bool:
        """For a step the fast path did not commit, at the converged deflection ``x`` [m] (read
        once by the post-Newton function): accept or undo the events of the last step, and tell
        whether this Newton solve must be repeated (it used what an undone step published, or
        moved back behind ``x_prev`` on the branch ahead)."""
        hot, spring = self.hot, self.spring
        if self.pending is not None:
            snapshot, kink = self.pending
            self.pending = None
            if new:  # the last step was accepted: its events stand
                hot[2] = kink
                self.before = hot[0]
            else:  # repeated or rejected: back to the step's start, solved on the law's step
                spring.restore(snapshot)
                self.before = hot[0]
                spring.publish_exact()
                self.exact_at = self.before
                return True
        self.x = x
        self.ahead = hot[1] * x
        if self.ahead < self.before and self.exact_at != self.before:
            # solved on the branch ahead, but moved back behind x_prev: solve again on the law's
            # step (no Jacobian for it: one near x_prev would mix both branches' slopes; the
            # commit of the turning point asks for one on the new branch)
            spring.publish_exact()
            self.exact_at = self.before
            return True
        return False

    def commit(self) -> int:
        """Commit the deflection :meth:`check` read (exact: no repeat was needed); the registry's
        flags of its events (published for the next step, kept aside until it shows this one
        accepted)."""
        hot, before, ahead = self.hot, self.before, self.ahead
        if before <= ahead < hot[2]:
            hot[0] = ahead
            return 0
        snapshot = self.spring.snapshot()
        hot[0] = before
        flags = self.spring.commit_event(self.x, ahead)
        self.exact_at = None  # commit_event published x_prev far behind (quiet)
        self.pending = (snapshot, hot[2])
        hot[2] = -_INF
        return flags


def make_post_newton(commits: list, start, events, stop):
    """The post-Newton function committing ``commits`` (:class:`SpringCommit` s, filled by
    ``start(mbs)`` at each solve's start, which returns False where this commit must not be used);
    ``events(mbs, t, step)`` is the registry's Jacobian rule for turning points and kinks;
    ``stop(mbs)`` hands the springs back to the post-step commit (repeats too frequent,
    :data:`REPEAT_SPACING`), after which this function commits nothing until the next solve.

    Lean on purpose: its first lines run after every Newton solve, and they are most of what
    the commit costs.  The single spring of most models is bound to locals at a solve's start
    (its ``before`` kept here, handed to the :class:`SpringCommit` around its slow path).
    """
    ok = [0.0, -1.0]
    t_last = t_start = _INF  # the time of the last call, and that of the step's start
    before = 0.0
    one = hot1 = read1 = None
    offset1 = 0.0
    repeats = deque(maxlen=REPEATS_KEPT)  # the times of the last repeats

    def hand_back(mbs):
        # at a repeat: every spring on the history of the step's start (no event is pending
        # then), published as the post-step commit publishes it, for the repeated solve
        nonlocal one, hot1, read1
        for c in commits:
            c.hot[0] = c.before
            c.end()
        commits.clear()
        one = hot1 = read1 = None
        stop(mbs)

    def every(mbs, t, new):
        # all springs, each on its fast path or its slow one; events are committed only when no
        # spring needs the Newton solve repeated (else they are worked out again then)
        slow = []
        for c in commits:
            hot = c.hot
            if new:
                c.before = hot[0]
            else:
                hot[0] = c.before
            x = c.read() - c.offset
            ahead = hot[1] * x
            if c.before <= ahead < hot[2]:
                hot[0] = ahead
            else:
                slow.append((c, x))
        if not slow:
            return ok
        if sum(c.check(new, x) for c, x in slow):
            repeats.append(t)
            if len(repeats) == REPEATS_KEPT and t - repeats[0] < REPEATS_KEPT * REPEAT_SPACING * (t - t_start):
                hand_back(mbs)
            return [REPEAT, -1.0]
        flags = 0
        for c, _ in slow:
            flags |= c.commit()
        if flags:
            events(mbs, t, t - t_start)
        return ok

    def with_one(mbs, t, new):
        # the bound spring through the general path (its before handed over and back)
        nonlocal before
        if new:
            before = hot1[0]
        one.before = before
        result = every(mbs, t, new)
        if one is not None:  # (None: handed back to the post-step commit)
            before = one.before
        return result

    def again(mbs, t):
        # the same time again (a repeated Newton solve), or an earlier one: a shorter step after
        # a rejection (same start of step) or a new solve
        nonlocal t_last, t_start, one, hot1, read1, offset1
        new = False
        if t < t_last:
            t0 = mbs.systemData.GetTime(_SOS)
            if t0 != t_start or t_last == _INF:
                t_start = t0
                one = hot1 = read1 = None
                repeats.clear()
                if not start(mbs):
                    commits.clear()
                elif len(commits) == 1:
                    one = commits[0]
                    hot1, read1, offset1 = one.hot, one.read, one.offset
                new = True
        t_last = t
        return every(mbs, t, new) if one is None else with_one(mbs, t, new)

    def post_newton(mbs, t):
        nonlocal t_last, t_start, before
        if t > t_last:  # the next step: the last one was accepted
            t_start = t_last
            t_last = t
            if hot1 is None:
                return every(mbs, t, True)
            before = hot1[0]
            ahead = hot1[1] * (read1() - offset1)
            if before <= ahead < hot1[2]:
                hot1[0] = ahead
                return ok
            return with_one(mbs, t, True)
        return again(mbs, t)

    def restart():
        nonlocal t_last, t_start
        t_last = t_start = _INF

    post_newton.restart = restart
    return post_newton
