"""From a validated campaign to its runs: the Cartesian products, identification, sensitivity.

Every run is a plain dict ``spec`` (what the worker needs besides the input files) and gets
a content address: ``id = sha1(spec)``.  The spec holds the *contents* of the files it
reads (their SHA-256), not their paths, so

* a run is found again after a restart (same campaign, same files -> same id -> skipped),
* a changed record or parameter file makes new runs (the old results are not reused),
* two groups that ask for the same run share one execution.

Physics-based models without a parameter file need an ``identify`` run first (one per spring
and model); the runs that use its parameters name it in ``depends``.  Everything a run reads
is checked here, before any run starts: a missing record or model file, or a parameter that
is impossible for a parameter file's model, raises :class:`~exleaf.campaign.spec.CampaignError`
naming the campaign file's line.
"""

from __future__ import annotations

import hashlib
import itertools
import json
from dataclasses import dataclass, field
from pathlib import Path

from ..errors import ExleafError
from ..experiments.run_spec import physics_params
from ..params import MODELS, load_params
from .spec import Campaign
from .stages import get_stage


@dataclass
class Run:
    """One unit of work.

    Attributes
    ----------
    id : str
        Content address (16 hex digits of the SHA-1 of ``task`` and ``spec``).
    task : {"identify", "evaluate", "optimise"}
    spec : dict
        JSON-able description; everything that determines the result except file contents,
        which enter through their hashes.
    paths : dict
        Files the runner reads into the payload: ``record``, ``params``, ``model``, ``hangers``;
        for ``optimise`` a list ``cases`` of such dicts.
    depends : str or None
        Id of the identification run whose parameters this run uses.
    labels : list of str
        Campaign groups that asked for this run.
    where : tuple
        Key path of the campaign table it comes from.
    """

    id: str
    task: str
    spec: dict
    paths: dict
    depends: str | None = None
    labels: list = field(default_factory=list)
    where: tuple = ()


@dataclass
class Plan:
    """The expanded campaign: runs in execution order, sensitivity and optimisation index."""

    campaign: Campaign
    runs: list
    sensitivities: list
    optimisations: list

    def by_id(self) -> dict:
        return {r.id: r for r in self.runs}


def run_id(task: str, spec: dict) -> str:
    text = json.dumps({"task": task, "spec": spec}, sort_keys=True, separators=(",", ":"))
    return hashlib.sha1(text.encode()).hexdigest()[:16]


class _Expander:
    def __init__(self, campaign: Campaign):
        self.c = campaign
        self.runs: dict[str, Run] = {}
        self._sha: dict[Path, str] = {}

    # -- references to files ------------------------------------------------------------------
    def file_ref(self, path: Path) -> dict:
        path = Path(path)
        if path not in self._sha:
            self._sha[path] = hashlib.sha256(path.read_bytes()).hexdigest()
        return {"name": path.name, "sha256": self._sha[path]}

    def record(self, where, spring, layout, signal, why="") -> tuple[dict, Path]:
        path = self.c.record_path(spring, layout, signal)
        if not path.is_file():
            raise self.c.error(where, f"record not found: {path}{why}")
        return self.file_ref(path), path

    def layout_ref(self, name: str) -> dict:
        choice = self.c.layouts[name]
        return {"name": name, "a": choice.layout.a, "b": choice.layout.b}

    def hangers_ref(self, spring: str, layout: str):
        choice = self.c.layouts[layout]
        if choice.hangers is None:
            return None, None
        s = self.c.spring(spring)
        ref = dict(self.file_ref(choice.hangers), camber_radius=s.camber_radius, seat=s.seat, clamp_half_length=s.clamp_half_length)
        return ref, choice.hangers

    # -- runs ---------------------------------------------------------------------------------
    def add(self, task, spec, paths, depends=None, label="", where=()) -> Run:
        rid = run_id(task, spec)
        run = self.runs.get(rid)
        if run is None:
            run = self.runs[rid] = Run(rid, task, spec, paths, depends, [], where)
        if label and label not in run.labels:
            run.labels.append(label)
        return run

    def identification(self, spring: str, model: str, where) -> Run:
        s = self.c.spring(spring)
        signal = s.identify_signal or self.c.identify_signal
        layout = s.identify_layout or self.c.identify_layout
        if s.identify_signal:
            key = ("springs", spring, "identification", "signal")
        elif self.c.lines.line(("identification", "signal")):
            key = ("identification", "signal")
        else:
            key = where
        ref, path = self.record(key, spring, layout, signal, f" (identification record of spring {spring!r} for model {model!r})")
        spec = {
            "model": {"name": model, "kind": "physics"},
            "spring": spring,
            "signal": signal,
            "layout": self.layout_ref(layout),
            "record": ref,
            "refine": self.c.refine,
        }
        return self.add("identify", spec, {"record": path}, label="identification", where=key)

    def model(self, spring: str, model: str, where):
        """``(model ref, paths, identify run or None, base params dict or None)``."""
        s = self.c.spring(spring)
        if model in MODELS:
            if model in s.params:
                path = s.params[model]
                return ({"name": model, "kind": "physics", "params_file": self.file_ref(path)}, {"params": path}, None, load_params(path).to_dict())
            ident = self.identification(spring, model, where)
            return {"name": model, "kind": "physics", "identify": ident.id}, {}, ident, None
        path = self.c.folder / model.format(spring=spring)
        if path.suffix == ".json":
            try:
                kind = json.loads(path.read_text()).get("model")
            except (json.JSONDecodeError, AttributeError):
                raise self.c.error(where, f"model file {path} is not a JSON object with a 'model' key") from None
            if kind in MODELS:
                try:
                    base = load_params(path)
                except ExleafError as e:
                    raise self.c.error(where, str(e)) from None
                return ({"name": kind, "kind": "physics", "params_file": self.file_ref(path)}, {"params": path}, None, base.to_dict())
        return {"name": path.stem, "kind": "file", "file": self.file_ref(path)}, {"model": path}, None, None

    def evaluation_spec(self, stage, options, spring, layout, signal, model, parameters, factors, where):
        """``(spec, paths, depends)`` of one stage run, every input checked."""
        model_ref, paths, ident, base = self.model(spring, model, where + ("models",))
        record_ref, record_path = self.record(where + ("signals",), spring, layout, signal)
        hangers_ref, hangers_path = self.hangers_ref(spring, layout)
        if model_ref["kind"] == "file" and hangers_ref:
            raise self.c.error(
                where + ("layouts",), f"layout {layout!r} has a hanger geometry, which needs an EPLS model, not the model file {model!r}"
            )
        if hangers_ref and model_ref["name"] == "linear":
            raise self.c.error(where + ("layouts",), f"layout {layout!r} has a hanger geometry, which needs an EPLS model, not 'linear'")
        stage_obj = get_stage(stage)
        if stage_obj.normalise:
            options = stage_obj.normalise(dict(options))
        spec = {
            "stage": stage,
            "options": dict(sorted(options.items())),
            "spring": spring,
            "signal": signal,
            "layout": self.layout_ref(layout),
            "hangers": hangers_ref,
            "record": record_ref,
            "model": model_ref,
            "parameters": dict(sorted(parameters.items())),
            "factors": dict(sorted(factors.items())),
            "trace_points": self.c.trace_points,
        }
        if base is not None and (parameters or factors):
            try:
                physics_params({"inputs": {"params": base}, "parameters": parameters, "factors": factors, "layout": spec["layout"]})
            except ExleafError as e:
                key = "parameters" if parameters else "factors"
                raise self.c.error(where + (key,), f"impossible for {spring}/{model}: {e}") from None
        paths = dict(paths, record=record_path)
        if hangers_path:
            paths["hangers"] = hangers_path
        return spec, paths, (ident.id if ident else None)


def _combinations(values: dict):
    """Dicts over the Cartesian product of ``{name: (values...)}`` (names sorted)."""
    names = sorted(values)
    for combo in itertools.product(*(values[n] for n in names)):
        yield dict(zip(names, combo))


def expand(campaign: Campaign) -> Plan:
    """All runs of a campaign, in execution order (an identification before its first user).

    Raises
    ------
    CampaignError
        A record, parameter or model file is missing or unusable, or a parameter is impossible.
    """
    ex = _Expander(campaign)
    for g in campaign.groups:
        for options in _combinations(g.options):
            for spring, layout, signal, model in itertools.product(g.springs, g.layouts, g.signals, g.models):
                for parameters in _combinations(g.parameters):
                    for factors in _combinations(g.factors):
                        spec, paths, dep = ex.evaluation_spec(g.stage, options, spring, layout, signal, model, parameters, factors, g.where)
                        ex.add("evaluate", spec, paths, dep, g.label, g.where)

    sensitivities = []
    for i, s in enumerate(campaign.sensitivities):
        label = f"sensitivity[{i}]"

        def add(factors, s=s, label=label):
            spec, paths, dep = ex.evaluation_spec(s.stage, s.options, s.spring, s.layout, s.signal, s.model, {}, factors, s.where)
            return ex.add("evaluate", spec, paths, dep, label, s.where).id

        entry = {
            "label": label,
            "stage": s.stage,
            "spring": s.spring,
            "layout": s.layout,
            "signal": s.signal,
            "model": s.model,
            "options": s.options,
            "metric": s.metric,
            "step": s.step,
            "base": add({}),
            "parameters": {p: {"minus": add({p: 1.0 - s.step}), "plus": add({p: 1.0 + s.step})} for p in s.parameters},
        }
        sensitivities.append(entry)

    optimisations = []
    for i, o in enumerate(campaign.optimisations):
        label = f"optimise[{i}]"
        cases, case_paths, deps = [], [], set()
        for layout, signal in itertools.product(o.layouts, o.signals):
            spec, paths, dep = ex.evaluation_spec(o.stage, o.options, o.spring, layout, signal, o.model, {}, {}, o.where)
            spec.pop("trace_points")
            cases.append(spec)
            case_paths.append(paths)
            deps.add(dep)
        spec = {
            "stage": o.stage,
            "spring": o.spring,
            "model": cases[0]["model"],
            "metric": o.metric,
            "fit": list(o.parameters),
            "method": o.method,
            "max_evaluations": o.max_evaluations,
            "cases": cases,
        }
        paths = {"cases": case_paths}
        if "params" in case_paths[0]:
            paths["params"] = case_paths[0]["params"]
        run = ex.add("optimise", spec, paths, deps.pop(), label, o.where)
        optimisations.append({"label": label, "id": run.id})

    # identification runs first, then the rest in the order the campaign asked for them
    runs = list(ex.runs.values())
    runs.sort(key=lambda r: 0 if r.task == "identify" else 1)
    return Plan(campaign, runs, sensitivities, optimisations)


def describe(run: Run) -> dict:
    """The input columns of a run's table row."""
    s = run.spec
    row = {"run_id": run.id, "task": run.task, "group": ";".join(run.labels), "stage": s.get("stage", "identify" if run.task == "identify" else "")}
    cases = s.get("cases")
    first = cases[0] if cases else s
    for k, v in (first.get("options") or {}).items():
        row[k] = v
    row["spring"] = s["spring"]
    if cases:
        layouts = list(dict.fromkeys(c["layout"]["name"] for c in cases))
        row["layout"] = "+".join(layouts)
        row["signal"] = "+".join(dict.fromkeys(c["signal"] for c in cases))
        row["record"] = "+".join(c["record"]["name"] for c in cases)
    else:
        row["layout"] = s["layout"]["name"]
        row["a"], row["b"] = s["layout"]["a"], s["layout"]["b"]
        row["signal"] = s["signal"]
        row["record"] = s["record"]["name"]
    row["hangers"] = (first.get("hangers") or {}).get("name")
    row["model"] = s["model"]["name"]
    row["model_source"] = "identified" if s["model"].get("identify") or run.task == "identify" else "file"
    row["parameters"] = json.dumps(s.get("parameters") or {}, sort_keys=True) if s.get("parameters") else ""
    row["factors"] = json.dumps(s.get("factors") or {}, sort_keys=True) if s.get("factors") else ""
    if run.task == "optimise":
        row["parameters"] = "fit " + ",".join(s["fit"])
        row["metric"] = s["metric"]
    return row
