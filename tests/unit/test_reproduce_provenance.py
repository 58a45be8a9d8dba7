"""The provenance record of a studies run: what it names, and its file."""

import json
import platform
import re
from pathlib import Path

from exleaf.reproduce.provenance import PROVENANCE_FILE, RECORDED_PACKAGES, collect, describe, read_provenance, write_provenance

ROOT = Path(__file__).resolve().parents[2]


def test_the_record_names_commit_python_libraries_and_blas():
    record = collect(ROOT, environment={"OPENBLAS_CORETYPE": "Haswell"})
    ex = record["exleaf"]
    assert ex["version"]
    if (ROOT / ".git").exists():
        assert re.fullmatch(r"[0-9a-f]{40}", ex["commit"]) and isinstance(ex["dirty"], bool)
    assert record["python"] == platform.python_version()
    assert set(record["packages"]) == set(RECORDED_PACKAGES) and record["packages"]["numpy"]
    assert record["environment"]["OPENBLAS_CORETYPE"] == "Haswell"
    assert record["environment"]["OPENBLAS_NUM_THREADS"] is None
    assert record["blas"], "numpy's BLAS library was not found"
    assert all({"internal_api", "version", "architecture"} <= set(b) for b in record["blas"])
    assert "OPENBLAS_CORETYPE=Haswell" in describe(record) and "numpy=" in describe(record)


def test_outside_a_checkout_the_package_version_names_exleaf(tmp_path):
    ex = collect(tmp_path)["exleaf"]
    assert ex["commit"] is None and ex["dirty"] is None and ex["version"]


def test_written_through_a_rename_and_read_back(tmp_path):
    record = collect(ROOT)
    out = write_provenance(tmp_path, record)
    assert out == tmp_path / PROVENANCE_FILE
    assert json.loads(out.read_text()) == record
    assert read_provenance(tmp_path) == record
    assert [p.name for p in tmp_path.iterdir()] == [PROVENANCE_FILE]  # no temporary file left
    assert read_provenance(tmp_path / "none") is None and describe(None) == "no provenance recorded"


def test_the_front_page_names_the_provenance_file_only_when_there_is_one(tmp_path):
    from exleaf.studykit.report import build_results_page

    assert not any("provenance.json" in line for line in build_results_page(tmp_path, tmp_path))
    write_provenance(tmp_path, collect(ROOT))
    assert sum("[provenance.json](provenance.json)" in line for line in build_results_page(tmp_path, tmp_path)) == 1
