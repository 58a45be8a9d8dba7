"""The campaign report: one self-contained HTML file and a Markdown summary.

``report.html`` needs nothing beside it: figures are embedded PNGs (base64), tables are HTML
with a few lines of inline JavaScript that sort a table by the clicked column (numbers as
numbers).  ``summary.md`` has the counts, the throughput (runs per minute of each session and,
when measured, at 1, 2, ... workers), the mean metrics per model, the best model per case, the
sensitivities, the optimisations and the failures.  Figures are also written to
``figures/*.png``.  Everything is built from the results folder alone
(:class:`~exleaf.campaign.store.ResultStore`), so ``exleaf campaign report DIR`` can rebuild it
at any time, also for an unfinished campaign.
"""

from __future__ import annotations

import base64
import html
import io
import math
import shutil
import subprocess
import tempfile
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pandas as pd  # noqa: E402

from ..errors import ExleafError  # noqa: E402
from ..io import atomic_write_bytes, atomic_write_text  # noqa: E402
from .analysis import sensitivity_table  # noqa: E402
from .store import ResultStore  # noqa: E402
from .tasks import METRICS  # noqa: E402

_SORT_JS = """
document.querySelectorAll('table.sortable').forEach(function (table) {
  table.querySelectorAll('th').forEach(function (th, col) {
    th.addEventListener('click', function () {
      var body = table.tBodies[0], rows = Array.from(body.rows);
      var dir = th.dataset.dir === 'asc' ? -1 : 1; th.dataset.dir = dir === 1 ? 'asc' : 'desc';
      rows.sort(function (a, b) {
        var x = a.cells[col].dataset.v !== undefined ? a.cells[col].dataset.v : a.cells[col].textContent;
        var y = b.cells[col].dataset.v !== undefined ? b.cells[col].dataset.v : b.cells[col].textContent;
        var nx = parseFloat(x), ny = parseFloat(y);
        if (!isNaN(nx) && !isNaN(ny)) return dir * (nx - ny);
        if (!isNaN(nx)) return -dir; if (!isNaN(ny)) return dir;
        return dir * x.localeCompare(y);
      });
      rows.forEach(function (r) { body.appendChild(r); });
    });
  });
});
"""

_CSS = """
body { font-family: sans-serif; margin: 2em auto; padding: 0 1em; max-width: 1400px; }
table { border-collapse: collapse; font-size: 12px; }
th, td { border: 1px solid #ccc; padding: 2px 6px; text-align: right; }
th { background: #eee; cursor: pointer; position: sticky; top: 0; white-space: nowrap; }
td.t { text-align: left; white-space: nowrap; }
td.long { white-space: normal; min-width: 16em; max-width: 32em; overflow-wrap: break-word; }
tr.failed td { background: #fdd; }
img { max-width: 100%; height: auto; border: 1px solid #ddd; margin: 0.5em 0; }
.wide { overflow: auto; max-width: 100%; max-height: 40em; margin-bottom: 1.5em; border: 1px solid #eee; }
pre { overflow-x: auto; white-space: pre-wrap; }
p.note { color: #444; font-size: 13px; }
"""

#: Dimensionless error columns (fractions of the force range or of the energy): shown in %
#: in every table, as the figures show them.
PERCENT_COLUMNS = (*METRICS, "fit_nrmse")


def in_percent(df: pd.DataFrame) -> pd.DataFrame:
    """``df`` with its error columns (:data:`PERCENT_COLUMNS`, also as ``mean <name>``) times 100
    and named ``<name> [%]``: one unit for the NRMSE in tables and figures."""
    if df is None or df.empty:
        return df
    renamed = {}
    for c in df.columns:
        base = c[5:] if isinstance(c, str) and c.startswith("mean ") else c
        if base in PERCENT_COLUMNS and pd.api.types.is_numeric_dtype(df[c]):
            renamed[c] = f"{c} [%]"
    out = df.copy()
    for c in renamed:
        out[c] = 100 * out[c]
    return out.rename(columns=renamed)


def _fmt(v) -> str:
    if v is None or (isinstance(v, float) and math.isnan(v)):
        return ""
    if isinstance(v, (bool, np.bool_)):
        return str(bool(v))
    if isinstance(v, (int, np.integer)):
        return str(int(v))
    if isinstance(v, (float, np.floating)):
        return f"{float(v):.4g}"
    return str(v)


def _html_table(df: pd.DataFrame, failed_col: str | None = "status") -> str:
    df = in_percent(df)
    head = "".join(f"<th>{html.escape(str(c))}</th>" for c in df.columns)
    body = []
    for _, row in df.iterrows():
        cls = ' class="failed"' if failed_col in df.columns and row.get(failed_col) == "failed" else ""
        cells = []
        for v in row:
            text = html.escape(_fmt(v))
            numeric = isinstance(v, (int, float, np.integer, np.floating)) and not isinstance(v, bool)
            kind = "t long" if len(text) > 40 else "t"  # long text (errors, parameters) wraps at its spaces
            cells.append(f'<td data-v="{text}">{text}</td>' if numeric else f'<td class="{kind}">{text}</td>')
        body.append(f"<tr{cls}>{''.join(cells)}</tr>")
    return f'<div class="wide"><table class="sortable"><thead><tr>{head}</tr></thead><tbody>{"".join(body)}</tbody></table></div>'


def _md_table(df: pd.DataFrame) -> str:
    df = in_percent(df)
    if df.empty:
        return "(none)\n"
    lines = ["| " + " | ".join(str(c) for c in df.columns) + " |", "|" + "---|" * len(df.columns)]
    for _, row in df.iterrows():
        lines.append("| " + " | ".join(_fmt(v).replace("|", "/") for v in row) + " |")
    return "\n".join(lines) + "\n"


# -- figures ---------------------------------------------------------------------------------


def _fig_accuracy(ev: pd.DataFrame):
    springs = list(dict.fromkeys(ev["spring"]))
    fig, axes = plt.subplots(1, len(springs), figsize=(5.5 * len(springs), 3.9), squeeze=False, layout="constrained")
    models = list(dict.fromkeys(ev["model"]))
    for ax, spring in zip(axes[0], springs):
        sub = ev[ev["spring"] == spring]
        signals = list(dict.fromkeys(sub["signal"]))
        width = 0.8 / max(1, len(models))
        for j, model in enumerate(models):
            vals = [100 * sub[(sub["signal"] == s) & (sub["model"] == model)]["nrmse"].mean() for s in signals]
            ax.bar(np.arange(len(signals)) + j * width, vals, width, label=model)
        ax.set_xticks(np.arange(len(signals)) + 0.4 - width / 2, signals)
        ax.set_xlabel("signal")
        ax.set_ylabel("NRMSE [% of force range]")
        ax.set_title(spring)
        ax.grid(True, axis="y", alpha=0.3)
    # the title sits above the panels and the legend below them: on the right, a long legend
    # narrowed the panels and covered the end of the title
    fig.suptitle("NRMSE per model and signal\n(mean over engines, layouts and parameters)", fontsize=10)
    fig.legend(*axes[0][0].get_legend_handles_labels(), loc="outside lower center", fontsize=8, ncol=min(4, len(models)))
    return fig


def _fig_cost(ev: pd.DataFrame):
    fig, ax = plt.subplots(figsize=(6, 4))
    keys = [k for k in ("model", "stage", "engine") if k in ev.columns]
    for key, sub in ev.groupby(keys, dropna=False):
        named = dict(zip(keys, key if isinstance(key, tuple) else (key,)))
        where = named.get("engine") if isinstance(named.get("engine"), str) else named.get("stage")
        label = " / ".join(str(k) for k in (named["model"], where) if isinstance(k, str))
        ax.scatter(1e3 * sub["cost_s"], 100 * sub["nrmse"], label=label, s=14, alpha=0.8)
    ax.set_xscale("log")
    ax.set_xlabel("cost per run [ms] (simulation only)")
    ax.set_ylabel("NRMSE [% of force range]")
    ax.set_title("accuracy against computing cost")
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=8, loc="upper left", bbox_to_anchor=(1.01, 1.0), borderaxespad=0.0)
    return fig


def _fig_layouts(ev: pd.DataFrame):
    fig, ax = plt.subplots(figsize=(6, 4))
    for (spring, model), sub in ev.groupby(["spring", "model"]):
        g = sub.groupby(sub["a"] + sub["b"])["nrmse"].mean()
        ax.plot(1e3 * g.index.to_numpy(), 100 * g.to_numpy(), "o-", label=f"{spring} {model}")
    ax.set_xlabel("loaded length L = a + b [mm]")
    ax.set_ylabel("NRMSE [% of force range]")
    ax.set_title("accuracy across hanger layouts")
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=8, loc="upper left", bbox_to_anchor=(1.01, 1.0), borderaxespad=0.0)
    return fig


def _fig_loops(store: ResultStore, ev: pd.DataFrame):
    worst = ev.sort_values("nrmse", ascending=False).drop_duplicates("model").head(6)
    picks = [(r, store.result(r["run_id"])) for _, r in worst.iterrows()]
    picks = [(r, res) for r, res in picks if res and res.get("trace")]
    if not picks:
        return None
    n = len(picks)
    cols = min(3, n)
    fig, axes = plt.subplots((n + cols - 1) // cols, cols, figsize=(4.6 * cols, 3.6 * ((n + cols - 1) // cols)), squeeze=False)
    for ax in axes.flat[n:]:
        ax.set_visible(False)
    for ax, (row, res) in zip(axes.flat, picks):
        tr = res["trace"]
        ax.plot(1e3 * np.asarray(tr["displacement"]), 1e-3 * np.asarray(tr["force"]), "k-", lw=1, label="reference record")
        ax.plot(1e3 * np.asarray(tr["displacement"]), 1e-3 * np.asarray(tr["predicted"]), "C3--", lw=1, label="model")
        ax.set_title(f"{row['model']}: {row['spring']} {row['layout']} {row['signal']}\nworst NRMSE {100 * row['nrmse']:.1f} %", fontsize=9)
        ax.set_xlabel("displacement [mm]")
        ax.set_ylabel("force [kN]")
        ax.grid(True, alpha=0.3)
        ax.legend(fontsize=7)
    fig.tight_layout()
    return fig


def _fig_sensitivity(sens: pd.DataFrame):
    studies = list(dict.fromkeys(sens["study"]))
    fig, axes = plt.subplots(1, len(studies), figsize=(5 * len(studies), 3.6), squeeze=False)
    for ax, study in zip(axes[0], studies):
        sub = sens[sens["study"] == study]
        ax.bar(sub["parameter"], sub["d_metric_d_ln_p"], color="C0", label="central difference")
        ax.plot(sub["parameter"], sub["forward"], "v", color="C1", label="forward")
        ax.plot(sub["parameter"], sub["backward"], "^", color="C2", label="backward")
        first = sub.iloc[0]
        ax.set_ylabel(f"d {first['metric']} / d ln p [-]")
        ax.set_xlabel("EPLS parameter p")
        ax.set_title(f"{study}: {first['spring']} {first['model']} {first['signal']}", fontsize=9)
        ax.axhline(0, color="k", lw=0.5)
        ax.grid(True, axis="y", alpha=0.3)
        ax.legend(fontsize=7)
    return fig


def _fig_throughput(data: dict):
    rows = data.get("rows") or []
    if not rows:
        return None
    fig, ax = plt.subplots(figsize=(5, 3.6))
    w = np.array([r["workers"] for r in rows], dtype=float)
    rpm = np.array([r["runs_per_minute"] for r in rows])
    ax.plot(w, rpm, "o-", label="measured")
    ax.plot(w, rpm[0] * w / w[0], "k:", label="ideal (linear)")
    ax.set_xlabel("workers")
    ax.set_ylabel("throughput [runs/min]")
    ax.set_title(f"scaling on {data.get('sample')} runs ({data.get('cpu_count')} cores)")
    ax.set_xticks(w)
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=8)
    return fig


def _save(fig, folder: Path, name: str) -> bytes:
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=100, bbox_inches="tight")
    plt.close(fig)
    png = buf.getvalue()
    folder.mkdir(exist_ok=True)
    atomic_write_bytes(folder / name, png)
    return png


# -- tables ----------------------------------------------------------------------------------


def _by_model(ev: pd.DataFrame) -> pd.DataFrame:
    keys = [k for k in ("stage", "engine", "solver", "model") if k in ev.columns]
    g = ev.groupby(keys, dropna=False)
    out = g[[m for m in METRICS if m in ev.columns]].mean()
    out.columns = [f"mean {c}" for c in out.columns]
    out["runs"] = g.size()
    out["mean cost [ms]"] = 1e3 * g["cost_s"].mean()
    return out.reset_index()


def _best(ev: pd.DataFrame) -> pd.DataFrame:
    """Per case, the run of lowest NRMSE (cases of a stage without an NRMSE are left out)."""
    ev = ev.dropna(subset=["nrmse"])
    keys = [k for k in ("stage", "spring", "layout", "signal") if k in ev.columns]
    idx = ev.groupby(keys, dropna=False)["nrmse"].idxmin()
    cols = keys + [c for c in ("model", "engine", "parameters", "factors", "nrmse", "peak_error") if c in ev.columns]
    return ev.loc[idx, cols].reset_index(drop=True)


def _sessions_table(sessions: list) -> pd.DataFrame:
    return pd.DataFrame(
        [{k: s.get(k) for k in ("session", "executor", "workers", "runs", "ok", "failed", "skipped", "wall_s", "runs_per_minute")} for s in sessions]
    )


def write_report(folder) -> list[Path]:
    """Write ``report.html``, ``summary.md`` and ``figures/*.png`` for a results folder."""
    store = ResultStore(folder)
    manifest = store.manifest()
    table = store.table()
    folder = Path(folder)
    figures_dir = folder / "figures"
    ok = table[table["status"] == "ok"]
    ev = ok[ok["task"] == "evaluate"].copy() if "task" in ok.columns else ok.iloc[0:0]
    sens = sensitivity_table(store)
    throughput = store.read_json("throughput.json") or {}
    sessions = store.sessions()

    figures = []
    if not ev.empty and "nrmse" in ev.columns and ev["nrmse"].notna().any():
        figures.append(("accuracy.png", "Accuracy per model and signal", _fig_accuracy(ev)))
        if ev["cost_s"].notna().any():
            figures.append(("cost.png", "Accuracy against cost", _fig_cost(ev)))
        if "a" in ev.columns and (ev["a"] + ev["b"]).nunique() > 1:
            figures.append(("layouts.png", "Accuracy across layouts", _fig_layouts(ev)))
        loops = _fig_loops(store, ev)
        if loops is not None:
            figures.append(("loops.png", "Worst run of each model: reference record and model loops", loops))
    if sens is not None and not sens.empty:
        figures.append(("sensitivity.png", "Local sensitivities", _fig_sensitivity(sens)))
    tp = _fig_throughput(throughput)
    if tp is not None:
        figures.append(("throughput.png", "Throughput against workers", tp))
    from .uncertainty_leafstack_report import leafstack_markdown, leafstack_outputs
    from .uncertainty_report import uncertainty_markdown, uncertainty_outputs

    truck_files, truck_figures = uncertainty_outputs(folder, table)
    stack_files, stack_figures = leafstack_outputs(folder, table)
    figures += truck_figures + stack_figures
    extra_files = truck_files + stack_files
    images = [(name, title, _save(fig, figures_dir, name)) for name, title, fig in figures]

    counts = table["status"].value_counts().to_dict()
    n_ok, n_failed, n_pending = (int(counts.get(k, 0)) for k in ("ok", "failed", "pending"))
    by_model = _by_model(ev) if not ev.empty else pd.DataFrame()
    best = _best(ev) if not ev.empty and ev["nrmse"].notna().any() else pd.DataFrame()
    opt = table[table["task"] == "optimise"]
    opt_cols = [
        c
        for c in (
            "group",
            "spring",
            "model",
            "layout",
            "signal",
            "metric",
            "status",
            "objective_initial",
            "objective_final",
            "evaluations",
            "converged",
            "k",
            "k_L",
            "k_UL",
            "yield_fraction",
            "cost_s",
        )
        if c in opt.columns
    ]
    fails = table[table["status"] == "failed"]
    fail_cols = [c for c in ("run_id", "task", "spring", "layout", "signal", "model", "error") if c in fails.columns]
    tp_rows = pd.DataFrame(throughput.get("rows") or [])

    md = [f"# Campaign {manifest['campaign']}", ""]
    if manifest.get("description"):
        md += [manifest["description"], ""]
    md += [
        f"Runs: {len(table)} ({n_ok} ok, {n_failed} failed, {n_pending} pending). "
        "Table: `runs.csv`" + (" and `runs.parquet`" if (folder / "runs.parquet").is_file() else "") + "; report: `report.html`.",
        "",
        "## Throughput",
        "",
        "Sessions (each `exleaf campaign run`):",
        "",
        _md_table(_sessions_table(sessions)),
    ]
    if not tp_rows.empty:
        md += [
            "Scaling (" + throughput.get("method", "") + f"; {throughput.get('executor', '')}, "
            f"{throughput.get('cpu_count')} cores on this machine, 1-minute load average "
            f"{throughput.get('load_average_before', float('nan')):.1f} before the measurement: other "
            "work on the machine lowers the speedup; `busy_s` is the runs' own wall times summed, which "
            "grows with the workers when they compete for cores):",
            "",
            _md_table(tp_rows),
        ]
        if len(tp_rows) > 1:
            first, last = tp_rows.iloc[0], tp_rows.iloc[-1]
            md += [
                f"Runs per minute: {first['runs_per_minute']:.4g} on {int(first['workers'])} worker(s), "
                f"{last['runs_per_minute']:.4g} on {int(last['workers'])}: speedup "
                f"{last['speedup']:.2f}.",
                "",
            ]
    elif throughput.get("note"):
        md += [f"Scaling: {throughput['note']}.", ""]
    md += ["## Mean metrics per model", "", _md_table(by_model), "## Best model per case (lowest NRMSE)", "", _md_table(best)]
    if sens is not None:
        md += [
            "## Local sensitivities",
            "",
            _md_table(sens[["study", "spring", "model", "signal", "metric", "parameter", "base_value", "d_metric_d_ln_p", "elasticity"]]),
        ]
    if not opt.empty:
        md += ["## Identification by optimisation", "", _md_table(opt[opt_cols])]
    md += ["## Failures", "", _md_table(fails[fail_cols].head(50))]
    if len(fails) > 50:
        md += [f"... and {len(fails) - 50} more (see runs.csv).", ""]
    md += uncertainty_markdown(store.read_json("uncertainty_coverage.json") or {} if truck_files else {})
    md += leafstack_markdown(store.read_json("uncertainty_leafstack_coverage.json") or {} if stack_files else {})
    md += ["Figures: " + ", ".join(f"`figures/{n}`" for n, _, _ in images), ""] if images else []
    atomic_write_text(folder / "summary.md", "\n".join(md))

    parts = [
        f"<h1>Campaign {html.escape(manifest['campaign'])}</h1>",
        f"<p>{html.escape(manifest.get('description', ''))}</p>",
        f"<p>Runs: {len(table)} ({n_ok} ok, {n_failed} failed, {n_pending} pending). Click a column header to sort.</p>",
        '<p class="note">Errors (NRMSE, peak, maximum, transition, relative: of the reference\'s force '
        "range; energy: of the recorded energy) are in % in every table, as in the figures. Wide tables "
        "scroll inside their own box.</p>",
        "<h2>Throughput</h2>",
        _html_table(_sessions_table(sessions), None),
    ]
    if not tp_rows.empty:
        parts += [f"<p>Scaling: {html.escape(throughput.get('method', ''))}.</p>", _html_table(tp_rows, None)]
    for name, title, png in images:
        parts += [f"<h2>{html.escape(title)}</h2>", f'<img alt="{name}" src="data:image/png;base64,{base64.b64encode(png).decode()}">']
    parts += ["<h2>Mean metrics per model</h2>", _html_table(by_model, None), "<h2>Best model per case</h2>", _html_table(best, None)]
    if sens is not None:
        parts += ["<h2>Local sensitivities</h2>", _html_table(sens, None)]
    if not opt.empty:
        parts += ["<h2>Identification by optimisation</h2>", _html_table(opt[opt_cols])]
    parts += [
        "<h2>Failures</h2>",
        _html_table(fails[fail_cols]),
        "<h2>All runs</h2>",
        _html_table(table),
        "<h2>Campaign file</h2>",
        f"<pre>{html.escape((folder / 'campaign.toml').read_text() if (folder / 'campaign.toml').is_file() else '')}</pre>",
    ]
    page = (
        f"<!DOCTYPE html><html><head><meta charset='utf-8'><title>Campaign {html.escape(manifest['campaign'])}"
        f"</title><style>{_CSS}</style></head><body>{''.join(parts)}<script>{_SORT_JS}</script></body></html>"
    )
    atomic_write_text(folder / "report.html", page)
    return [folder / "report.html", folder / "summary.md"] + [figures_dir / n for n, _, _ in images] + extra_files


#: Browsers tried, in order, for :func:`screenshot_report`.
BROWSERS = ("chromium", "chromium-browser", "google-chrome")


def _page_height(text: str, width: int) -> int:
    """About the rendered height [px] of a report at ``width``: its figures at their scaled size
    (read from the embedded PNGs), each table up to its scroll box, headings, text, the campaign file."""
    import re
    import struct

    column = min(width, 1400) - 100
    height = 300
    for data in re.findall(r'src="data:image/png;base64,([^"]+)"', text):
        w, h = struct.unpack(">II", base64.b64decode(data[:64])[16:24])
        height += int(h * min(1.0, column / w)) + 80
    for table in text.split("<table")[1:]:
        height += min(19 * table.split("</table>")[0].count("<tr"), 660) + 100
    pre = text.split("<pre>")[-1].split("</pre>")[0] if "<pre>" in text else ""
    return min(20000, height + 18 * pre.count("\n") + 100)


def screenshot_report(report_html, png, width: int = 1280, height: int | None = None) -> Path:
    """Look at ``report.html`` as a reader would: headless Chromium at ``width`` px, the page
    saved as ``png`` (its whole height, from the page's length unless ``height`` is given).

    Raises :class:`exleaf.errors.ExleafError` when no Chromium is installed
    (``apt-get install chromium``).
    """
    browser = next((shutil.which(b) for b in BROWSERS if shutil.which(b)), None)
    if browser is None:
        raise ExleafError("no Chromium to take the screenshot with (install it: apt-get install chromium)")
    report_html, png = Path(report_html).resolve(), Path(png).resolve()
    if height is None:
        height = _page_height(report_html.read_text(encoding="utf-8"), width)
    with tempfile.TemporaryDirectory() as profile:
        cmd = [
            browser,
            "--headless",
            "--no-sandbox",
            "--disable-gpu",
            "--disable-quic",
            "--no-first-run",
            "--disable-background-networking",
            "--disable-component-update",
            "--disable-sync",
            f"--user-data-dir={profile}",
            f"--window-size={width},{height}",
            f"--screenshot={png}",
            report_html.as_uri(),
        ]
        done = subprocess.run(cmd, capture_output=True, text=True, timeout=300)
    if done.returncode != 0 or not png.is_file():
        raise ExleafError(f"{Path(browser).name} wrote no screenshot: {done.stderr.strip().splitlines()[-1:]}")
    return png
