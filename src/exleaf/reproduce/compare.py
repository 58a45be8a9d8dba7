"""Compare two results folders: the study pages' verdicts and every number of every ``metrics.json``.

Used by ``exleaf studies --check`` to tell whether a rerun reproduces the committed ``results/``.

- **Verdicts** are what the front page counts (:func:`exleaf.studykit.report.summarise_study`): each
  outcome line of a study page (met / **missed** / partly met / note), each row of a table with an
  outcome column (``target``, ``pass``, ``holds``, ...), matched in page order, between the pages
  present on both sides. A ``true``/``false`` flag of a ``metrics.json`` that flips (``target_met``,
  ``every_seed_within_target``, ...) is a verdict change too.
- **Numbers**: every number of every ``metrics.json`` (nested objects and lists, matched by key
  path) is compared with a relative tolerance and an absolute floor for numbers near zero:
  a number moved when ``|new - committed| > max(relative * max(|new|, |committed|), absolute)``.
- **Timings** (a key that names a time or a speed measured on the machine, :data:`TIMING_KEY`:
  ``wall_time_s``, ``runtime_...``, ``..._under_120s``, real-time factors, step costs) differ on
  every run; they are listed separately and never count as a change.
- Study pages, keys or files present on one side only (a study not run, such as the rig data
  that ``exleaf studies`` regenerates only with ``--all``), lists whose length changed and changed texts are
  listed as other differences; they count as changes under ``strict`` only.

Pure core: reads JSON and markdown, imports no Exudyn.
"""

from __future__ import annotations

import json
import math
import re
from dataclasses import dataclass, field
from pathlib import Path

from ..errors import ExleafError
from ..studykit.report import StudySummary, _cell_outcome, summarise_study

#: Default relative tolerance on a number of a ``metrics.json`` [-].
RELATIVE_TOLERANCE = 1e-3
#: Default absolute floor [in the number's own unit]: differences below it never count (round-off
#: sized numbers such as a 1e-14 difference between two engines).
ABSOLUTE_TOLERANCE = 1e-12
#: A key naming a time or a speed measured on the machine (never a simulated time such as
#: ``lift_off_s`` or ``step_size_s``): its numbers are timings.
TIMING_KEY = re.compile(
    r"time|seconds|wall|elapsed|duration|speed|cost|factor|per_step|throughput"
    r"|under_\d+(\.\d+)?s$",
    re.IGNORECASE,
)
#: Name of the per-study metrics file that is compared.
METRICS_FILE = "metrics.json"


@dataclass(frozen=True)
class Tolerance:
    """When two numbers count as the same.

    Parameters
    ----------
    relative : float
        Relative tolerance [-], of the larger magnitude of the two.
    absolute : float
        Absolute floor, in the number's own unit: a smaller difference never counts.
    """

    relative: float = RELATIVE_TOLERANCE
    absolute: float = ABSOLUTE_TOLERANCE

    def __post_init__(self):
        for name in ("relative", "absolute"):
            value = getattr(self, name)
            if not (isinstance(value, (int, float)) and math.isfinite(value) and value >= 0):
                raise ExleafError(f"{name} tolerance must be a finite number >= 0, got {value!r}")

    def moved(self, committed: float, new: float) -> bool:
        """``True`` when ``new`` differs from ``committed`` beyond the tolerance (NaN equals NaN)."""
        if math.isnan(committed) or math.isnan(new):
            return math.isnan(committed) != math.isnan(new)
        if math.isinf(committed) or math.isinf(new):
            return committed != new
        return abs(new - committed) > max(self.relative * max(abs(committed), abs(new)), self.absolute)


def relative_change(committed: float, new: float) -> float:
    """``(new - committed) / |committed|`` [-]: ``0`` when both are equal (NaN equals NaN), ``±inf``
    from zero or from an infinity, NaN when one of them is NaN."""
    if committed == new or (math.isnan(committed) and math.isnan(new)):
        return 0.0
    diff = new - committed
    if math.isnan(diff):
        return math.nan
    if committed == 0 or not math.isfinite(committed):
        return math.copysign(math.inf, diff)
    return diff / abs(committed)


def is_timing(path: tuple) -> bool:
    """Whether the number at key path ``path`` is a timing: its last named key matches :data:`TIMING_KEY`."""
    keys = [k for k in path if isinstance(k, str)]
    return bool(keys) and bool(TIMING_KEY.search(keys[-1]))


def key_path(path: tuple) -> str:
    """``("runs", "ISO-A", "a_w", 0)`` -> ``runs/ISO-A/a_w[0]``."""
    out = ""
    for k in path:
        out += f"[{k}]" if isinstance(k, int) else (f"/{k}" if out else str(k))
    return out or "(top level)"


@dataclass(frozen=True)
class NumberChange:
    """A number of ``file`` at key path ``path`` that differs between the two folders."""

    file: str
    path: tuple
    committed: float
    new: float

    @property
    def relative(self) -> float:
        return relative_change(self.committed, self.new)


@dataclass(frozen=True)
class VerdictChange:
    """A verdict that differs: ``where`` (study folder or metrics file), ``item`` (what), both labels."""

    where: str
    item: str
    committed: str
    new: str


@dataclass(frozen=True)
class Difference:
    """Anything else that differs (a key or file on one side only, a list's length, a text)."""

    where: str
    item: str
    committed: str
    new: str


@dataclass
class Comparison:
    """The result of :func:`compare_results`."""

    tolerance: Tolerance
    verdicts: list[VerdictChange] = field(default_factory=list)
    moved: list[NumberChange] = field(default_factory=list)  # beyond tolerance, not timings
    timings: list[NumberChange] = field(default_factory=list)  # timings that differ at all
    others: list[Difference] = field(default_factory=list)
    numbers: int = 0  # numbers compared (not timings)
    timing_numbers: int = 0
    studies: int = 0  # study pages compared

    def failed(self, strict: bool = False) -> bool:
        """A verdict changed, or (``strict``) a number moved or anything else differs."""
        return bool(self.verdicts) or (strict and bool(self.moved or self.others))

    def summary(self) -> str:
        return (
            f"{len(self.moved)} of {self.numbers} numbers beyond tolerance, "
            f"{len(self.verdicts)} verdict{'' if len(self.verdicts) == 1 else 's'} changed"
        )

    def lines(self) -> list[str]:
        """The report: verdict changes, moved numbers, timings, other differences, summary line."""
        tol = self.tolerance
        out = [f"Verdict changes ({len(self.verdicts)} in {self.studies} study pages and the metrics' flags):"]
        out += _table(["where", "item", "committed", "new"], [[v.where, v.item, v.committed, v.new] for v in self.verdicts]) or ["  none"]
        out += ["", f"Numbers beyond tolerance (relative {tol.relative:g}, absolute floor {tol.absolute:g}): {len(self.moved)} of {self.numbers}"]
        out += _table(
            ["file", "key", "committed", "new", "relative change"],
            [[c.file, key_path(c.path), _num(c.committed), _num(c.new), f"{c.relative:+.2e}"] for c in self.moved],
        ) or ["  none"]
        out += ["", f"Timings (measured on the machine, not checked): {len(self.timings)} of {self.timing_numbers} differ"]
        out += _table(["file", "key", "committed", "new"], [[c.file, key_path(c.path), _num(c.committed), _num(c.new)] for c in self.timings])
        if self.others:
            out += ["", f"Other differences (keys, files, list lengths, texts): {len(self.others)}"]
            out += _table(["where", "item", "committed", "new"], [[d.where, d.item, d.committed, d.new] for d in self.others])
        return out + ["", self.summary()]


def _num(value: float) -> str:
    return f"{value:.10g}"


def _short(text: str, width: int = 70) -> str:
    text = re.sub(r"\s+", " ", text).strip()
    return text if len(text) <= width else text[: width - 1] + "…"


def _table(header: list[str], rows: list[list[str]]) -> list[str]:
    if not rows:
        return []
    widths = [max(len(str(r[i])) for r in [header, *rows]) for i in range(len(header))]
    fmt = "  " + "  ".join(f"{{:<{w}}}" for w in widths)
    return [fmt.format(*header).rstrip(), fmt.format(*("-" * w for w in widths)).rstrip()] + [fmt.format(*map(str, r)).rstrip() for r in rows]


def _is_number(value) -> bool:
    return isinstance(value, (int, float)) and not isinstance(value, bool)


def _kind(value) -> str:
    if value is None:
        return "null"
    if isinstance(value, bool):
        return "flag"
    if _is_number(value):
        return "number"
    return {str: "text", list: "list", dict: "object"}.get(type(value), type(value).__name__)


def compare_trees(committed, new, file: str, tolerance: Tolerance, result: Comparison, path: tuple = ()) -> None:
    """Compare two parsed JSON values key by key, adding every difference to ``result``."""
    if isinstance(committed, dict) and isinstance(new, dict):
        for key in committed:
            if key in new:
                compare_trees(committed[key], new[key], file, tolerance, result, path + (key,))
            else:
                result.others.append(Difference(file, key_path(path + (key,)), "present", "absent"))
        for key in new:
            if key not in committed:
                result.others.append(Difference(file, key_path(path + (key,)), "absent", "present"))
        return
    if isinstance(committed, list) and isinstance(new, list):
        if len(committed) != len(new):
            result.others.append(Difference(file, key_path(path), f"{len(committed)} items", f"{len(new)} items"))
        for i, (a, b) in enumerate(zip(committed, new)):
            compare_trees(a, b, file, tolerance, result, path + (i,))
        return
    if _is_number(committed) and _is_number(new):
        change = NumberChange(file, path, float(committed), float(new))
        if is_timing(path):
            result.timing_numbers += 1
            if change.relative != 0.0:
                result.timings.append(change)
        else:
            result.numbers += 1
            if tolerance.moved(change.committed, change.new):
                result.moved.append(change)
        return
    if isinstance(committed, bool) and isinstance(new, bool):
        if committed != new:
            label = [str(committed).lower(), str(new).lower()]
            if is_timing(path):
                result.others.append(Difference(file, key_path(path) + " (timing)", *label))
            else:
                result.verdicts.append(VerdictChange(file, key_path(path), *label))
        return
    if _kind(committed) != _kind(new):
        result.others.append(Difference(file, key_path(path), _kind(committed), _kind(new)))
    elif committed != new:
        result.others.append(Difference(file, key_path(path), _short(str(committed), 40), _short(str(new), 40)))


def read_metrics(path: Path):
    """A ``metrics.json`` parsed (``NaN`` and ``Infinity`` allowed, as Python writes them)."""
    try:
        return json.loads(path.read_text(encoding="utf-8"))
    except (OSError, UnicodeDecodeError) as e:
        raise ExleafError(f"cannot read {path}: {e}") from None
    except ValueError as e:
        raise ExleafError(f"{path} is not valid JSON: {str(e).splitlines()[0]}") from None


def _study_folders(root: Path) -> dict[str, Path]:
    return {p.name: p for p in sorted(root.iterdir()) if p.is_dir() and (p / "README.md").is_file()}


def _outcome_labels(summary: StudySummary) -> list[tuple[str, str]]:
    """``[(item, label)]`` of a study page: its outcome lines, then its outcome-table rows."""
    items = [(f"outcome {i}: {_short(o.text)}", o.label) for i, o in enumerate(summary.outcomes, 1)]
    for t, table in enumerate(summary.tables, 1):
        if table.outcome_column is None:
            continue
        for r, row in enumerate(table.rows, 1):
            if table.outcome_column >= len(row):
                continue
            cell = _cell_outcome(row[table.outcome_column])
            label = "–" if cell is None else ("met" if cell[0] else "**missed**")
            items.append((f"table {t} row {r}: {_short(row[0], 50)}", label))
    return items


def compare_verdicts(committed: Path, new: Path, studies: Path, result: Comparison, only=None) -> None:
    """Compare the verdicts of the study pages of two results folders (see the module docstring)."""
    a, b = _study_folders(committed), _study_folders(new)
    names = [n for n in dict.fromkeys([*a, *b]) if only is None or n in only]
    for name in names:
        if name not in b or name not in a:  # a study not run on one side: nothing to compare
            result.others.append(
                Difference(f"{name}/README.md", "study page", "present" if name in a else "absent", "present" if name in b else "absent")
            )
            continue
        result.studies += 1
        sa, sb = summarise_study(a[name], studies), summarise_study(b[name], studies)
        ia, ib = _outcome_labels(sa), _outcome_labels(sb)
        for (item, la), (_, lb) in zip(ia, ib):
            if la != lb:
                result.verdicts.append(VerdictChange(name, item, la, lb))
        if len(ia) != len(ib):
            result.verdicts.append(VerdictChange(name, "number of outcomes", str(len(ia)), str(len(ib))))
        elif (sa.met, sa.missed) != (sb.met, sb.missed) and not any(v.where == name for v in result.verdicts):
            result.verdicts.append(VerdictChange(name, "met / missed", f"{sa.met} / {sa.missed}", f"{sb.met} / {sb.missed}"))


def compare_results(committed, new, tolerance: Tolerance | None = None, studies=None, only=None) -> Comparison:
    """Compare results folder ``new`` with ``committed``.

    Parameters
    ----------
    committed, new : str or Path
        Results folders (``results/``-like: one sub-folder per study with ``README.md`` and
        ``metrics.json``).
    tolerance : Tolerance, optional
        For the numbers (default: relative 1e-3, absolute floor 1e-12).
    studies : Path, optional
        The study scripts' folder (the pages' questions are read from it; not needed for verdicts).
    only : collection of str, optional
        Compare only these study folders (the others of either side are ignored).

    Returns
    -------
    Comparison

    Raises
    ------
    ExleafError
        A folder does not exist, or a ``metrics.json`` is not valid JSON.
    """
    committed, new = Path(committed), Path(new)
    for label, folder in (("committed", committed), ("new", new)):
        if not folder.is_dir():
            raise ExleafError(f"{label} results folder not found: {folder}")
    studies = Path(studies) if studies is not None else committed.parent / "studies"
    result = Comparison(tolerance or Tolerance())
    compare_verdicts(committed, new, studies, result, only)
    files = sorted({p.relative_to(root).as_posix() for root in (committed, new) for p in root.rglob(METRICS_FILE)})
    for rel in files:
        if only is not None and rel.split("/")[0] not in only:
            continue
        a, b = committed / rel, new / rel
        if not (a.is_file() and b.is_file()):
            result.others.append(Difference(rel, "file", "present" if a.is_file() else "absent", "present" if b.is_file() else "absent"))
            continue
        compare_trees(read_metrics(a), read_metrics(b), rel, result.tolerance, result)
    return result
