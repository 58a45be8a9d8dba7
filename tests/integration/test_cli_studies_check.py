"""``exleaf studies --check --against DIR``: the committed results against a copy, without rerunning."""

import contextlib
import io
import json
import re
import shutil
from pathlib import Path

import pytest

from exleaf.cli import main
from exleaf.reproduce.provenance import collect, write_provenance

ROOT = Path(__file__).resolve().parents[2]


def exleaf(*args):
    out, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        rc = main(list(args))
    return rc, out.getvalue(), err.getvalue()


@pytest.fixture
def copy(tmp_path):
    """The committed pages and metrics (no figures, no CSV), copied."""
    dest = tmp_path / "results"
    for path in (ROOT / "results").glob("*/*"):
        if path.name in ("README.md", "metrics.json"):
            (dest / path.parent.name).mkdir(parents=True, exist_ok=True)
            shutil.copy(path, dest / path.parent.name / path.name)
    return dest


def test_the_committed_results_against_their_copy_are_clean(copy):
    rc, out, err = exleaf("studies", "--check", "--against", str(copy))
    assert rc == 0, err
    assert out.startswith("committed: results: ")
    assert re.search(r"^0 of \d{4,} numbers beyond tolerance, 0 verdicts changed$", out, re.M)


@pytest.mark.slow
def test_a_moved_number_is_listed_and_fails_only_with_strict(copy):
    path = copy / "spring_only" / "metrics.json"
    metrics = json.loads(path.read_text())
    case = next(iter(metrics["multileaf"].values()))
    record = next(iter(case.values()))
    record["nrmse"] *= 1.01
    path.write_text(json.dumps(metrics))
    rc, out, _ = exleaf("studies", "--check", "--against", str(copy))
    assert rc == 0
    assert re.search(r"spring_only/metrics\.json\s+multileaf/\S+/\S+/nrmse\s.*\+1\.00e-02", out)
    assert re.search(r"^1 of \d+ numbers beyond tolerance, 0 verdicts changed$", out, re.M)
    assert exleaf("studies", "--check", "--against", str(copy), "--strict")[0] == 1
    assert exleaf("studies", "--check", "--against", str(copy), "--rel-tol", "0.02", "--strict")[0] == 0


def test_a_verdict_flip_fails_and_comes_first(copy):
    page = copy / "spring_only" / "README.md"
    text = page.read_text()
    flipped = re.sub(r"\bmet\b", "**missed**", text, count=1)
    assert flipped != text
    page.write_text(flipped)
    rc, out, _ = exleaf("studies", "--check", "--against", str(copy))
    assert rc == 1
    verdicts = out.index("Verdict changes (")
    assert out.index("spring_only", verdicts) < out.index("Numbers beyond tolerance")
    assert re.search(r"^0 of \d+ numbers beyond tolerance, [1-9]\d* verdicts? changed$", out, re.M)


def test_the_provenance_of_both_sides_is_printed(copy):
    write_provenance(copy, collect(ROOT))
    rc, out, _ = exleaf("studies", "--check", "--against", str(copy))
    assert rc == 0
    new = out.splitlines()[1]
    assert new.startswith("new:") and "numpy=" in new and "BLAS: " in new


@pytest.mark.parametrize(
    "args, message",
    [
        (["--check", "--against", "no-such-folder"], "no such folder"),
        (["--strict"], "only with --check"),
        (["--check", "--data", "data/rig"], "drop --data"),
        (["--check", "--against", ".", "--only", "01"], "do not apply"),
        (["--check", "--against", ".", "--rel-tol", "-1"], "relative tolerance"),
    ],
)
def test_bad_check_options_are_one_line_errors(args, message):
    rc, out, err = exleaf("studies", *args)
    assert rc == 2 and message in err and err.count("\n") == 1 and "Traceback" not in err
