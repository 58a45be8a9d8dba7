"""The results front page: ``results/README.md``, one short section per study and campaign.

For every study folder (``results/<study>/README.md``) the page gives the study's question, its
outcomes against its targets, and a link to the study's own page, where the figures and the full
metric tables stay. Outcomes are read from the study page:

- bullet lines and sentences that report an outcome ("... target < 5 % met.", "**missed**",
  "met" / "NOT within" after an arrow), and the bullets under a line that opens with "Not met";
- tables with an outcome column (``target``, ``pass``, ``holds``, ``met``), reproduced with their
  outcome cells normalised to met / **missed** (``-`` marks an informative row, not counted).

A study page without outcomes shows its first table (its key figures). Campaign folders
(``results/campaign_*/summary.md``) get their description, run count and mean metrics.
"""

from __future__ import annotations

import ast
import re
from dataclasses import dataclass
from pathlib import Path

from ..io import atomic_write_text

MAX_LINES = 400
#: Header cells of a table column that holds outcomes.
OUTCOME_COLUMNS = {"target", "pass", "holds", "met", "outcome"}
_MET_CELLS = {"met", "yes", "true", "pass", "passed", "ok"}
_MISSED_CELLS = {"missed", "no", "false", "fail", "failed", "not met"}
_SCRIPT_MENTION = re.compile(r"studies/(\d\d_\w+)\.py")


@dataclass
class Outcome:
    """One reported outcome: ``met`` and ``missed`` count the claims it reports (both 0: a note)."""

    text: str
    met: int
    missed: int

    @property
    def label(self) -> str:
        if not (self.met or self.missed):
            return "note"
        if not self.missed:
            return "met"
        if not self.met:
            return "**missed**"
        return f"**partly met** ({self.met} of {self.met + self.missed})"


@dataclass
class Table:
    header: list[str]
    rows: list[list[str]]
    outcome_column: int | None


def _plain(text: str) -> str:
    return re.sub(r"[*_`]", "", text).strip().lower()


def _words(pattern: str, text: str) -> int:
    return len(re.findall(pattern, text))


def count_outcomes(text: str) -> tuple[int, int]:
    """``(met, missed)`` claims in one line of a study page.

    The part after an arrow (``→``), when there is one, carries the outcomes; "within" and
    "NOT within" count as outcomes only in a line that uses "NOT within".
    """
    tail = _plain(text.split("→")[-1])
    missed = _words(r"\bmissed\b", tail) + _words(r"\bnot met\b", tail)
    met = _words(r"\bmet\b", tail) - _words(r"\bnot met\b", tail)
    not_within = _words(r"\bnot within\b", tail)
    if not_within:
        missed += not_within
        met += _words(r"\bwithin\b", tail) - not_within
    if _plain(text).startswith(("not met", "missed")):
        return 0, max(missed, 1)
    return met, missed


def _cells(line: str) -> list[str]:
    return [c.strip() for c in line.strip().strip("|").split("|")]


def _is_table_line(line: str) -> bool:
    return line.lstrip().startswith("|")


def parse_tables(lines: list[str]) -> list[Table]:
    """Every markdown table of a page (header, then a ``|---|`` line, then rows)."""
    tables, i = [], 0
    while i + 1 < len(lines):
        if _is_table_line(lines[i]) and re.fullmatch(r"\|?\s*:?-+:?\s*(\|\s*:?-+:?\s*)*\|?", lines[i + 1].strip()):
            header = _cells(lines[i])
            j = i + 2
            rows = []
            while j < len(lines) and _is_table_line(lines[j]):
                rows.append(_cells(lines[j]))
                j += 1
            column = next((k for k, h in enumerate(header) if _plain(h) in OUTCOME_COLUMNS), None)
            tables.append(Table(header, rows, column))
            i = j
        else:
            i += 1
    return tables


def _cell_outcome(cell: str) -> tuple[int, int] | None:
    value = _plain(cell)
    if value in _MET_CELLS:
        return 1, 0
    if value in _MISSED_CELLS:
        return 0, 1
    return None


def _sentence_with_outcome(lines: list[str], start: int) -> str:
    """The paragraph from ``lines[start]`` up to the end of its last sentence with an outcome."""
    para = []
    for line in lines[start:]:
        if not line.strip() or _is_table_line(line) or line.lstrip().startswith(("#", "- ")):
            break
        para.append(line.strip())
    sentences = re.split(r"(?<=[.!?])\s+", " ".join(para))
    last = max((k for k, t in enumerate(sentences) if any(count_outcomes(t))), default=0)
    return " ".join(sentences[: last + 1])


def parse_outcomes(lines: list[str]) -> list[Outcome]:
    """The outcome lines of a page, in page order (table rows excluded; see :func:`parse_tables`).

    Bullets without an outcome under a heading that names the targets are kept as notes.
    """
    found, i, in_targets = [], 0, False
    while i < len(lines):
        line = lines[i].strip()
        i += 1
        if line.startswith("#"):
            in_targets = "target" in line.lower()
            continue
        if not line or _is_table_line(line):
            continue
        is_bullet = line.startswith("- ")
        if not is_bullet and not _plain(line).startswith(("target", "not met", "missed")):
            continue
        text = line[2:].strip() if is_bullet else _sentence_with_outcome(lines, i - 1)
        met, missed = count_outcomes(text)
        if not (met or missed):
            if is_bullet and in_targets:  # a remark in the page's targets section
                found.append(Outcome(text, 0, 0))
            continue
        if not is_bullet and text.endswith(":"):
            # "Not met, ...:" opens a list: each bullet under it is one such outcome
            while i < len(lines) and not lines[i].strip():
                i += 1
            bullets = []
            while i < len(lines) and lines[i].strip().startswith("- "):
                bullets.append(lines[i].strip()[2:])
                i += 1
            found += [Outcome(b, 0, 1) if missed else Outcome(b, 1, 0) for b in bullets] or [Outcome(text, met, missed)]
            continue
        found.append(Outcome(text, met, missed))
    return found


#: Sections of a study page that hold no outcome: its summary and its figure captions.
NOT_OUTCOMES = ("at a glance", "figures")


def page_sections(lines: list[str]) -> tuple[list[str], dict[str, list[str]]]:
    """``(the page's lines without the sections of NOT_OUTCOMES, {those sections: their lines})``."""
    kept, held, current = [], {}, None
    for line in lines:
        if line.startswith("## "):
            name = line[3:].strip().lower()
            current = name if name in NOT_OUTCOMES else None
            if current:
                held[current] = []
                continue
        elif current == "at a glance" and line.strip() and not line.startswith(("- ", " ", "\t")):
            current = None  # the glance is one list: the page goes on after it
        (held[current] if current else kept).append(line)
    return kept, held


def _bullets(lines: list[str]) -> list[str]:
    out = []
    for line in lines:
        if line.startswith("- "):
            out.append(line[2:].strip())
        elif out and line.startswith((" ", "\t")) and line.strip():
            out[-1] += " " + line.strip()
    return out


def _section(lines: list[str], name: str) -> str | None:
    """The paragraph ``**name.** ...`` (a docstring made Markdown), or the indented paragraph
    under a line that is exactly ``name`` (numpy-docstring style)."""
    for k, line in enumerate(lines):
        if line.startswith(f"**{name}.**"):
            body = [line[len(name) + 5 :].strip()]
            for nxt in lines[k + 1 :]:
                if not nxt.strip() or nxt.startswith(("#", "- ", "|", "**")):
                    break
                body.append(nxt.strip())
            return " ".join(b for b in body if b) or None
        if line.strip() == name:
            body = []
            for nxt in lines[k + 1 :]:
                if not nxt.strip() or not nxt.startswith((" ", "\t")):
                    break
                body.append(nxt.strip())
            if body:
                return " ".join(body)
    return None


def _first_paragraph(lines: list[str]) -> str | None:
    para = []
    for line in lines:
        s = line.strip()
        if s.startswith(("#", "- ")) or _is_table_line(s) or s.lower().startswith(("written by", "produced by", "generated")):
            if para:
                break
            continue
        if not s:
            if para:
                break
            continue
        para.append(s)
    return " ".join(para) or None


def _script_docstring(folder: Path, page_lines: list[str], studies: Path) -> str | None:
    """The docstring of the study script that writes ``folder``, read without importing it."""
    scripts = sorted(studies.glob("*.py")) if studies.is_dir() else []
    docs = {}
    for script in scripts:
        try:
            docs[script.stem] = ast.get_docstring(ast.parse(script.read_text(encoding="utf-8"))) or ""
        except SyntaxError:
            continue
    named = [m for line in page_lines[:10] for m in _SCRIPT_MENTION.findall(line)]
    if named and named[0] in docs:
        return docs[named[0]]
    for pattern in (rf"Outputs\s*\(``results/{folder.name}/``\)", rf"results/{folder.name}/"):
        for doc in docs.values():
            if re.search(pattern, doc):
                return doc
    return None


def _one_line(text: str) -> str:
    return re.sub(r"\s+", " ", text).strip()


def _table_lines(table: Table, limit: int) -> list[str]:
    out = ["| " + " | ".join(table.header) + " |", "|" + "---|" * len(table.header)]
    for row in table.rows[:limit]:
        if table.outcome_column is not None and table.outcome_column < len(row):
            outcome = _cell_outcome(row[table.outcome_column])
            if outcome is not None:
                row = list(row)
                row[table.outcome_column] = "met" if outcome[0] else "**missed**"
        out.append("| " + " | ".join(row) + " |")
    if len(table.rows) > limit:
        out.append(f"| … {len(table.rows) - limit} more rows on the study page |" + " |" * (len(table.header) - 1))
    return out


@dataclass
class StudySummary:
    folder: str
    title: str
    question: str | None
    outcomes: list[Outcome]
    tables: list[Table]  # the tables with an outcome column, or the key-figure table
    glance: list[str] = None  # the page's "At a glance" bullets ("Validated: ...", ...)

    def _counts(self) -> tuple[int, int]:
        rows = [
            _cell_outcome(row[t.outcome_column]) for t in self.tables if t.outcome_column is not None for row in t.rows if t.outcome_column < len(row)
        ]
        counted = [(o.met, o.missed) for o in self.outcomes] + [r for r in rows if r is not None]
        return sum(c[0] for c in counted), sum(c[1] for c in counted)

    @property
    def met(self) -> int:
        return self._counts()[0]

    @property
    def missed(self) -> int:
        return self._counts()[1]

    @property
    def has_targets(self) -> bool:
        return bool(self.met or self.missed)


def summarise_study(folder: Path, studies: Path) -> StudySummary:
    """Read one study page (``folder/README.md``) into its front-page summary."""
    lines, held = page_sections((folder / "README.md").read_text(encoding="utf-8").splitlines())
    title = next((line[2:].strip() for line in lines if line.startswith("# ")), folder.name)
    question = _section(lines, "Question")
    if question is None:
        doc = _script_docstring(folder, lines, studies)
        question = _section(doc.splitlines(), "Question") if doc else None
    if question is None:
        question = _first_paragraph(lines[1:])
    tables = parse_tables(lines)
    with_outcomes = [t for t in tables if t.outcome_column is not None]
    summary = StudySummary(
        folder.name, title, question and _one_line(question), parse_outcomes(lines), with_outcomes, _bullets(held.get("at a glance", []))
    )
    if not summary.has_targets:
        summary.tables = tables[:1]
    return summary


def _study_lines(s: StudySummary, limit: int) -> list[str]:
    out = [f"## [{s.title}]({s.folder}/README.md)", ""]
    if s.question:
        out += [f"**Question.** {s.question}", ""]
    glance = [g for g in s.glance or [] if not _plain(g).startswith("missing")]
    missing = [g for g in s.glance or [] if _plain(g).startswith("missing")]
    if s.has_targets:
        glance.append(f"How well: {s.met} of {s.met + s.missed} targets met; each outcome below with its numbers.")
    out += [f"- {_bold_lead(g)}" for g in glance + missing] + ([""] if glance or missing else [])
    if s.has_targets:
        out += [f"**Against its targets: {s.met} met, {s.missed} missed.**", ""]
        shown = s.outcomes[:limit]
        out += [f"- {o.label}: {_one_line(o.text)}" for o in shown]
        if len(s.outcomes) > limit:
            out.append(f"- … {len(s.outcomes) - limit} more on the [study page]({s.folder}/README.md)")
        if shown:
            out.append("")
    else:
        out += ["No target on its page; key figures:" if s.tables else "No target on its page.", ""]
    for table in s.tables:
        out += _table_lines(table, limit) + [""]
    return out


def _bold_lead(text: str) -> str:
    """``Validated: ...`` with the word before the colon in bold (once)."""
    if text.startswith("**"):
        return text
    return re.sub(r"^([^:*]{1,20}):", r"**\1:**", text)


def _campaign_lines(folder: Path, limit: int) -> list[str]:
    lines = (folder / "summary.md").read_text(encoding="utf-8").splitlines()
    title = next((line[2:].strip() for line in lines if line.startswith("# ")), folder.name)
    out = [f"## [{title}]({folder.name}/summary.md)", ""]
    about = _first_paragraph(lines[1:])
    runs = next((line.strip() for line in lines if line.startswith("Runs:")), None)
    for text in (about, runs):
        if text:
            out += [text, ""]
    out += [f"Links: [summary]({folder.name}/summary.md), [HTML report]({folder.name}/report.html), [table]({folder.name}/runs.csv).", ""]
    if (folder / "report.png").is_file():  # `exleaf campaign report DIR --screenshot`
        out += [
            f"[![the HTML report as a 1280 px browser shows it]({folder.name}/report.png)]({folder.name}/report.html)",
            "",
            f"The HTML report as a 1280 px wide browser shows it (`exleaf campaign report {folder.name} --screenshot`).",
            "",
        ]
    for k, line in enumerate(lines):
        if line.startswith("## Mean metrics"):
            means = parse_tables(lines[k + 1 :])
            if means:
                table = means[0]
                keep = [i for i, h in enumerate(table.header) if h in ("stage", "engine", "solver", "model", "runs") or h.startswith("mean nrmse")]
                small = Table([table.header[i] for i in keep], [[r[i] for i in keep if i < len(r)] for r in table.rows], None)
                out += ["Mean metrics per model:", ""] + _table_lines(small, limit) + [""]
            break
    return out


def _study_order(s: StudySummary):
    """Studies by their number and letter ("Study 00a: ...", "Study 03: ..."), then by folder."""
    number = re.match(r"study\s+(\d+)([a-z]?)\b", s.title, re.IGNORECASE)
    return (int(number.group(1)) if number else 1000, number.group(2).lower() if number else "", s.folder)


def build_results_page(results: Path, studies: Path | None = None, limit: int = 16) -> list[str]:
    """The front page's lines, at most :data:`MAX_LINES` (item lists shortened to fit)."""
    studies = results.parent / "studies" if studies is None else studies
    folders = sorted(p for p in results.iterdir() if p.is_dir())
    summaries = sorted((summarise_study(f, studies) for f in folders if (f / "README.md").is_file()), key=_study_order)
    campaigns = [f for f in folders if (f / "summary.md").is_file()]
    while True:
        lines = [
            "# exleaf results",
            "",
            "Generated by `exleaf studies`; do not edit. One section per study: the question it asks, what "
            "it validated, against what reference, how well (its targets, met or missed, each with the "
            "numbers its page reports) and what is missing. Every figure, with its caption, and every "
            "table are on the study's own page.",
            "",
            'No measured data of the seed\'s springs is available: "rig" means the high-fidelity '
            "leaf-stack model in Exudyn (leaves as beams with friction between them, on their hangers), "
            "whose records stand in for measurements. Architecture: "
            "[docs/architecture.md](../docs/architecture.md).",
            "",
        ]
        if (results / "provenance.json").is_file():
            lines += ["Environment of the run (commit, library versions, BLAS kernel): [provenance.json](provenance.json).", ""]
        lines += ["| study | met | missed |", "|---|---|---|"]
        for s in summaries:
            counts = (str(s.met), str(s.missed)) if s.has_targets else ("–", "–")
            lines.append(f"| [{s.title}]({s.folder}/README.md) | {counts[0]} | {counts[1]} |")
        lines.append("")
        for s in summaries:
            lines += _study_lines(s, limit)
        for folder in campaigns:
            lines += _campaign_lines(folder, limit)
        if len(lines) <= MAX_LINES or limit <= 1:
            return lines
        limit -= 1


def write_results_page(results: Path) -> Path:
    """Write ``results/README.md``, the front page of the study and campaign folders in ``results``."""
    results = Path(results)
    out = results / "README.md"
    atomic_write_text(out, "\n".join(build_results_page(results)) + "\n")
    return out
