"""The results folder of a campaign: one file per finished run, a manifest, a journal, the table.

Layout of ``RESULTS_DIR``::

    campaign.toml        copy of the campaign file of the last session
    manifest.json        the expanded runs (ids, input columns, dependencies), sensitivities
    runs/<id>.json       one result per finished (or failed) run, written atomically
    journal.log          one line per event: "<session> submit|done|failed|skip <id>"
    sessions.jsonl       one line per completed session: workers, runs, wall time, runs/min
    runs.csv             the table, one row per run (and runs.parquet when pyarrow is there)
    sensitivity.csv      local sensitivities, when the campaign asks for them
    throughput.json      runs per minute at several worker counts, when asked for

A run counts as done when ``runs/<id>.json`` exists: the file appears by an atomic rename
once the run's result is back, so a campaign killed at any instant has only whole result
files, and a restart skips exactly those.
"""

from __future__ import annotations

import io
import json
import math
import os
from pathlib import Path

import numpy as np
import pandas as pd

from ..errors import ExleafError
from ..io import atomic_write_bytes, atomic_write_text, frame_to_csv_text
from ..paths import shown_path
from .expand import Plan, describe
from .tasks import METRICS

#: Columns that differ between two executions of the same run (excluded when comparing tables):
#: the run's cost and where it ran, and a stage's own timing of its solve.
VOLATILE_COLUMNS = ("cost_s", "run_s", "host", "pid", "solve_wall_time_s")

_FIRST = (
    "run_id",
    "task",
    "group",
    "stage",
    "engine",
    "solver",
    "spring",
    "layout",
    "a",
    "b",
    "hangers",
    "signal",
    "record",
    "model",
    "model_source",
    "parameters",
    "factors",
    "status",
    "error",
) + METRICS
_LAST = VOLATILE_COLUMNS


def _clean(obj):
    """JSON-safe: NaN and infinities become None, numpy scalars plain numbers."""
    if isinstance(obj, dict):
        return {str(k): _clean(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [_clean(v) for v in obj]
    if isinstance(obj, (float, np.floating)):
        v = float(obj)
        return v if math.isfinite(v) else None
    if isinstance(obj, np.integer):
        return int(obj)
    if isinstance(obj, np.bool_):
        return bool(obj)
    return obj


class ResultStore:
    """A campaign's results folder (see the module docstring)."""

    def __init__(self, folder):
        self.folder = Path(folder)
        self.runs_dir = self.folder / "runs"

    # -- set-up --------------------------------------------------------------------------------
    def prepare(self, plan: Plan) -> None:
        """Create the folder, refuse one that holds another campaign, write the manifest."""
        if self.folder.exists() and not self.folder.is_dir():
            raise ExleafError(f"results folder {self.folder} is a file")
        manifest = self.folder / "manifest.json"
        if manifest.is_file():
            old = json.loads(manifest.read_text()).get("campaign")
            if old != plan.campaign.name:
                raise ExleafError(f"results folder {self.folder} holds campaign {old!r}, not {plan.campaign.name!r}; choose another -o")
        self.runs_dir.mkdir(parents=True, exist_ok=True)
        for stale in self.runs_dir.glob(".*.tmp"):  # a write interrupted by a kill
            stale.unlink(missing_ok=True)
        atomic_write_text(self.folder / "campaign.toml", plan.campaign.text)
        data = {
            "campaign": plan.campaign.name,
            "description": plan.campaign.description,
            "source": shown_path(plan.campaign.path),
            "runs": [{"id": r.id, "task": r.task, "depends": r.depends, "describe": describe(r)} for r in plan.runs],
            "sensitivities": plan.sensitivities,
            "optimisations": plan.optimisations,
        }
        atomic_write_text(manifest, json.dumps(_clean(data), indent=1) + "\n")

    def manifest(self) -> dict:
        path = self.folder / "manifest.json"
        if not path.is_file():
            raise ExleafError(f"{self.folder} is not a campaign results folder (no manifest.json)")
        return json.loads(path.read_text())

    # -- results -------------------------------------------------------------------------------
    def result_path(self, run_id: str) -> Path:
        return self.runs_dir / f"{run_id}.json"

    def result(self, run_id: str) -> dict | None:
        """The stored result of a run, or None if it has not finished."""
        path = self.result_path(run_id)
        try:
            return json.loads(path.read_text())
        except FileNotFoundError:
            return None

    def save(self, result: dict) -> None:
        atomic_write_text(self.result_path(result["id"]), json.dumps(_clean(result)) + "\n")

    def log(self, session: int, event: str, run_id: str) -> None:
        """Append one journal line (a single ``write`` on an O_APPEND file: whole lines only)."""
        fd = os.open(self.folder / "journal.log", os.O_WRONLY | os.O_APPEND | os.O_CREAT, 0o644)
        try:
            os.write(fd, f"{session} {event} {run_id}\n".encode())
        finally:
            os.close(fd)

    def journal(self) -> list[tuple[int, str, str]]:
        path = self.folder / "journal.log"
        if not path.is_file():
            return []
        out = []
        for line in path.read_text().splitlines():
            parts = line.split()
            if len(parts) == 3:
                out.append((int(parts[0]), parts[1], parts[2]))
        return out

    def next_session(self) -> int:
        return max((s for s, _, _ in self.journal()), default=0) + 1

    def add_session(self, record: dict) -> None:
        path = self.folder / "sessions.jsonl"
        text = path.read_text() if path.is_file() else ""
        atomic_write_text(path, text + json.dumps(_clean(record)) + "\n")

    def sessions(self) -> list[dict]:
        path = self.folder / "sessions.jsonl"
        if not path.is_file():
            return []
        return [json.loads(line) for line in path.read_text().splitlines() if line.strip()]

    def write_json(self, name: str, data) -> Path:
        path = self.folder / name
        atomic_write_text(path, json.dumps(_clean(data), indent=1) + "\n")
        return path

    def read_json(self, name: str):
        path = self.folder / name
        return json.loads(path.read_text()) if path.is_file() else None

    # -- the table -----------------------------------------------------------------------------
    def table(self) -> pd.DataFrame:
        """One row per run of the manifest, in its order: inputs, status, metrics, cost."""
        rows = []
        for entry in self.manifest()["runs"]:
            row = dict(entry["describe"])
            res = self.result(entry["id"])
            if res is None:
                row["status"] = "pending"
            else:
                row["status"] = res["status"]
                row["error"] = res.get("error")
                row.update(res.get("metrics") or {})
                row.update(res.get("row") or {})
                for key in VOLATILE_COLUMNS:
                    row[key] = res.get(key)
            rows.append(row)
        df = pd.DataFrame(rows)
        first = [c for c in _FIRST if c in df.columns]
        last = [c for c in _LAST if c in df.columns]
        middle = sorted(c for c in df.columns if c not in first and c not in last)
        return df[first + middle + last]

    def write_table(self, df: pd.DataFrame) -> list[Path]:
        """``runs.csv`` (and ``runs.parquet`` when pyarrow is importable), atomically."""
        written = [self.folder / "runs.csv"]
        atomic_write_text(written[0], frame_to_csv_text(df))
        try:
            import pyarrow  # noqa: F401
        except ImportError:
            return written
        target = self.folder / "runs.parquet"
        buf = io.BytesIO()
        df.to_parquet(buf, index=False)
        atomic_write_bytes(target, buf.getvalue())
        written.append(target)
        return written
