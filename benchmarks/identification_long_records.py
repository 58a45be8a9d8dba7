"""Identification cost on a long record (issue 23): a 10-minute random record logged at 1 kHz
(600 001 samples, noisy; :mod:`long_record`), identified by ``exleaf identify`` with every model
kind, beside ``exleaf simulate`` of the same record, each in its own process under
``/usr/bin/time`` (CPU = user + sys, max RSS), in the same session so that the ratios compare
like with like on a shared machine.

    PYTHONPATH=src python benchmarks/identification_long_records.py [--duration 600] \
        [--out benchmarks/identification_long_records.md]
"""

from __future__ import annotations

import argparse
import re
import subprocess
import sys
import tempfile
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
from long_record import long_record, write_csv  # noqa: E402

#: model kinds: (name, identify options)
KINDS = [
    ("EPLS elastic-linear, lines", ["--model", "elastic-linear"]),
    ("EPLS elastic-nonlinear, lines, linear", ["--model", "elastic-nonlinear"]),
    ("EPLS elastic-nonlinear, lines, exponential", ["--model", "elastic-nonlinear", "--transition", "exponential"]),
    ("EPLS elastic-linear, curves", ["--model", "elastic-linear", "--envelope", "curve"]),
    ("EPLS elastic-nonlinear, curves, linear", ["--model", "elastic-nonlinear", "--envelope", "curve"]),
    ("EPLS elastic-nonlinear, curves, exponential", ["--model", "elastic-nonlinear", "--envelope", "curve", "--transition", "exponential"]),
    ("fancher", ["--model", "fancher"]),
    ("exudyn-friction", ["--model", "exudyn-friction"]),
]

#: the issue's figures before this change (another session, the same kind of record)
BEFORE = {"EPLS elastic-linear, lines": "334 s, 474 MB", "EPLS elastic-nonlinear, curves, exponential": "202 s, 951 MB"}


def timed(argv) -> tuple[float, float, str]:
    """``(CPU s, max RSS MB, stderr)`` of one command."""
    r = subprocess.run(["/usr/bin/time", "-f", "TIME %U %S %M", *argv], capture_output=True, text=True)
    m = re.search(r"TIME ([\d.]+) ([\d.]+) (\d+)", r.stderr)
    if r.returncode != 0 or m is None:
        raise RuntimeError(f"{' '.join(argv)} failed: {r.stderr[-2000:]}")
    return float(m[1]) + float(m[2]), int(m[3]) / 1024.0, r.stderr


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--duration", type=float, default=600.0)
    ap.add_argument("--out", help="write the markdown table here too")
    args = ap.parse_args()
    exe = [sys.executable, "-m", "exleaf.cli"]
    with tempfile.TemporaryDirectory() as tmp:
        rec = Path(tmp) / "record.csv"
        t, x, F = long_record(args.duration)
        write_csv(rec, t, x, F)
        rows = []
        for name, opts in KINDS:
            params = Path(tmp) / "params.json"
            cpu_i, rss_i, err = timed([*exe, "identify", str(rec), *opts, "--accept-poor-fit", "-o", str(params)])
            nrmse = re.search(r"NRMSE ([\d.]+) %", err)
            cpu_s, rss_s, _ = timed([*exe, "simulate", str(params), str(rec), "-q", "-o", str(Path(tmp) / "sim.csv")])
            rows.append((name, cpu_i, rss_i, cpu_s, rss_s, nrmse[1] + " %" if nrmse else "-"))
            print(
                f"{name}: identify {cpu_i:.1f} s {rss_i:.0f} MB, simulate {cpu_s:.1f} s {rss_s:.0f} MB, "
                f"ratios {cpu_i / cpu_s:.2f} / {rss_i / rss_s:.2f}",
                flush=True,
            )
    lines = [
        "# Identification of a long record",
        "",
        f"Made by `benchmarks/identification_long_records.py`: a {args.duration:g} s random record of the "
        f"multi-leaf spring's EPLS law at 1 kHz ({x.size} samples, 20 µm and 0.3 % noise; "
        "`benchmarks/long_record.py`), `exleaf identify` of each model kind and `exleaf simulate` of its result "
        "on the same record, each a process of its own (CPU = user + sys, max RSS), on a shared two-core machine.",
        "",
        "| model | samples | identify CPU s | identify RSS MB | simulate CPU s | simulate RSS MB | "
        "CPU ratio | RSS ratio | NRMSE | before (issue 23) |",
        "|---|---|---|---|---|---|---|---|---|---|",
    ]
    for name, ci, ri, cs, rs, nr in rows:
        lines.append(
            f"| {name} | {x.size} | {ci:.1f} | {ri:.0f} | {cs:.1f} | {rs:.0f} | {ci / cs:.2f} | {ri / rs:.2f} | {nr} | {BEFORE.get(name, '')} |"
        )
    text = "\n".join(lines) + "\n"
    print(text)
    if args.out:
        Path(args.out).write_text(text, encoding="utf-8")


if __name__ == "__main__":
    main()
