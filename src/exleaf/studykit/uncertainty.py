"""Study 08's face: the uncertainty campaigns run into the study's folder, its tables and figures.

The campaigns (``campaigns/uncertainty.toml``, ``campaigns/uncertainty_leafstack.toml`` and its
held-out window ``campaigns/uncertainty_leafstack_heldout.toml``) run through
:func:`exleaf.campaign.runner.run_campaign` on the local process pool into
``<study folder>/campaign_<name>`` (the names of
:data:`exleaf.experiments.uncertainty_study.CAMPAIGNS`): resumable (a rerun
skips the finished runs, as the ladder's campaign does under ``exleaf studies``) as long as the
code and data that compute a run are unchanged.  A run's identity is the hash of its inputs'
contents, not of the code, so :func:`code_stamp` hashes the source of every exleaf module the
stages import (function-level imports included) and every file of ``data/``; a folder
whose stamp differs loses its runs before the campaign runs again.

The page helpers turn the bands (SI units, :mod:`exleaf.experiments.uncertainty_study`) into
Markdown tables in the figures' units (:func:`exleaf.campaign.uncertainty_report.metric_scale`)
and redraw the reports' figures with the road axis labelled.
"""

from __future__ import annotations

import ast
import hashlib
import json
import shutil
import time
from pathlib import Path

import numpy as np
import pandas as pd

from ..campaign import uncertainty_leafstack_report as leafstack_report
from ..campaign import uncertainty_report as truck_report
from ..errors import ExleafError
from ..experiments.uncertainty_study import CAMPAIGNS
from ..io import atomic_write_text
from ..paths import campaigns_dir, data_dir, module_file

#: Stage modules whose import closure :func:`code_stamp` hashes.
STAGE_MODULES = ("exleaf.experiments.uncertainty", "exleaf.experiments.uncertainty_leafstack")
#: File in a campaign folder that holds the stamp of the code that made its runs.
STAMP = "code_stamp.json"


def _imports(name: str, path: Path) -> set[str]:
    """Names of the exleaf modules (and candidates) that module ``name`` imports anywhere."""
    package = name.split(".") if path.name == "__init__.py" else name.split(".")[:-1]
    found = set()
    for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
        if isinstance(node, ast.Import):
            found |= {a.name for a in node.names}
        elif isinstance(node, ast.ImportFrom):
            base = ".".join(package[: len(package) - node.level + 1] + ([node.module] if node.module else [])) if node.level else node.module or ""
            found |= {base} | {f"{base}.{a.name}" for a in node.names}
    return {m for m in found if m == "exleaf" or m.startswith("exleaf.")}


def import_closure(modules=STAGE_MODULES) -> dict[str, Path]:
    """``{module: file}`` of ``modules`` and every exleaf module they import, directly or not
    (each module's parent packages included)."""
    seen, todo = {}, list(modules)
    while todo:
        name = todo.pop()
        parents = [".".join(name.split(".")[:k]) for k in range(1, name.count(".") + 1)]
        for m in [name, *parents]:
            if m in seen:
                continue
            path = module_file(m)
            if path is None:
                continue
            seen[m] = path
            todo += sorted(_imports(m, path))
    return dict(sorted(seen.items()))


def code_stamp(modules=STAGE_MODULES) -> str:
    """SHA-256 over the source of :func:`import_closure` of ``modules`` and every file of ``data/``."""
    h = hashlib.sha256()
    for name, path in import_closure(modules).items():
        h.update(name.encode() + b"\0" + path.read_bytes() + b"\0")
    data = data_dir()
    for path in sorted(p for p in data.rglob("*") if p.is_file() and "__pycache__" not in p.parts):
        h.update(path.relative_to(data).as_posix().encode() + b"\0" + path.read_bytes() + b"\0")
    return h.hexdigest()


def clear_stale(folder: Path, stamp: str) -> bool:
    """Remove the runs of the campaign folder ``folder`` unless its stamp is ``stamp``; write the
    stamp.  True when runs were removed."""
    stamp_file = folder / STAMP
    old = json.loads(stamp_file.read_text()).get("sha256") if stamp_file.is_file() else None
    stale = old != stamp and (folder / "runs").is_dir()
    if stale:
        shutil.rmtree(folder / "runs")
        for name in ("journal.log", "sessions.jsonl"):
            (folder / name).unlink(missing_ok=True)
    folder.mkdir(parents=True, exist_ok=True)
    if old != stamp:
        atomic_write_text(stamp_file, json.dumps({"sha256": stamp, "of": "the exleaf modules the stages import and data/"}, indent=1) + "\n")
    return stale


def run_campaigns(folder, workers: int | None = None, rerun: bool = False, say=print) -> dict:
    """Run the campaigns into ``folder/campaign_<name>`` (resumable; ``rerun``: from scratch).

    Parameters
    ----------
    folder : Path
        The study's output folder.
    workers : int, optional
        Local pool's worker processes (default: the machine's cores, as for the ladder).
    rerun : bool
        Remove the earlier runs first.
    say : callable
        Progress lines.

    Returns
    -------
    dict
        Per campaign: ``folder``, ``runs``, ``executed`` (this time), ``wall_time_s``.

    Raises
    ------
    ExleafError
        A run failed (its ``runs.csv`` says why; the next call runs it again).
    """
    from ..campaign.runner import run_campaign

    stamp = code_stamp()
    done = {}
    for name, (toml, _, _) in CAMPAIGNS.items():
        target = Path(folder) / f"campaign_{name}"
        if rerun and (target / "runs").is_dir():
            shutil.rmtree(target / "runs")
        if clear_stale(target, stamp):
            say(f"{target.name}: code or data changed since its runs: running them again")
        t0 = time.perf_counter()
        result = run_campaign(campaigns_dir() / toml, folder=target, workers=workers, progress=False, retry_failed=True, scaling=[])
        wall = time.perf_counter() - t0
        say(f"{target.name}: {result['runs']} runs ({result['session']['runs']} run now), {wall:.1f} s")
        if result["failed"]:
            raise ExleafError(f"{result['failed']} runs of campaigns/{toml} failed: see {target / 'runs.csv'}")
        done[name] = {"folder": target, "runs": result["runs"], "executed": result["session"]["runs"], "wall_time_s": wall}
    return done


def campaign_durations() -> dict:
    """``{campaign: "10 s"}``: the road durations of each campaign file's run groups [s], with
    the window's start into the drive when it is not 0 (``"3 s from 10 s"``)."""
    import tomllib

    out = {}
    for name, (toml, _, _) in CAMPAIGNS.items():
        groups = tomllib.loads((campaigns_dir() / toml).read_text(encoding="utf-8")).get("runs", [])
        windows = sorted({(float(g["duration"]), float(g.get("start", 0.0))) for g in groups if "duration" in g})
        out[name] = " / ".join(f"{d:g} s" + (f" from {s:g} s" if s else "") for d, s in windows) or "the stage's default"
    return out


def figure(name: str, campaign_folder, bands: pd.DataFrame):
    """The report's figure of campaign ``name`` (``truck``, ``leafstack``), redrawn from the
    campaign folder's runs with the road axis labelled."""
    from ..campaign.store import ResultStore

    report = truck_report if name == "truck" else leafstack_report
    runs = report.stage_runs(ResultStore(campaign_folder).table())
    fig = truck_report.figure(bands, runs, report.REFERENCE)
    for ax in fig.axes:
        if ax.axison:
            ax.set_xlabel("ISO 8608 road class, speed [m/s]", fontsize=7)
    fig.tight_layout(rect=(0, 0.04, 1, 1))  # again, with the labels (the report's legend sits below)
    return fig


def metric_label(metric: str) -> str:
    """A metric's name on the page, with the unit of :func:`metric_scale`."""
    unit = truck_report.metric_scale(metric)[1]
    unit = "10⁻⁹" if unit == "1e-9" else unit
    parts = metric.split("_")[1:]
    if metric.startswith("del_") and len(parts) == 3 and parts[1] in ("left", "right"):  # the truck's hangers
        text = f"DEL {parts[0]}-{parts[1]} spring, {parts[2]} hanger, vertical"
    elif metric.startswith("del_") and parts[-1] == "vertical":  # the corner's hangers
        text = f"DEL {' '.join(parts[:-1])} hanger, vertical"
    elif metric.startswith("del_"):
        text = f"DEL {' '.join(parts)}"
    else:
        text = {
            "a_w": "a_w (seat, Wk-weighted rms)",
            "a_v": "a_v (vibration total value)",
            "peak_seat_force": "peak seat force",
        }.get(metric, metric.replace("stress_max_", "peak stress, main leaf, ").replace("damage_", "damage sum, ").replace("_", " "))
    return f"{text} [{unit}]"


def _range(f: float, lo, hi) -> str:
    return f"{f * lo:.4g} – {f * hi:.4g}"


def band_table(bands: pd.DataFrame, road: str, reference: str) -> pd.DataFrame:
    """One road's bands in the figures' units, shares in %."""
    rows = []
    for r in bands[bands["road"] == road].itertuples():
        f = truck_report.metric_scale(r.metric)[0]
        rows.append(
            {
                "metric": metric_label(r.metric),
                "median": f"{f * r.total_median:.4g}",
                "parameters 5–95 %": _range(f, r.parameters_p5, r.parameters_p95),
                "law choice 5–95 %": _range(f, r.laws_p5, r.laws_p95),
                "total 5–95 %": _range(f, r.total_p5, r.total_p95),
                "share parameters [%]": f"{100 * r.share_parameters:.0f}",
                "share law choice [%]": f"{100 * r.share_laws:.0f}",
                reference: f"{f * r.reference_value:.4g}",
                "inside the total band": "yes" if r.inside else "**no**",
            }
        )
    return pd.DataFrame(rows)


def coverage_matrix(bands: pd.DataFrame, relative: pd.DataFrame) -> pd.DataFrame:
    """Metric × road: whether the reference lies in the total band, with its deviation from the
    band's median [%]; the last column the share of roads inside per metric."""
    roads = list(dict.fromkeys(bands["road"]))
    rows = []
    for metric in dict.fromkeys(bands["metric"]):
        row = {"metric": metric_label(metric)}
        b = bands[bands["metric"] == metric].set_index("road")
        d = relative[relative["metric"] == metric].set_index("road")["deviation"]
        for road in roads:
            row[road] = f"{'in' if b.loc[road, 'inside'] else '**out**'} ({100 * d[road]:+.1f} %)"
        row["roads inside [%]"] = f"{100 * b['inside'].mean():.0f}"
        rows.append(row)
    return pd.DataFrame(rows)


def heldout_table(first: tuple, heldout: tuple) -> pd.DataFrame:
    """Per metric: the first window's and the held-out window's roads inside the total band, the
    reference's median absolute deviation from the band's median and the total band's median
    width (both in % of that median); ``first`` and ``heldout`` each ``(bands, relative)``, its
    band rows and their :func:`~exleaf.experiments.uncertainty_study.relative_to_median` rows."""
    windows = {"first": first, "held out": heldout}
    rows = []
    for metric in dict.fromkeys(first[0]["metric"]):
        row = {"metric": metric_label(metric)}
        for key, (bands, relative) in windows.items():
            b, r = bands[bands["metric"] == metric], relative[relative["metric"] == metric]
            row[f"inside, {key}"] = f"{int(b['inside'].sum())} of {len(b)}"
            row[f"deviation, {key} [%]"] = f"{100 * r['deviation'].abs().median():.1f}"
            row[f"width, {key} [%]"] = f"{100 * r['width_total'].median():.1f}"
        rows.append(row)
    return pd.DataFrame(rows)


def widths_table(widths: pd.DataFrame) -> pd.DataFrame:
    """Band widths (of the total band's median) and variance shares per metric, in %: median
    over the roads (and the largest for the total band)."""
    pct = lambda v: f"{100 * v:.1f}" if np.isfinite(v) else "–"  # noqa: E731
    return pd.DataFrame(
        {
            "metric": [metric_label(m) for m in widths["metric"]],
            "parameters width [%]": widths["width_parameters_median"].map(pct),
            "law choice width [%]": widths["width_laws_median"].map(pct),
            "total width [%]": widths["width_total_median"].map(pct),
            "total width, widest road [%]": widths["width_total_max"].map(pct),
            "share parameters [%]": widths["share_parameters_median"].map(lambda v: f"{100 * v:.0f}"),
            "share law choice [%]": widths["share_laws_median"].map(lambda v: f"{100 * v:.0f}"),
        }
    )


def verdict(what: str, cover: dict) -> str:
    """One verdict bullet: what lies inside the total band on how many roads × metrics, and the target met or missed."""
    outcome = "met" if cover["met"] else "**missed**"
    return (
        f"- {what} inside the total 5–95 % band on {cover['inside']} of {cover['cases']} roads × metrics "
        f"({100 * cover['share']:.0f} %; inside the parameter band alone: {100 * cover['share_parameters']:.0f} %) "
        f"→ target ≥ {100 * cover['target']:.0f} % {outcome}."
    )


__all__ = [
    "STAGE_MODULES",
    "band_table",
    "campaign_durations",
    "clear_stale",
    "code_stamp",
    "coverage_matrix",
    "figure",
    "heldout_table",
    "import_closure",
    "metric_label",
    "run_campaigns",
    "verdict",
    "widths_table",
]
