"""Checks shared by every parameter object and data-file reader: one clear error each."""

from __future__ import annotations

import json
import math
from pathlib import Path

from .errors import ExleafError


def number(name: str, value, positive: bool = False, nonneg: bool = False, text: bool = False) -> float:
    """``value`` as a finite float, or an :class:`ExleafError` naming ``name``.

    Parameters
    ----------
    name : str
        What the value is, for the message.
    value : object
        A number (int, float, numpy scalar).  A string (``"1.3e6"`` in a parameter file) and a
        boolean are refused: where a file or an object holds a number it must be one.
    positive, nonneg : bool
        Also require ``> 0`` or ``>= 0``.
    text : bool
        Also take a string that spells a number (command-line values).
    """
    if isinstance(value, (bool, bytes)) or (isinstance(value, str) and not text):
        raise ExleafError(f"{name} must be a number, got {value!r}" + (" (a string: write it without quotes)" if isinstance(value, str) else ""))
    try:
        v = float(value)
    except (TypeError, ValueError):
        raise ExleafError(f"{name} must be a number, got {value!r}") from None
    if not math.isfinite(v):
        raise ExleafError(f"{name} must be finite, got {value!r}")
    if positive and v <= 0:
        raise ExleafError(f"{name} must be positive, got {v}")
    if nonneg and v < 0:
        raise ExleafError(f"{name} must be non-negative, got {v}")
    return v


#: Shortest hanger spacing [m] exleaf accepts: a leaf spring's spans are tens of centimetres.
MIN_SPAN = 0.05


def check_spans(a: float, b: float, clamp_half_length: float = 0.0) -> None:
    """Refuse hanger spacings that no leaf spring has: ``a`` or ``b`` [m] less than
    :data:`MIN_SPAN` beyond the clamp's half length [m] (0: no clamp given).

    Raises
    ------
    ExleafError
        One line naming the spacing, its value and the limit.
    """
    shortest = clamp_half_length + MIN_SPAN
    for name, v in (("front spacing a", a), ("rear spacing b", b)):
        if v < shortest:
            where = f"the clamp's half length {clamp_half_length:g} m + " if clamp_half_length else ""
            raise ExleafError(
                f"--layout: {name} = {v:g} m is shorter than {where}{MIN_SPAN:g} m; spacings are "
                "in metres from the axle seat to the hanger (the seed's normal layout: 0.51,0.478)"
            )


def read_json(path, what: str = "file"):
    """Parse a JSON file; missing, unreadable and broken files get a one-line error.

    Parameters
    ----------
    path : str or Path
    what : str
        What the file is ("parameter file", "hanger file"...), for the message.
    """
    path = Path(path)
    try:
        text = path.read_text()
    except FileNotFoundError:
        raise ExleafError(f"{what} not found: {path}") from None
    except OSError as e:
        raise ExleafError(f"cannot read {what} {path}: {e.strerror}") from None
    except UnicodeDecodeError:
        raise ExleafError(f"{what} {path} is not a text (JSON) file") from None
    try:
        return json.loads(text)
    except json.JSONDecodeError as e:
        raise ExleafError(f"broken JSON in {path}: {e.msg} at line {e.lineno}") from None


def read_json_object(path, what: str = "data file") -> dict:
    """:func:`read_json` of a file that must hold a JSON object."""
    d = read_json(path, what)
    if not isinstance(d, dict):
        raise ExleafError(f"{path} must hold a JSON object")
    return d


def check_keys(d, allowed: set, where: str) -> None:
    """Refuse a non-dict ``d`` and keys of ``d`` outside ``allowed`` (``where`` names it)."""
    if not isinstance(d, dict):
        raise ExleafError(f"{where} must be a JSON object")
    unknown = sorted(set(d) - allowed)
    if unknown:
        raise ExleafError(f"{where}: unknown key(s) {', '.join(unknown)}")
