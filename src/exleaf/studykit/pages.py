"""What every study script needs: its command line, its output folder, figures, CSV, metrics.

Records are found by :func:`exleaf.experiments.load_record` (the experiments read them).

A study writes ``results/<study>/`` only through :class:`StudyOutput`, so every file is
written atomically and a failed study leaves the previous results in place.  Measured times
(:data:`TIMING_KEYS`) go to ``timings.json`` only, which git ignores: a rerun on the same data
leaves the committed files unchanged.
"""

from __future__ import annotations

import argparse
import inspect
import json
import os
import sys
import tempfile
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from ..errors import ExleafError  # noqa: E402
from ..io import atomic_write_text, default_file_mode, frame_to_csv_text  # noqa: E402
from ..paths import results_dir  # noqa: E402


#: Metric keys and table columns that hold measured times (wall or CPU seconds, cost per
#: simulated second, real-time factors) or verdicts on them: they differ from run to run.
TIMING_KEYS = frozenset({"study_wall_time_s", "wall_time_s", "cost_s_per_s", "real_time_factor",
                         "real_time_factor_cpu", "real_time_factor_20s_ISO_B_20mps",
                         "rtf_target_met_epls", "rtf_target_met_epls_variable", "compiled_cost"})
#: Significant digits of a float in ``metrics.json``: the last bits of a sum differ between
#: runs (summation order in threaded BLAS), which would change the file on every rerun.
METRIC_DIGITS = 10


def split_timings(metrics):
    """``(metrics without the timing keys, the timing keys alone)``, nested as in ``metrics``.

    Parameters
    ----------
    metrics : dict
        A study's metrics; a key in :data:`TIMING_KEYS` is a timing at any depth.

    Returns
    -------
    tuple of dict
        The second holds only the branches that lead to a timing.
    """
    kept, timings = {}, {}
    for key, value in metrics.items():
        if key in TIMING_KEYS:
            timings[key] = value
        elif isinstance(value, dict):
            kept[key], inner = split_timings(value)
            if inner:
                timings[key] = inner
        else:
            kept[key] = value
    return kept, timings


def study_args(description: str, argv=None, data_unused: str | None = None,
               extra=None) -> argparse.Namespace:
    """Common command line of a study: ``--data DIR`` (user records) and ``--out DIR``.

    Parameters
    ----------
    description : str
    argv : list of str, optional
    data_unused : str, optional
        For a study that does not read records: why (``--data`` is still accepted, as
        ``exleaf studies --data`` passes it to every study, and a note says it is not used).
    extra : callable, optional
        ``extra(parser)`` adds the study's own options.
    """
    p = argparse.ArgumentParser(description=description)
    p.add_argument("--data", help=f"not used: {data_unused}" if data_unused
                   else "folder with your own records, named as in data/rig/")
    p.add_argument("--out", help="results folder (default: results/<study>)")
    if extra is not None:
        extra(p)
    args = p.parse_args(argv)
    if args.data and data_unused:
        print(f"note: --data is not used by this study: {data_unused}")
    elif args.data:  # run as a script on a folder it cannot serve: one line, as `exleaf studies` says it
        from .needs import lacking, needs_of

        why = lacking(needs_of(inspect.stack()[1].filename), args.data)
        if why:
            print(f"exleaf: error: --data {args.data}: this study {why}", file=sys.stderr)
            sys.exit(2)
    return args


def run_main(main) -> None:
    """Run a study's ``main()`` as a script: exit with its status, or with 2 and a one-line
    ``exleaf: error: ...`` on bad input (:class:`exleaf.errors.ExleafError`)."""
    try:
        status = main()
    except ExleafError as e:
        print(f"exleaf: error: {e}", file=sys.stderr)
        status = 2
    sys.exit(status)


class StudyOutput:
    """The output folder of one study.

    Parameters
    ----------
    name : str
        Study name, the folder under ``results/``.
    out : str or Path, optional
        Another folder to write to.
    """

    def __init__(self, name: str, out=None):
        self.name = name
        self.folder = Path(out) if out else results_dir() / name
        self.folder.mkdir(parents=True, exist_ok=True)
        self.timings = {}

    def path(self, filename: str) -> Path:
        return self.folder / filename

    def save_figure(self, fig, filename: str, dpi: int = 110) -> Path:
        """Save a matplotlib figure as PNG atomically and close it."""
        target = self.path(filename)
        fd, tmp = tempfile.mkstemp(prefix=f".{target.name}.", suffix=".png", dir=self.folder)
        os.close(fd)
        try:
            fig.savefig(tmp, dpi=dpi, bbox_inches="tight")
            os.chmod(tmp, default_file_mode())
            os.replace(tmp, target)
        finally:
            if os.path.exists(tmp):
                os.unlink(tmp)
            plt.close(fig)
        return target

    def write_csv(self, df, filename: str, keep_timings: bool = False) -> Path:
        """Write ``df`` without its timing columns (:data:`TIMING_KEYS`); those go to
        ``timings.json`` under ``filename``, one list per column.

        ``keep_timings``: write them too, for a cache that records the cost of the run that made
        it (it is rewritten only when that run is repeated, so a plain rerun leaves it unchanged).
        """
        timed = [] if keep_timings else [c for c in df.columns if c in TIMING_KEYS]
        if timed:
            self._add_timings({filename: {c: df[c].tolist() for c in timed}})
        target = self.path(filename)
        atomic_write_text(target, frame_to_csv_text(df.drop(columns=timed)))
        return target

    def write_texts(self, texts: dict) -> None:
        """Write ``{file name: text}`` (an experiment's ``Result.texts``) as they are."""
        for filename, text in texts.items():
            atomic_write_text(self.path(filename), text)

    def write_metrics(self, metrics: dict) -> Path:
        """Write ``metrics.json`` without the timing keys; those go to ``timings.json``."""
        kept, timings = split_timings(metrics)
        if timings:
            self._add_timings({"metrics.json": timings})
        target = self.path("metrics.json")
        atomic_write_text(target, json.dumps(_jsonable(kept), indent=2, sort_keys=False) + "\n")
        return target

    def _add_timings(self, timings: dict) -> None:
        """Merge ``timings`` into this run's ``timings.json`` (git-ignored) and rewrite it."""
        self.timings.update(timings)
        atomic_write_text(self.path("timings.json"), json.dumps(_jsonable(self.timings), indent=2) + "\n")

    def write_page(self, markdown: str) -> Path:
        target = self.path("README.md")
        atomic_write_text(target, markdown)
        return target


def _jsonable(obj):
    if isinstance(obj, dict):
        return {str(k): _jsonable(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [_jsonable(v) for v in obj]
    if isinstance(obj, (np.floating, float)):
        v = float(obj)
        return float(f"{v:.{METRIC_DIGITS}g}") if np.isfinite(v) else None
    if isinstance(obj, np.integer):
        return int(obj)
    return obj


def markdown_table(df, digits: int = 4) -> str:
    """A DataFrame as a Markdown table; numbers with ``digits`` significant digits."""
    def cell(v):
        if isinstance(v, (float, np.floating)):
            return f"{v:.{digits}g}"
        return str(v)

    lines = ["| " + " | ".join(map(str, df.columns)) + " |", "|" + "---|" * len(df.columns)]
    lines += ["| " + " | ".join(cell(v) for v in row) + " |" for row in df.itertuples(index=False)]
    return "\n".join(lines)


def loop_axes(ax, title: str = ""):
    """Label a force–displacement axes in mm and kN."""
    ax.set_xlabel("displacement [mm]")
    ax.set_ylabel("force [kN]")
    if title:
        ax.set_title(title)
    ax.grid(True, alpha=0.3)
    return ax
