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
import re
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
TIMING_KEYS = frozenset(
    {
        "study_wall_time_s",
        "wall_time_s",
        "cost_s_per_s",
        "real_time_factor",
        "real_time_factor_cpu",
        "real_time_factor_20s_ISO_B_20mps",
        "rtf_target_met_epls",
        "rtf_target_met_epls_variable",
        "compiled_cost",
    }
)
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


def study_args(description: str, argv=None, data_unused: str | None = None, extra=None) -> argparse.Namespace:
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
    p.add_argument("--data", help=f"not used: {data_unused}" if data_unused else "folder with your own records, named as in data/rig/")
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

    def write_page(self, markdown: str, notes=None) -> Path:
        """Write the study page ``README.md``.

        ``notes``: the study's summary file (``studies/pages/<script>_summary.md``,
        :func:`read_notes`).  Its "At a glance" bullets go right under the page's title, and a
        "Figures" section at the end shows every PNG of the folder with its caption
        (:func:`figures_section`); a PNG without one is named on stderr and shown with
        :data:`MISSING_CAPTION`, which the tests reject.
        """
        if notes is not None:
            glance, captions = read_notes(notes)
            section, missing = figures_section(self.folder, captions)
            for name in missing:
                print(f"exleaf: warning: {self.name}: {name} has no caption in {Path(notes).name}", file=sys.stderr)
            markdown = with_glance(markdown, glance).rstrip("\n") + "\n\n" + "\n".join(section)
        target = self.path("README.md")
        atomic_write_text(target, markdown)
        return target


#: Why hanger forces are positive while the seat force is negative: for every page that shows both.
SIGN_NOTE = (
    "Signs: the seat force follows the force law's convention, negative in compression (the "
    "seed's third quadrant, as in the `force` column of `exleaf rig`). A hanger force is counted as the load "
    "that hanger carries: vertical, positive when the spring presses on the chassis through it. Carrying "
    "the spring, the two vertical hanger forces are therefore positive and add up to minus the seat force."
)
#: Caption of a PNG that its study names nowhere (a test fails on it).
MISSING_CAPTION = "**no caption** (add one to the study's figure list)"
_FIELD = re.compile(r"\{(\w+)\}")


def study_notes(script) -> Path:
    """The summary file of the study script ``script`` (its ``__file__``):
    ``studies/pages/<script name>_summary.md``."""
    script = Path(script)
    return script.parent / "pages" / f"{script.stem}_summary.md"


def read_notes(path) -> tuple[list[str], dict]:
    """A study's summary file: ``(the "At a glance" bullets, {file-name pattern: caption})``."""
    glance, heading = [], ""
    for line in Path(path).read_text(encoding="utf-8").splitlines():
        if line.startswith("#"):
            heading = line.lstrip("#").strip().lower()
        elif heading == "at a glance" and line.startswith("- "):
            glance.append(line[2:].strip())
        elif heading == "at a glance" and line.startswith((" ", "\t")) and glance and line.strip():
            glance[-1] += " " + line.strip()
    return glance, read_captions(path)


def with_glance(markdown: str, glance: list[str]) -> str:
    """``markdown`` with an "At a glance" section (``glance``'s bullets, each opening with its
    word before the colon in bold) right under its level-one title."""
    if not glance:
        return markdown
    bullets = [re.sub(r"^([^:]{1,20}):", r"**\1:**", b) for b in glance]
    lines = markdown.splitlines()
    at = next((k + 1 for k, line in enumerate(lines) if line.startswith("# ")), 0)
    rest = lines[at:]
    while rest and not rest[0].strip():
        rest = rest[1:]
    return "\n".join([*lines[:at], "", "## At a glance", "", *(f"- {b}" for b in bullets), "", *rest])


def read_captions(path) -> dict:
    """A study's figure list: ``{file-name pattern: caption}`` from its bullets.

    The file (``studies/pages/<script>_summary.md``) has one bullet per figure,
    ``- `loops_{spring}_{signal}.png`: caption``; a ``{field}`` in the pattern matches any part
    of a file name, and the same ``{field}`` in the caption is filled with it.  A caption may
    run on over the following indented lines.
    """
    captions, key = {}, None
    for line in Path(path).read_text(encoding="utf-8").splitlines():
        bullet = re.match(r"- `([^`]+\.png)`:\s*(.*)", line)
        if bullet:
            key = bullet.group(1)
            captions[key] = bullet.group(2).strip()
        elif key and line.startswith((" ", "\t")) and line.strip():
            captions[key] += " " + line.strip()
        else:
            key = None
    return captions


def caption_for(filename: str, captions: dict) -> tuple[int, str] | None:
    """``(position of the pattern in captions, filled caption)`` for ``filename``, or ``None``."""
    for k, (pattern, caption) in enumerate(captions.items()):
        regex = "".join(f"(?P<{part}>.+?)" if i % 2 else re.escape(part) for i, part in enumerate(_FIELD.split(pattern)))
        m = re.fullmatch(regex, filename)
        if m:
            fields = {name: value.replace("_", " ") for name, value in m.groupdict().items()}
            return k, _FIELD.sub(lambda f: fields.get(f.group(1), f.group(0)), caption)
    return None


def figures_section(folder, captions: dict) -> tuple[list[str], list[str]]:
    """The "Figures" section of a study page: every PNG in ``folder``, in the order of ``captions``.

    Returns
    -------
    tuple
        ``(Markdown lines, names of the PNGs without a caption)``.
    """
    found = {png.name: caption_for(png.name, captions) for png in Path(folder).glob("*.png")}
    missing = sorted(name for name, c in found.items() if c is None)
    order = sorted(found, key=lambda name: (found[name][0] if found[name] else len(captions), name))
    lines = ["## Figures", ""]
    for n, name in enumerate(order, 1):
        caption = found[name][1] if found[name] else MISSING_CAPTION
        lines += [f"![{name}]({name})", "", f"**Figure {n}** (`{name}`). {caption}", ""]
    if not order:
        lines += ["This study writes no figure.", ""]
    return lines, missing


def doc_markdown(doc: str) -> str:
    """A study docstring as plain Markdown, for its page.

    A numpy-style section (a title line at the margin, then an indented body) becomes a
    paragraph that opens with ``**Title.**``; numbered or dashed items in a body become a
    Markdown list; ````x```` becomes ```x```.  Left as they are, indented bodies after a blank
    line render as code blocks.
    """
    blocks, block = [], []
    for line in (doc or "").strip().splitlines():
        if line.strip():
            block.append(line.rstrip())
        elif block:
            blocks.append(block)
            block = []
    if block:
        blocks.append(block)
    out = []
    for block in blocks:
        title = None
        if not block[0].startswith((" ", "\t")) and len(block) > 1 and block[1].startswith((" ", "\t")):
            title, block = block[0].strip(), block[1:]
        items = []
        for line in block:
            text = line.strip()
            if re.match(r"(\d+\.|-)\s", text) or not items:
                items.append(text)
            else:
                items[-1] += " " + text
        lead = [] if re.match(r"(\d+\.|-)\s", items[0]) else [items.pop(0)]
        if title:
            lead = [f"**{title}.** " + (lead[0] if lead else "")]
        out.append("\n".join([*(t.rstrip() for t in lead), *items]))
    return "\n\n".join(re.sub(r"``([^`]+)``", r"`\1`", p) for p in out)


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


def legend_outside(ax, *more_axes, fontsize: float = 8):
    """One legend right of ``ax`` with the labelled lines of ``ax`` and ``more_axes`` (each label
    once), so that no legend covers a trace."""
    handles, labels = {}, []
    for a in (ax, *more_axes):
        for h, label in zip(*a.get_legend_handles_labels()):
            if label not in handles:
                handles[label] = h
                labels.append(label)
    return ax.legend([handles[k] for k in labels], labels, loc="upper left", bbox_to_anchor=(1.01, 1.0), borderaxespad=0.0, fontsize=fontsize)


def loop_axes(ax, title: str = ""):
    """Label a force–displacement axes in mm and kN."""
    ax.set_xlabel("displacement [mm]")
    ax.set_ylabel("force [kN]")
    if title:
        ax.set_title(title)
    ax.grid(True, alpha=0.3)
    return ax
