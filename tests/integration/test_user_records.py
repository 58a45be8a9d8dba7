"""A user's own records end to end (issue 24 items 1-2): what a --data folder serves, and a
user's numbers refused where they enter when they look like mm, kN or compression positive."""

import json
import shutil
import subprocess
import sys
from pathlib import Path

import pandas as pd
import pytest
from test_newcomer import inproc, one_error_line

ROOT = Path(__file__).resolve().parents[2]
RIG = ROOT / "data" / "rig"
PARAMS = ROOT / "data" / "params" / "multileaf_epls.json"
INPUT = ROOT / "data" / "examples" / "displacement_random.csv"
SIX = [f"{s}_normal_{sig}.csv" for s in ("multileaf", "parabolic") for sig in ("outer", "signal1", "random")]


def exleaf(*args, cwd, timeout=120):
    return subprocess.run([sys.executable, "-m", "exleaf.cli", *map(str, args)], capture_output=True, text=True, cwd=cwd, timeout=timeout)


@pytest.fixture
def six(tmp_path):
    data = tmp_path / "mine"
    data.mkdir()
    for name in SIX:
        shutil.copy(RIG / name, data)
    return data


def record(tmp_path, name, scale_x=1.0, scale_F=1.0):
    df = pd.read_csv(RIG / "multileaf_normal_outer.csv")[["time", "displacement", "force"]]
    df["displacement"] *= scale_x
    df["force"] *= scale_F
    path = tmp_path / name
    df.to_csv(path, index=False)
    return path


def test_the_six_readme_records_list_what_runs_and_what_each_skipped_study_needs(six, tmp_path):
    r = inproc("studies", "--data", six, "--list")
    assert r.returncode == 0, r.stderr
    assert r.stdout.split() == ["00_identification", "01_spring_only", "04_neural_network"]
    skipped = [line for line in r.stderr.splitlines() if line.startswith("exleaf: skipped ")]
    assert len(skipped) == 6 and "Traceback" not in r.stderr
    assert any("08_uncertainty: needs the shipped truck" in s for s in skipped)
    (line02,) = [s for s in skipped if "02_loaded_length" in s]
    assert "multileaf_min_outer.csv" in line02 and "parabolic_min_outer.csv" in line02


def test_only_a_study_the_folder_cannot_serve_is_one_line_and_writes_nothing(six, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    r = inproc("studies", "--data", six, "--only", "02_loaded_length")
    line = one_error_line(r)
    assert "02_loaded_length" in line and "multileaf_min_outer.csv" in line
    assert r.stdout == "" and not (tmp_path / "results-mine").exists()
    assert "reads no records" in one_error_line(inproc("studies", "--data", six, "--only", "05"))


@pytest.mark.slow
def test_studies_on_the_six_records_run_what_they_serve_and_exit_0(six, tmp_path):
    r = exleaf("studies", "--data", six, "--only", "00_identification", "--out", tmp_path / "out", "-q", cwd=tmp_path, timeout=600)
    assert r.returncode == 0, r.stderr
    assert (tmp_path / "out" / "identification" / "metrics.json").is_file()


@pytest.mark.parametrize("scale_x, scale_F, words", [(1000.0, 1.0, "likely in mm"), (-1.0, -1.0, "flipped"), (1.0, 1e-3, "likely in kN")])
def test_identify_refuses_a_record_in_mm_kn_or_with_flipped_signs(tmp_path, scale_x, scale_F, words):
    rec = record(tmp_path, "r.csv", scale_x, scale_F)
    out = tmp_path / "p.json"
    line = one_error_line(inproc("identify", rec, "--model", "elastic-linear", "-q", "-o", out))
    assert words in line and "--accept-unusual" in line and not out.exists()
    r = inproc("identify", rec, "--model", "elastic-linear", "-q", "-o", out, "--accept-unusual", "--accept-poor-fit")
    assert r.returncode == 0 and out.is_file()


def test_simulate_takes_layout_names_and_refuses_mm_or_absurd_layouts(tmp_path):
    out = tmp_path / "o.csv"
    assert inproc("simulate", PARAMS, INPUT, "--layout", "pos1", "-o", out).returncode == 0
    for layout in ("430,398", "1e6,1e6"):
        line = one_error_line(inproc("simulate", PARAMS, INPUT, "--layout", layout, "-o", tmp_path / "x.csv"))
        assert "outside the 0.05..2 m" in line
    assert "likely in mm" in one_error_line(inproc("simulate", PARAMS, INPUT, "--layout", "430,398"))
    shown = pd.read_csv(INPUT)
    shown["displacement"] *= 1000
    shown.to_csv(tmp_path / "mm.csv", index=False)
    assert "likely in mm" in one_error_line(inproc("simulate", PARAMS, tmp_path / "mm.csv"))


def test_simulate_q_silences_its_warnings(tmp_path):
    d = json.loads(PARAMS.read_text())
    d["fit"] = {"identified_range": {"displacement": [-0.05, -0.02], "force": [-30e3, -10e3]}}
    params = tmp_path / "p.json"
    params.write_text(json.dumps(d))
    loud = inproc("simulate", params, RIG / "multileaf_normal_outer.csv", "-o", tmp_path / "a.csv")
    quiet = inproc("simulate", params, RIG / "multileaf_normal_outer.csv", "-o", tmp_path / "b.csv", "-q")
    assert "exleaf: warning:" in loud.stderr and quiet.returncode == 0 and quiet.stderr == ""


def test_a_string_where_a_number_belongs_in_a_parameter_file_is_refused(tmp_path):
    d = json.loads(PARAMS.read_text())
    d["k"] = "1.3e6"
    params = tmp_path / "p.json"
    params.write_text(json.dumps(d))
    line = one_error_line(inproc("simulate", params, INPUT, "-o", tmp_path / "o.csv"))
    assert "k must be a number" in line and "'1.3e6'" in line


def test_envelope_and_train_check_their_records_too(tmp_path):
    curves = pd.read_csv(ROOT / "data" / "examples" / "curves_progressive.csv")
    curves[["loading_force", "unloading_force"]] /= 1000
    curves.to_csv(tmp_path / "kN.csv", index=False)
    assert "in kN" in one_error_line(inproc("envelope", tmp_path / "kN.csv", "-k", "2.5e6"))
    assert "N/mm" in one_error_line(inproc("envelope", ROOT / "data" / "examples" / "curves_progressive.csv", "-k", "2500"))
    rec = record(tmp_path, "flipped.csv", -1.0, -1.0)
    assert "flipped" in one_error_line(inproc("train", rec, "-o", tmp_path / "n.json"))


@pytest.mark.slow  # a subprocess: about 5 s
def test_a_closed_pipe_ends_quietly(tmp_path):
    r = subprocess.run(f"{sys.executable} -m exleaf.cli studies --list | true", shell=True, cwd=tmp_path, capture_output=True, text=True, timeout=60)
    assert "Traceback" not in r.stderr and "BrokenPipe" not in r.stderr


@pytest.mark.slow  # imports every experiment (Exudyn): about 5 s
def test_the_declared_needs_follow_the_experiments_default_configs():
    """NEEDS is a literal read without importing the experiment; it must name what its Config reads."""
    from exleaf.experiments import hanger, identification, layouts, networks, spring_only
    from exleaf.experiments.networks.records import BASE_RECORDS
    from exleaf.geometry.rig_layouts import load_layouts
    from exleaf.studykit.needs import needs_of

    def needs(stem):
        return needs_of(ROOT / "studies" / f"{stem}.py")

    c = spring_only.Config()
    assert set(needs("01_spring_only").all) == {f"{s}_{c.layout}_{sig}" for s, _ in c.cases for sig in c.signals}
    c = hanger.Config()
    assert set(needs("03_hanger").all) == {hanger.record_name(s, r) for s in c.springs for r, _ in c.hanger_files}
    assert tuple(needs("03_hanger").columns) == hanger.RIG_COLUMNS
    c = networks.Config()
    assert set(needs("04_neural_network").all) == {f"{c.spring}_{n}" for n in BASE_RECORDS}
    c = identification.Config()
    assert {g for group in needs("00_identification").any for g in group} == {
        f"{s}_normal_{sig}" for s in c.rig_springs for sig in ("outer", "random")
    }
    c, n02 = layouts.Config(), needs("02_loaded_length")
    springs = {s for s, _ in c.cases}
    assert set(n02.all) == {f"{s}_{lay}_{c.signal}" for s in springs for lay in {c.reference, *c.calibration}}
    every = {f"{s}_{lay}_{c.signal}" for s in springs for lay in load_layouts()}
    assert set(n02.all) | {g for group in n02.any for g in group} | set(n02.optional) == every
