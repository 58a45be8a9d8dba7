"""Is a user's record plausible for a vehicle leaf spring?  One rule, used where records enter.

exleaf works in SI units with compression negative (a loaded spring has negative displacement
and negative force).  A record in millimetres, in kilonewtons, or with compression positive
still parses, and then gives a stiffness a thousand times off or a law that runs backwards
without a word.  :func:`record_problems` says why a record looks like that, and
:func:`check_record` refuses it (one line: :class:`~exleaf.errors.ExleafError`) unless the
caller accepts unusual input on purpose (``--accept-unusual`` on the command line).

The rule (physically plausible ranges of a vehicle leaf spring, with margin):

- displacement: the largest deflection ``max |x|`` lies in :data:`DEFLECTION_RANGE`
  (1 mm .. 0.3 m); above it the record is likely in mm (or cm), below it in km or not a
  deflection at all;
- force: the largest force ``max |F|`` lies in :data:`FORCE_RANGE` (100 N .. 1e6 N); below it
  the record is likely in kN, above it in mN or not a leaf spring;
- stiffness: the slope of the least-squares line of force on displacement lies in
  :data:`STIFFNESS_RANGE` (1e4 .. 1e8 N/m) when the displacement moves at all; a negative
  slope means one column has the other sign;
- signs: compression is negative, so a record whose displacement or force is mostly
  positive (more than half the samples) has its signs flipped.

The rule of the layouts (hanger spacings) is :data:`SPACING_RANGE`, in :func:`check_layout`.
"""

from __future__ import annotations

import numpy as np

from ..errors import ExleafError

#: Largest deflection [m] of a plausible record: at least a millimetre, at most 0.3 m.
DEFLECTION_RANGE = (1e-3, 0.3)
#: Largest force [N] of a plausible record.
FORCE_RANGE = (100.0, 1e6)
#: Slope [N/m] of force on displacement of a plausible record.
STIFFNESS_RANGE = (1e4, 1e8)
#: Hanger spacing a or b [m] from the axle seat that a leaf spring can have.
SPACING_RANGE = (0.05, 2.0)
#: The option that accepts what these checks refuse.
ACCEPT_OPTION = "--accept-unusual"


def reversed_convention(columns: dict) -> str | None:
    """Why a record looks recorded with compression positive, or None.

    ``columns``: ``{"displacement": [m], "force": [N]}`` (either or both).  Most samples
    positive in one of them is the sign, as exleaf's convention has a loaded spring at
    negative displacement and force.
    """
    positive = [name for name, v in columns.items() if v is not None and np.mean(np.asarray(v) > 0) > 0.5]
    if not positive:
        return None
    return f"{' and '.join(positive)} mostly positive: the signs look flipped (exleaf takes compression as negative); negate those columns"


def record_problems(displacement, force=None) -> list[str]:
    """Why ``displacement`` [m] (and ``force`` [N], if given) do not look like a leaf spring's
    record in SI units with compression negative: one short cause each, [] when plausible."""
    x = np.asarray(displacement, dtype=float)
    F = None if force is None else np.asarray(force, dtype=float)
    problems = []
    if x.size == 0:
        return problems
    peak_x = float(np.max(np.abs(x)))
    lo, hi = DEFLECTION_RANGE
    if peak_x > hi:
        problems.append(f"displacement reaches {peak_x:.4g}, beyond the {hi:g} m a leaf spring deflects: likely in mm (divide by 1000)")
    elif peak_x < lo:
        problems.append(f"displacement peaks at {peak_x:.3g} m, below the {lo * 1e3:g} mm a leaf spring's record moves: likely not in metres")
    if F is not None and F.size:
        peak_F = float(np.max(np.abs(F)))
        lo_F, hi_F = FORCE_RANGE
        if peak_F < lo_F:
            problems.append(f"force peaks at {peak_F:.4g}, below the {lo_F:g} N a leaf spring carries: likely in kN (multiply by 1000)")
        elif peak_F > hi_F:
            problems.append(f"force reaches {peak_F:.4g} N, beyond the {hi_F:.0e} N of a vehicle leaf spring: likely not in newtons")
        if np.ptp(x) > 0 and F.size == x.size:
            slope = float(np.polyfit(x, F, 1)[0])
            lo_k, hi_k = STIFFNESS_RANGE
            if slope < 0:
                problems.append(f"force falls as displacement grows (slope {slope:.3g} N/m): one of the two columns has the other sign")
            elif not problems and not lo_k <= slope <= hi_k:
                cause = "likely force in kN or displacement in mm" if slope < lo_k <= 1000 * slope else "check the units of both columns"
                problems.append(
                    f"stiffness (slope of force on displacement) {slope:.3g} N/m is outside {lo_k:.0e}..{hi_k:.0e} N/m of a leaf spring: {cause}"
                )
    flipped = reversed_convention({"displacement": x, "force": F})
    if flipped:
        problems.append(flipped)
    return problems


def check_record(displacement, force=None, what: str = "record", accept_unusual: bool = False) -> None:
    """Refuse an implausible record in one line (:func:`record_problems`), unless
    ``accept_unusual``.

    Raises
    ------
    ExleafError
        ``"<what>: <cause>; ... (--accept-unusual takes it as it is)"``.
    """
    if accept_unusual:
        return
    problems = record_problems(displacement, force)
    if problems:
        raise ExleafError(f"{what}: {'; '.join(problems)} ({ACCEPT_OPTION} takes it as it is)")


def check_frame(df, what: str, accept_unusual: bool = False) -> None:
    """:func:`check_record` of a record's ``displacement`` and (if there) ``force`` columns."""
    force = df["force"].to_numpy() if "force" in df.columns else None
    check_record(df["displacement"].to_numpy(), force, what, accept_unusual)


def check_layout(a: float, b: float, what: str = "--layout", accept_unusual: bool = False) -> None:
    """Refuse hanger spacings ``a``, ``b`` [m] outside :data:`SPACING_RANGE` (millimetres, or no
    leaf spring), unless ``accept_unusual``."""
    if accept_unusual:
        return
    lo, hi = SPACING_RANGE
    for name, v in (("front spacing a", a), ("rear spacing b", b)):
        if not lo <= v <= hi:
            hint = " (likely in mm: give metres)" if v > hi and v / 1000 <= hi else ""
            raise ExleafError(
                f"{what}: {name} = {v:g} m is outside the {lo:g}..{hi:g} m of a leaf spring{hint}; "
                "spacings are in metres from the axle seat to the hanger (the seed's normal "
                f"layout: 0.51,0.478; {ACCEPT_OPTION} takes it as it is)"
            )


def check_stiffness(k: float, what: str = "stiffness", accept_unusual: bool = False) -> None:
    """Refuse a stiffness ``k`` [N/m] outside :data:`STIFFNESS_RANGE`, unless ``accept_unusual``."""
    lo, hi = STIFFNESS_RANGE
    if accept_unusual or lo <= k <= hi:
        return
    hint = " (likely in N/mm: multiply by 1000)" if k < lo and k * 1000 >= lo else ""
    raise ExleafError(f"{what} {k:g} N/m is outside the {lo:.0e}..{hi:.0e} N/m of a leaf spring{hint} ({ACCEPT_OPTION} takes it as it is)")
