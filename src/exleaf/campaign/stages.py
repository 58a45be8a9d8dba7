"""The stage registry: every rung of the validation ladder as a campaign stage.

A *stage* is a named function ``run(spec) -> dict``: one run of a campaign on one rung (the
spring alone on its rig, at other layouts, on curved hangers, in the simplified suspension,
in the vehicle, as a neural network).  ``spec`` is the plain, picklable dict built by
:mod:`exleaf.campaign.expand` and completed by the runner with its inputs; the function
returns the dict of :func:`exleaf.experiments.stage_result`.

The ladder's stages are the ``stage`` functions of :mod:`exleaf.experiments`, registered here
by module path: the module is imported when a run of the stage executes (on the worker), so
the campaign package imports no experiment.  :func:`register_stage` adds others (a test's
probe stage, a user's own rung); the campaign validator refuses stage names that are not
registered, before any run starts.
"""

from __future__ import annotations

import importlib
from dataclasses import dataclass, field
from typing import Callable

from ..errors import ExleafError


@dataclass(frozen=True)
class Stage:
    """A rung of the validation ladder as the campaign sees it.

    Attributes
    ----------
    name : str
        Name used in campaign files (``stage = "spring-only"``).
    run : callable
        ``run(spec) -> dict`` (see the module docstring).
    options : dict
        Option name -> ``(allowed values, default)``; a campaign may give one value or a list
        (a sweep).  ``allowed`` None accepts any value.
    description : str
    normalise : callable, optional
        ``options -> options``: drops options that do not matter for a combination (so two
        equal runs get one id).
    """

    name: str
    run: Callable[[dict], dict]
    options: dict = field(default_factory=dict)
    description: str = ""
    normalise: Callable[[dict], dict] | None = None


@dataclass(frozen=True)
class ImportedStage:
    """``run(spec)`` of a function named by its path ``"package.module:function"``, imported
    on the first call (so registering a stage imports nothing)."""

    path: str

    def __call__(self, spec: dict) -> dict:
        module, _, function = self.path.partition(":")
        try:
            found = importlib.import_module(module)
        except ModuleNotFoundError as e:
            if e.name != module:
                raise
            raise ExleafError(f"stage function {self.path} is not available: no module {module}") from None
        return getattr(found, function)(spec)


#: name -> Stage, in registration order (the ladder's order)
STAGES: dict[str, Stage] = {}


def register_stage(stage: Stage) -> Stage:
    """Add ``stage`` to :data:`STAGES` (a later registration under the same name replaces it)."""
    STAGES[stage.name] = stage
    return stage


def get_stage(name: str) -> Stage:
    """The registered stage ``name``; :class:`ExleafError` naming the known ones otherwise."""
    if name in STAGES:
        return STAGES[name]
    raise ExleafError(f"unknown stage {name!r}; known: {', '.join(STAGES)}")


def _drop_solver_of_core(options: dict) -> dict:
    return dict(options, solver=None) if options["engine"] == "core" else options


def _uncertainty_options(options: dict) -> dict:
    # a law's nominal run has no draw; a draw's law is the drawn one (EPLS, fixed loaded length);
    # the covariance is a draw's alone, and the white one ("fit") keeps the ids it had before it
    out = dict(options, draw=-1) if options["source"] == "law" else dict(options, law="epls")
    if out["source"] != "parameters" or out.get("covariance") == "fit":
        out.pop("covariance", None)
    return out


def _corner_options(options: dict) -> dict:
    # as the truck's; the leaf stack's run has neither law nor draw nor seed nor NRMSE limit nor
    # covariance; the window from the drive's start keeps the ids it had before it had a start
    start, duration = options.get("start", 0.0), options.get("duration")
    numbers = all(isinstance(v, (int, float)) and not isinstance(v, bool) for v in (start, duration))
    if not (numbers and 0 <= start and 0 < duration and start + duration <= _DRIVE):
        raise ExleafError(f"start and duration must give a window within the {_DRIVE:g} s drive, got start {start!r}, duration {duration!r} s")
    if options.get("start") in (0, 0.0):
        options = {k: v for k, v in options.items() if k != "start"}
    if options["source"] == "leafstack":
        options = {k: v for k, v in options.items() if k != "covariance"}
        return dict(options, law="epls", draw=-1, seed=0, max_nrmse=0.0)
    return _uncertainty_options(options)


#: roads of the uncertainty stage (the random roads of the vehicle rung)
_UNCERTAINTY_ROADS = tuple(f"ISO-{c} {v} m/s" for c in "ABC" for v in (10, 20))
#: ... the length of their drives [s] (exleaf.experiments.uncertainty_leafstack.DRIVE)
_DRIVE = 20.0
#: ... and its laws (both uncertainty stages)
_UNCERTAINTY_LAWS = ("epls", "epls_variable", "masing", "fancher")
#: ... and the sources of the draws' covariance (exleaf.fit.covariance.COVARIANCE_KINDS)
_UNCERTAINTY_COVARIANCES = ("fit", "hac", "records")

for _stage in (
    Stage(
        "spring-only",
        ImportedStage("exleaf.experiments.spring_only:stage"),
        options={"engine": (("core", "exudyn"), "core"), "solver": (("static", "dynamic"), "static")},
        description="the spring alone on the test rig (seed Chapter 2): record displacement in, force out",
        normalise=_drop_solver_of_core,
    ),
    Stage(
        "layouts",
        ImportedStage("exleaf.experiments.layouts:stage"),
        options={"layout_law": (("eq3.8", "effective-length", "clamped-stack"), "eq3.8")},
        description="parameters identified at one layout carried to the run's layout by a layout law "
        "(seed §4: Eq. 3.8, effective length, clamped stack)",
    ),
    Stage(
        "hanger",
        ImportedStage("exleaf.experiments.hanger:stage"),
        options={"radius_mm": (("50", "100", "200"), "100")},
        description="curved hangers: EPLS with a fixed and a continuously changing loaded length against the leaf-stack rig (seed §4.3)",
    ),
    Stage(
        "suspension",
        ImportedStage("exleaf.experiments.suspension:stage"),
        description="the simplified suspension (spring, hangers, axle, chassis) against the leaf-stack suspension",
    ),
    Stage(
        "vehicle", ImportedStage("exleaf.experiments.vehicle:stage"), description="the vehicle on a road: ride and the cost of each connector kind"
    ),
    Stage(
        "networks",
        ImportedStage("exleaf.experiments.networks:stage"),
        description="neural-network springs (seed §5) trained and validated on the rig's records",
    ),
    Stage(
        "uncertainty",
        ImportedStage("exleaf.experiments.uncertainty:stage"),
        options={
            "source": (("parameters", "law"), "parameters"),
            "law": (_UNCERTAINTY_LAWS, "epls"),
            "draw": (None, 0),
            "road": (_UNCERTAINTY_ROADS, "ISO-B 20 m/s"),
            "duration": (None, 10.0),
            "seed": (None, 2027),
            "max_nrmse": (None, 0.05),
            "covariance": (_UNCERTAINTY_COVARIANCES, "fit"),
        },
        description="the truck's ride and damage for one parameter draw of both springs (from their fit "
        "covariance) or one law's nominal parameters, on one road",
        normalise=_uncertainty_options,
    ),
    Stage(
        "uncertainty-leafstack",
        ImportedStage("exleaf.experiments.uncertainty_leafstack:stage"),
        options={
            "source": (("parameters", "law", "leafstack"), "parameters"),
            "law": (_UNCERTAINTY_LAWS, "epls"),
            "draw": (None, 0),
            "road": (_UNCERTAINTY_ROADS, "ISO-B 20 m/s"),
            "duration": (None, 3.0),
            "start": (None, 0.0),
            "seed": (None, 2027),
            "max_nrmse": (None, 0.05),
            "covariance": (_UNCERTAINTY_COVARIANCES, "fit"),
        },
        description="one corner of the truck (its rear spring under the corner's sprung mass) on one road: "
        "a parameter draw, a law's nominal parameters or the leaf stack itself, the truth of the bands",
        normalise=_corner_options,
    ),
):
    register_stage(_stage)
