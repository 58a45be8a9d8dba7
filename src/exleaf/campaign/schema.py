"""The campaign file's schema: the tables and keys a campaign TOML may hold, their types and ranges.

:func:`validate_document` reads the dict that :mod:`tomllib` gives through the pydantic models
below (unknown keys refused, every value checked) and returns a :class:`CampaignFile`; a
mistake becomes a :class:`SchemaProblem` holding the key path (``("runs", 0, "engine")``) and a
one-line message, which :mod:`exleaf.campaign.spec` turns into ``FILE:LINE: key: message``.
What depends on more than one key or on other files (a stage's options, known layouts, model
files, parameter combinations, the records folder) is checked there, on the validated file.
The format, every key, is described in :mod:`exleaf.campaign.spec`.
"""

import math
import re
import typing
from typing import Annotated, Any, Optional, Union

from pydantic import BaseModel, BeforeValidator, ConfigDict, Field, ValidationError
from pydantic_core import PydanticCustomError

from .lines import format_path

#: A name of the campaign, a layout or a run label: letters, digits, ``_``, ``-``, ``.``.
NAME = re.compile(r"^[A-Za-z0-9][A-Za-z0-9_.-]*$")
OPTIMISERS = ("Nelder-Mead", "Powell")


class SchemaProblem(Exception):
    """A campaign value the schema refuses: ``path`` (key path tuple) and ``message``."""

    def __init__(self, path: tuple, message: str):
        super().__init__(message)
        self.path, self.message = tuple(path), message


def _refuse(message: str):
    return PydanticCustomError("campaign", "{message}", {"message": message})


# -- value types, with the messages the campaign errors give -----------------------------------


def _string(v):
    if not isinstance(v, str):
        raise _refuse(f"must be a string, got {v!r}")
    return v


def _name(v):
    v = _string(v)
    if not NAME.match(v):
        raise _refuse(f"{v!r} is not a valid name (letters, digits, '_', '-', '.')")
    return v


def _choice(*choices):
    def check(v):
        v = _string(v)
        if v not in choices:
            raise _refuse(f"unknown value {v!r}; choose from {', '.join(choices)}")
        return v

    return check


def _strings(v):
    """A string or a non-empty list of distinct strings, as a tuple."""
    values = [v] if isinstance(v, str) else v
    if not isinstance(values, list) or not values or not all(isinstance(s, str) for s in values):
        raise _refuse(f"must be a string or a non-empty list of strings, got {v!r}")
    if len(set(values)) != len(values):
        raise _refuse(f"lists a value twice: {values!r}")
    return tuple(values)


def _number(low=None, high=None, integer=False, open_low=False):
    def check(v):
        ok_type = isinstance(v, int) if integer else isinstance(v, (int, float))
        if isinstance(v, bool) or not ok_type or not math.isfinite(v):
            raise _refuse(f"must be {'an integer' if integer else 'a finite number'}, got {v!r}")
        if low is not None and (v <= low if open_low else v < low) or high is not None and v > high:
            raise _refuse(f"must lie in {'(' if open_low else '['}{low}, {high}], got {v!r}")
        return v

    return check


def _boolean(v):
    if not isinstance(v, bool):
        raise _refuse(f"must be true or false, got {v!r}")
    return v


def _worker_counts(v):
    if not isinstance(v, list) or not all(isinstance(w, int) and not isinstance(w, bool) and w >= 1 for w in v):
        raise _refuse(f"must be a list of worker counts >= 1, got {v!r}")
    return tuple(v)


def checked(check, value, path: tuple):
    """``check(value)`` (one of this module's value checks), its refusal as a :class:`SchemaProblem` at ``path``."""
    try:
        return check(value)
    except PydanticCustomError as e:
        raise SchemaProblem(path, e.context["message"]) from None


def choices_of(*choices):
    """The check of a string or non-empty list of distinct strings, each one of ``choices``."""

    def check(v):
        values = _strings(v)
        bad = [s for s in values if s not in choices]
        if bad:
            raise _refuse(f"unknown value {bad[0]!r}; choose from {', '.join(choices)}")
        return values

    return check


choice_of = _choice


String = Annotated[str, BeforeValidator(_string)]
Name = Annotated[str, BeforeValidator(_name)]
Strings = Annotated[tuple, BeforeValidator(_strings)]
Boolean = Annotated[bool, BeforeValidator(_boolean)]


def Number(**limits):
    """A finite number (``integer=True``: an int) within ``low``/``high`` (``open_low``: ``low`` excluded)."""
    return Annotated[Union[int, float], BeforeValidator(_number(**limits))]


def Choice(*choices):
    """One of the strings ``choices``."""
    return Annotated[str, BeforeValidator(_choice(*choices))]


Seat = Choice("pinned", "clamped")
Optimiser = Choice(*OPTIMISERS)


# -- the tables ---------------------------------------------------------------------------------


class _Table(BaseModel):
    """A TOML table: unknown keys refused, read-only once validated."""

    model_config = ConfigDict(extra="forbid", frozen=True)


class _TableWithOptions(_Table):
    """A table that also holds its stage's options (checked against the stage, :mod:`.spec`)."""

    model_config = ConfigDict(extra="allow", frozen=True)

    @property
    def options(self) -> dict:
        """The keys beyond the schema's: the stage options as written."""
        return dict(self.model_extra or {})


class CampaignHead(_Table):
    """``[campaign]``."""

    name: Name
    description: String = ""
    records: String = "."
    pattern: String = "{spring}_{layout}_{signal}.csv"
    trace_points: Number(low=0, high=100000, integer=True) = 200
    scaling: Annotated[tuple, BeforeValidator(_worker_counts)] = ()
    scaling_sample: Number(low=1, high=100000, integer=True) = 24


class Identification(_Table):
    """``[identification]``: the record physics-based models are identified from."""

    signal: String = "outer"
    layout: String = "normal"
    refine: Boolean = True


class LayoutTable(_Table):
    """``[layouts.NAME]``: spans ``a``, ``b`` [m], or a hanger file."""

    hangers: Optional[String] = None
    a: Optional[Number(low=0, high=100, open_low=True)] = None
    b: Optional[Number(low=0, high=100, open_low=True)] = None


class SpringIdentification(_Table):
    """``[springs.NAME.identification]``."""

    signal: Optional[String] = None
    layout: Optional[String] = None


class SpringTable(_Table):
    """``[springs.NAME]``."""

    params: dict[str, String] = Field(default_factory=dict)
    identification: Optional[SpringIdentification] = None
    camber_radius: Optional[Number(low=0, high=1e6, open_low=True)] = None
    seat: Seat = "pinned"
    clamp_half_length: Number(low=0, high=10) = 0.0


class RunTable(_TableWithOptions):
    """``[[runs]]``: a group of runs, the product of its lists."""

    stage: String
    springs: Strings
    layouts: Strings = ("normal",)
    signals: Strings
    models: Strings
    parameters: dict[str, Any] = Field(default_factory=dict)
    factors: dict[str, Any] = Field(default_factory=dict)
    name: Optional[String] = None


class SensitivityTable(_TableWithOptions):
    """``[[sensitivity]]``."""

    stage: String
    spring: String
    model: String
    metric: String = "nrmse"
    parameters: Optional[Strings] = None
    layout: String = "normal"
    signal: String
    step: Number(low=0, high=0.5, open_low=True) = 0.01


class OptimiseTable(_TableWithOptions):
    """``[[optimise]]``."""

    stage: String
    model: String
    spring: String
    layouts: Strings = ("normal",)
    signals: Strings
    metric: String = "nrmse"
    parameters: Optional[Strings] = None
    method: Optimiser = "Nelder-Mead"
    max_evaluations: Number(low=1, high=100000, integer=True) = 200


class CampaignFile(_Table):
    """A whole campaign file."""

    campaign: CampaignHead
    identification: Identification = Field(default_factory=Identification)
    layouts: dict[str, LayoutTable] = Field(default_factory=dict)
    springs: dict[str, SpringTable] = Field(default_factory=dict)
    runs: list[RunTable] = Field(default_factory=list)
    sensitivity: list[SensitivityTable] = Field(default_factory=list)
    optimise: list[OptimiseTable] = Field(default_factory=list)


# -- from a pydantic error to a located message ---------------------------------------------------


def _table_at(path: tuple):
    """The schema class of the table at ``path`` (None when the path leaves the schema)."""
    cls = CampaignFile
    annotation = None
    for part in path:
        if annotation is None:
            field = cls.model_fields.get(part) if isinstance(part, str) else None
            if field is None:
                return None
            annotation = field.annotation
        else:  # an index into a list or a key into a dict
            annotation = typing.get_args(annotation)[-1]
        while typing.get_origin(annotation) is Union:
            annotation = next(a for a in typing.get_args(annotation) if a is not type(None))
        if isinstance(annotation, type) and issubclass(annotation, BaseModel):
            cls, annotation = annotation, None
    return cls if annotation is None else None


def known_keys(path: tuple) -> list[str]:
    """The keys the schema defines for the table at ``path``, sorted."""
    cls = _table_at(tuple(path))
    return sorted(cls.model_fields) if cls is not None else []


def unknown_key(path: tuple, known) -> SchemaProblem:
    """The problem of the unknown key at ``path`` in its table, which knows ``known``."""
    parent = path[:-1]
    return SchemaProblem(path, f"unknown key {path[-1]!r} in {format_path(parent) or 'the top level'} (known: {', '.join(sorted(known)) or 'none'})")


def _problem(error: dict) -> SchemaProblem:
    loc, kind, value = tuple(error["loc"]), error["type"], error.get("input")
    if kind == "campaign":
        return SchemaProblem(loc, error["ctx"]["message"])
    if kind == "missing":
        return SchemaProblem(loc[:-1], f"missing required key {loc[-1]!r}")
    if kind == "extra_forbidden":
        return unknown_key(loc, known_keys(loc[:-1]))
    if kind in ("model_type", "dict_type", "model_attributes_type"):
        return SchemaProblem(loc, f"must be a table, got {type(value).__name__}")
    if kind in ("list_type", "tuple_type"):
        return SchemaProblem(loc, f"must be an array of tables: [[{loc[-1]}]]")
    return SchemaProblem(loc, error["msg"])


def validate_document(data: dict) -> CampaignFile:
    """The campaign file ``data`` (as :mod:`tomllib` gives it) through the schema.

    Raises
    ------
    SchemaProblem
        The first value the schema refuses, with its key path.
    """
    try:
        return CampaignFile.model_validate(data)
    except ValidationError as e:
        raise _problem(e.errors(include_url=False)[0]) from None
