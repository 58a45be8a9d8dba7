"""The campaign file: TOML in, a validated :class:`Campaign` out, errors naming the line.

A campaign file (Python 3.11's :mod:`tomllib` reads it) has these tables; every key is
checked (the types and ranges by the schema of :mod:`exleaf.campaign.schema`, what depends on
several keys or on other files here), an unknown key or an impossible value stops the campaign
before any run, with ``FILE:LINE: key.path: message``.  Paths are relative to the campaign file.

``[campaign]``
    ``name`` (required; letters, digits, ``_``, ``-``), ``description``, ``records`` (folder
    of the records, default ``.``), ``pattern`` (record file name, default
    ``"{spring}_{layout}_{signal}.csv"``), ``trace_points`` (samples of each run's force
    history kept for the report's figures, default 200, 0 keeps none), ``scaling`` (worker
    counts at which to measure the throughput after the runs, e.g. ``[1, 2]``; default none)
    and ``scaling_sample`` (runs timed at each count, default 24).
``[identification]``
    Where physics-based models get their parameters when no parameter file is given:
    ``signal`` (default ``"outer"``), ``layout`` (default ``"normal"``), ``refine`` (least-squares
    refinement, default true).  The record is ``pattern`` with that signal and layout.
``[layouts.NAME]``
    Layouts beyond the rig's seven of ``data/layouts.json`` (``min``, ``pos1`` ... ``pos5``,
    ``normal``; the same as ``exleaf rig --layout``): ``a`` and ``b`` [m], or
    ``hangers`` = a hanger geometry file (``data/hangers/*.json``; the spring then runs with a
    continuous loaded length, :class:`exleaf.laws.epls_variable.EPLSVariable`).
``[springs.NAME]``
    Optional per spring: ``params`` (``{model = "file.json"}``: parameters instead of an
    identification), ``identification`` (``{signal, layout}`` overriding the global one), and
    for hanger layouts ``camber_radius`` [m], ``seat`` ("pinned"/"clamped"),
    ``clamp_half_length`` [m].
``[[runs]]``
    A group of runs, the Cartesian product of its lists: ``stage`` (required, a registered
    stage), ``springs``, ``layouts`` (default ``["normal"]``), ``signals``, ``models`` (EPLS
    formulation names, ``"linear"``, or model files; ``{spring}`` in a file name is replaced),
    ``parameters`` (``{name = value or [values]}``: absolute values at the identification
    layout), ``factors`` (``{name = [multipliers]}``), ``name`` (a label), and the stage's
    options (spring-only: ``engine`` "core"/"exudyn", ``solver`` "static"/"dynamic"; a list is a
    sweep).
``[[sensitivity]]``
    Local sensitivities of ``metric`` (default ``nrmse``) to the EPLS ``parameters`` (default
    all of the model's) by central differences with relative ``step`` (default 0.01), around
    one configuration: ``stage``, ``spring``, ``layout``, ``signal``, ``model`` and options.
``[[optimise]]``
    Identification by optimisation over a stage: ``stage``, ``spring``, ``layouts``,
    ``signals`` (all their records together), ``model``, ``metric``, ``parameters`` (fitted),
    ``method`` ("Nelder-Mead" or "Powell"), ``max_evaluations`` (default 200), and options.
"""

from __future__ import annotations

import math
import os
from dataclasses import dataclass, field
from pathlib import Path

try:
    import tomllib
except ModuleNotFoundError:  # Python 3.10: the same parser as a package
    import tomli as tomllib

from ..errors import ExleafError
from ..geometry.rig_layouts import load_layouts
from ..params import Layout
from .lines import KeyLines, format_path
from .schema import NAME, CampaignFile, SchemaProblem, checked, choice_of, choices_of, known_keys, unknown_key, validate_document
from .stages import get_stage
from .tasks import METRICS, MODEL_PARAMETERS, MODELS

PARAMETER_NAMES = sorted({n for names in MODEL_PARAMETERS.values() for n in names})


class CampaignError(ExleafError):
    """A mistake in a campaign file, located: ``FILE:LINE: key: message``."""


@dataclass(frozen=True)
class LayoutChoice:
    """A named layout: spans, and optionally the hanger file that gives them."""

    name: str
    layout: Layout
    hangers: Path | None = None


@dataclass(frozen=True)
class SpringChoice:
    """Per-spring settings (all optional)."""

    name: str
    params: dict = field(default_factory=dict)  # model -> Path
    identify_signal: str | None = None
    identify_layout: str | None = None
    camber_radius: float | None = None
    seat: str = "pinned"
    clamp_half_length: float = 0.0


@dataclass(frozen=True)
class RunGroup:
    """One ``[[runs]]`` table; ``where`` is its key path, for error messages."""

    where: tuple
    label: str
    stage: str
    options: dict  # option -> tuple of values
    springs: tuple
    layouts: tuple
    signals: tuple
    models: tuple
    parameters: dict  # name -> tuple of values
    factors: dict  # name -> tuple of values


@dataclass(frozen=True)
class SensitivitySpec:
    where: tuple
    stage: str
    options: dict  # option -> value
    spring: str
    layout: str
    signal: str
    model: str
    metric: str
    parameters: tuple
    step: float


@dataclass(frozen=True)
class OptimiseSpec:
    where: tuple
    stage: str
    options: dict
    spring: str
    layouts: tuple
    signals: tuple
    model: str
    metric: str
    parameters: tuple
    method: str
    max_evaluations: int


@dataclass(frozen=True)
class Campaign:
    """A validated campaign file (see the module docstring for the format)."""

    path: Path
    text: str
    name: str
    description: str
    records: Path
    pattern: str
    trace_points: int
    scaling: tuple
    scaling_sample: int
    identify_signal: str
    identify_layout: str
    refine: bool
    layouts: dict  # name -> LayoutChoice
    springs: dict  # name -> SpringChoice
    groups: tuple
    sensitivities: tuple
    optimisations: tuple
    lines: KeyLines = field(repr=False, compare=False, default=None)

    @property
    def folder(self) -> Path:
        return self.path.parent

    def error(self, path, message: str) -> CampaignError:
        """A :class:`CampaignError` for ``message`` at the key ``path``."""
        return located_error(self.path, self.lines, path, message)

    def spring(self, name: str) -> SpringChoice:
        return self.springs.get(name, SpringChoice(name))

    def record_path(self, spring: str, layout: str, signal: str) -> Path:
        return self.records / self.pattern.format(spring=spring, layout=layout, signal=signal)


def located_error(file, lines: KeyLines | None, path, message: str) -> CampaignError:
    line = lines.line(path) if lines is not None else None
    where = f"{file}:{line}" if line else str(file)
    key = format_path(path)
    return CampaignError(f"{where}: {key}: {message}" if key else f"{where}: {message}")


def check_parameter(name: str, value, factor: bool = False) -> str | None:
    """Why a parameter value is impossible, or None (checked where the campaign names it)."""
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
        return f"{name} must be a finite number, got {value!r}"
    if factor:
        return None if value > 0 else f"factor for {name} must be positive, got {value!r}"
    if name in ("k", "k_L", "k_UL") and value <= 0:
        return f"{name} must be a positive stiffness, got {value} N/m"
    if name == "c" and value < 0:
        return f"damping c must be non-negative, got {value} N*s/m"
    if name == "yield_fraction" and not 0 < value <= 1:
        return f"yield_fraction must lie in (0, 1], got {value}"
    return None


def _sweep(where: tuple, values: dict, factor: bool) -> dict:
    """``{name: (values...)}`` from a ``parameters``/``factors`` table, each value checked."""
    out = {}
    for name, raw in values.items():
        listed = raw if isinstance(raw, list) else [raw]
        if not listed:
            raise SchemaProblem(where + (name,), "is an empty list")
        if name not in PARAMETER_NAMES:
            raise SchemaProblem(where + (name,), f"unknown parameter {name!r}; known: {', '.join(PARAMETER_NAMES)}")
        for v in listed:
            problem = check_parameter(name, v, factor)
            if problem:
                raise SchemaProblem(where + (name,), problem)
        out[name] = tuple(float(v) for v in listed)
    if not factor:
        _check_order(where, out)
    return out


def _check_order(where: tuple, values: dict) -> None:
    """Absolute stiffnesses given together must satisfy k > k_L >= k_UL in every combination."""
    pairs = [
        ("k", "k_L", lambda a, b: a > b, "k > k_L"),
        ("k_L", "k_UL", lambda a, b: a >= b, "k_L >= k_UL"),
        ("k", "k_UL", lambda a, b: a > b, "k > k_UL"),
    ]
    for hi, lo, ok, text in pairs:
        if hi in values and lo in values:
            for a in values[hi]:
                for b in values[lo]:
                    if not ok(a, b):
                        raise SchemaProblem(where + (lo,), f"impossible combination: need {text}, got {hi}={a:g}, {lo}={b:g}")


def _stage_options(where: tuple, table, sweep: bool) -> tuple[str, dict]:
    """The stage a run table names and its options (``sweep``: each a tuple of values)."""
    try:
        stage = get_stage(table.stage)
    except ExleafError as e:
        raise SchemaProblem(where + ("stage",), str(e)) from None
    given = table.options
    for key in given:
        if key not in stage.options:
            raise unknown_key(where + (key,), known_keys(where) + list(stage.options))
    options = {}
    for opt, (allowed, default) in stage.options.items():
        if opt not in given:
            options[opt] = (default,) if sweep else default
        elif sweep and allowed:
            options[opt] = checked(choices_of(*allowed), given[opt], where + (opt,))
        elif sweep:
            v = given[opt]
            options[opt] = tuple(v) if isinstance(v, list) else (v,)
        else:
            options[opt] = checked(choice_of(*allowed), given[opt], where + (opt,)) if allowed else given[opt]
    return stage.name, options


def _model(where: tuple, value: str, folder: Path, springs) -> str:
    """A model name or a model file (checked to exist for every spring)."""
    if value in MODELS:
        return value
    if not (value.endswith(".json") or value.endswith(".npz")):
        raise SchemaProblem(where, f"unknown model {value!r}: give one of {', '.join(MODELS)} or a model file (.json, .npz)")
    for spring in springs:
        path = folder / value.format(spring=spring)
        if not path.is_file():
            raise SchemaProblem(where, f"model file not found: {path}")
    return value


def load_campaign(path) -> Campaign:
    """Read and validate a campaign file.

    Parameters
    ----------
    path : str or Path
        The TOML file.

    Returns
    -------
    Campaign

    Raises
    ------
    CampaignError
        Broken TOML, an unknown key, a missing or wrong value, an unknown stage, an impossible
        parameter: one line naming the file, the line and the key.  (Records and parameter
        files are checked by :func:`exleaf.campaign.expand.expand`, also before any run.)
    """
    path = Path(path)
    try:
        text = path.read_text()
    except FileNotFoundError:
        raise CampaignError(f"campaign file not found: {path}") from None
    except (OSError, UnicodeDecodeError) as e:
        raise CampaignError(f"cannot read campaign file {path}: {e}") from None
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as e:
        raise CampaignError(f"{path}: invalid TOML: {e}") from None
    lines = KeyLines(text)
    try:
        return _campaign(path, text, lines, validate_document(data))
    except SchemaProblem as problem:
        raise located_error(path, lines, problem.path, problem.message) from None


def _campaign(path: Path, text: str, lines: KeyLines, doc: CampaignFile) -> Campaign:
    """The :class:`Campaign` of a schema-valid file, after the checks that span keys and files."""
    folder = path.parent
    head = doc.campaign
    records = Path(os.path.normpath(folder / head.records))
    if not records.is_dir():
        raise SchemaProblem(("campaign", "records"), f"records folder not found: {records}")
    try:
        head.pattern.format(spring="s", layout="l", signal="g")
    except (KeyError, IndexError, ValueError) as e:
        raise SchemaProblem(("campaign", "pattern"), f"bad pattern {head.pattern!r}: use {{spring}}, {{layout}}, {{signal}} ({e})") from None
    layouts = _layouts(folder, doc.layouts)
    springs = _springs(folder, doc.springs)

    def layout_name(where, value):
        if value not in layouts:
            raise SchemaProblem(where, f"unknown layout {value!r}; known: {', '.join(layouts)}")
        return value

    for s in springs.values():
        if s.identify_layout is not None:
            layout_name(("springs", s.name, "identification", "layout"), s.identify_layout)
    ident = doc.identification
    layout_name(("identification", "layout"), ident.layout)

    groups = []
    for i, g in enumerate(doc.runs):
        where = ("runs", i)
        stage, options = _stage_options(where, g, sweep=True)
        g_layouts = tuple(layout_name(where + ("layouts",), v) for v in g.layouts)
        g_models = tuple(_model(where + ("models",), m, folder, g.springs) for m in g.models)
        parameters = _sweep(where + ("parameters",), g.parameters, factor=False)
        factors = _sweep(where + ("factors",), g.factors, factor=True)
        _check_applicable(where, g_models, parameters, factors)
        label = f"runs[{i}]" if g.name is None else g.name
        groups.append(RunGroup(where, label, stage, options, g.springs, g_layouts, g.signals, g_models, parameters, factors))

    model_names = tuple(MODEL_PARAMETERS)
    sensitivities = []
    for i, s in enumerate(doc.sensitivity):
        where = ("sensitivity", i)
        stage, options = _stage_options(where, s, sweep=False)
        model = checked(choice_of(*model_names), s.model, where + ("model",))
        metric = checked(choice_of(*METRICS), s.metric, where + ("metric",))
        names = _parameter_names(where, s.parameters, model)
        sensitivities.append(
            SensitivitySpec(
                where, stage, options, s.spring, layout_name(where + ("layout",), s.layout), s.signal, model, metric, names, float(s.step)
            )
        )

    optimisations = []
    for i, o in enumerate(doc.optimise):
        where = ("optimise", i)
        stage, options = _stage_options(where, o, sweep=False)
        model = checked(choice_of(*model_names), o.model, where + ("model",))
        optimisations.append(
            OptimiseSpec(
                where,
                stage,
                options,
                o.spring,
                tuple(layout_name(where + ("layouts",), v) for v in o.layouts),
                o.signals,
                model,
                checked(choice_of(*METRICS), o.metric, where + ("metric",)),
                _parameter_names(where, o.parameters, model),
                o.method,
                int(o.max_evaluations),
            )
        )
    if not groups and not sensitivities and not optimisations:
        raise CampaignError(f"{path}: the campaign has no [[runs]], [[sensitivity]] or [[optimise]] table")

    return Campaign(
        path=path,
        text=text,
        name=head.name,
        description=head.description,
        records=records,
        pattern=head.pattern,
        trace_points=int(head.trace_points),
        scaling=tuple(head.scaling),
        scaling_sample=int(head.scaling_sample),
        identify_signal=ident.signal,
        identify_layout=ident.layout,
        refine=ident.refine,
        layouts=layouts,
        springs=springs,
        groups=tuple(groups),
        sensitivities=tuple(sensitivities),
        optimisations=tuple(optimisations),
        lines=lines,
    )


def _layouts(folder: Path, tables: dict) -> dict:
    """The rig's layouts and the file's ``[layouts.NAME]``: name -> :class:`LayoutChoice`."""
    layouts = {n: LayoutChoice(n, lay) for n, lay in load_layouts().items()}
    for lname, lt in tables.items():
        where = ("layouts", lname)
        if lname in layouts:
            raise SchemaProblem(where, f"{lname!r} is a layout of data/layouts.json already; choose another name")
        if not NAME.match(lname):
            raise SchemaProblem(where, f"{lname!r} is not a valid name")
        if lt.hangers is not None:
            spans = [k for k in ("a", "b") if getattr(lt, k) is not None]
            if spans:
                raise unknown_key(where + (spans[0],), ["hangers"])
            from ..geometry.hanger_files import load_hangers

            hpath = folder / lt.hangers
            try:
                hangers = load_hangers(hpath)
            except ExleafError as e:
                raise SchemaProblem(where + ("hangers",), str(e)) from None
            layouts[lname] = LayoutChoice(lname, hangers.layout, hpath)
        else:
            for k in ("a", "b"):
                if getattr(lt, k) is None:
                    raise SchemaProblem(where, f"missing required key {k!r}")
            layouts[lname] = LayoutChoice(lname, Layout(lt.a, lt.b))
    return layouts


def _springs(folder: Path, tables: dict) -> dict:
    """The file's ``[springs.NAME]``: name -> :class:`SpringChoice` (parameter files checked)."""
    springs = {}
    for sname, st in tables.items():
        params = {}
        for model, file in st.params.items():
            where = ("springs", sname, "params", model)
            if model not in MODEL_PARAMETERS:
                raise SchemaProblem(where, f"unknown model {model!r}; known: {', '.join(MODEL_PARAMETERS)}")
            params[model] = folder / file
            _check_params_file(where, model, params[model])
        ident = st.identification
        springs[sname] = SpringChoice(
            sname,
            params,
            None if ident is None else ident.signal,
            None if ident is None else ident.layout,
            camber_radius=st.camber_radius,
            seat=st.seat,
            clamp_half_length=st.clamp_half_length,
        )
    return springs


def _parameter_names(where: tuple, given, model: str) -> tuple:
    """The EPLS parameters a sensitivity or optimisation names (default: all of ``model``'s)."""
    known = MODEL_PARAMETERS[model]
    return tuple(known) if given is None else checked(choices_of(*known), list(given), where + ("parameters",))


def _check_applicable(where: tuple, models, parameters, factors) -> None:
    """Every parameter of a group must belong to every physics model of the group."""
    for key, values in (("parameters", parameters), ("factors", factors)):
        for name in values:
            for m in models:
                if m not in MODEL_PARAMETERS:
                    raise SchemaProblem(where + (key, name), f"{name} needs a physics-based model; {m!r} is a model file")
                if name not in MODEL_PARAMETERS[m]:
                    raise SchemaProblem(where + (key, name), f"{name} does not apply to model {m!r} (has {', '.join(MODEL_PARAMETERS[m])})")


def _check_params_file(where: tuple, model: str, path: Path) -> None:
    from ..params import load_params

    try:
        params = load_params(path)
    except ExleafError as e:
        raise SchemaProblem(where, str(e)) from None
    if params.model != model:
        raise SchemaProblem(where, f"{path} holds a {params.model!r} model, not {model!r}")
