"""Study 08's page from the uncertainty campaigns' report files: the coverage verdict against 85 %
computed right on either side of the target, the front page's count, and the study's registration."""

import importlib.util
from pathlib import Path

import matplotlib.pyplot as plt
import numpy as np
import pandas as pd
import pytest
from test_newcomer import inproc, one_error_line

from exleaf.campaign.uncertainty_leafstack_report import METRICS as STACK_METRICS
from exleaf.campaign.uncertainty_leafstack_report import leafstack_outputs
from exleaf.campaign.uncertainty_report import uncertainty_outputs
from exleaf.experiments.uncertainty_study import Config, coverage, run
from exleaf.studykit.report import build_results_page, summarise_study
from exleaf.studykit.uncertainty import STAMP, clear_stale, code_stamp, import_closure

ROOT = Path(__file__).resolve().parents[2]
ROADS = ["ISO-A 10 m/s", "ISO-A 20 m/s", "ISO-B 10 m/s", "ISO-B 20 m/s"]
TRUCK_METRICS = ["a_w", "a_v", "del_front_left_front", "stress_max_front", "damage_front"]
BASE = {"a_w": 0.5, "a_v": 0.9, "del_front_left_front": 5e3, "stress_max_front": 6e8, "damage_front": 1e-8}
STACK_BASE = {"a_w": 0.4, "del_seat_force": 3e3, "del_front_vertical": 2e3, "del_rear_vertical": 2.2e3, "peak_seat_force": 2e4}


def campaign_table(stage, metrics, base, reference, outside):
    """Synthetic finished runs of a stage: 8 draws of EPLS (±1 % around nominal), the laws EPLS,
    Masing (+3 %), Fancher (−3 %) and the reference at nominal, except on the ``outside``
    (road, metric) cells, where it is 50 % above (far outside every band)."""
    rows = []
    for road in ROADS:
        scale = 1.0 + 0.1 * ROADS.index(road)
        for i, z in enumerate(np.linspace(-1.0, 1.0, 8)):
            rows.append({"source": "parameters", "law": "epls", "draw": i, "road": road, **{m: base[m] * scale * (1 + 0.01 * z) for m in metrics}})
        for law, f in (("epls", 1.0), ("masing", 1.03), ("fancher", 0.97)):
            rows.append({"source": "law", "law": law, "road": road, **{m: base[m] * scale * f for m in metrics}})
        src = "leafstack" if reference == "leafstack" else "law"
        rows.append({"source": src, "law": reference, "road": road, **{m: base[m] * scale * (1.5 if (road, m) in outside else 1.0) for m in metrics}})
    df = pd.DataFrame(rows)
    return df.assign(stage=stage, status="ok", admitted=True)


def campaign_folders(tmp_path, stack_outside, heldout_outside=()):
    truck, stack, held = tmp_path / "campaign_truck", tmp_path / "campaign_leafstack", tmp_path / "campaign_leafstack_heldout"
    for folder, write, table in (
        (truck, uncertainty_outputs, campaign_table("uncertainty", TRUCK_METRICS, BASE, "epls_variable", set())),
        (stack, leafstack_outputs, campaign_table("uncertainty-leafstack", list(STACK_METRICS), STACK_BASE, "leafstack", stack_outside)),
        (held, leafstack_outputs, campaign_table("uncertainty-leafstack", list(STACK_METRICS), STACK_BASE, "leafstack", set(heldout_outside))),
    ):
        folder.mkdir()
        for _, _, fig in write(folder, table)[1]:
            plt.close(fig)
    return truck, stack, held


def load_study():
    spec = importlib.util.spec_from_file_location("study08", ROOT / "studies" / "08_uncertainty.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def labelled_figure(*_):
    fig, ax = plt.subplots()
    ax.plot([0, 1], [0, 1], label="band")
    ax.set(xlabel="ISO 8608 road class, speed [m/s]", ylabel="vs nominal [%]")
    ax.legend()
    return fig


@pytest.mark.parametrize(("n_outside", "share", "outcome"), [(3, 0.85, "met"), (4, 0.80, "**missed**")])
def test_the_page_judges_the_leaf_stack_coverage_against_85_percent(tmp_path, monkeypatch, n_outside, share, outcome):
    cells = [(road, m) for m in STACK_METRICS for road in ROADS][:n_outside]  # 20 roads x metrics in all
    held_cells = [(road, m) for m in STACK_METRICS for road in ROADS][-4:]  # held out: 80 %, missed
    truck, stack, held = campaign_folders(tmp_path, set(cells), held_cells)
    result = run(Config(truck=str(truck), leafstack=str(stack), leafstack_heldout=str(held)))
    cover = result.metrics["leafstack"]["coverage"]
    assert (cover["cases"], cover["inside"]) == (20, 20 - n_outside)
    assert cover["share"] == pytest.approx(share) and cover["met"] is (outcome == "met")
    assert sorted(cover["outside"]) == sorted(f"{m} on {road}" for road, m in cells)
    assert result.metrics["truck"]["coverage"]["share"] == 1.0  # the reference sits at nominal everywhere
    # the parameter band (±1 %) misses every cell the laws (±3 %) do not cover: nominal sits at its median
    assert cover["share_parameters"] == pytest.approx(share)
    assert result.metrics["leafstack_heldout"]["coverage"]["inside"] == 16

    study = load_study()
    folders = {"truck": truck, "leafstack": stack, "leafstack_heldout": held}
    ran = {n: {"folder": f, "runs": 44, "executed": 0, "wall_time_s": 0.1} for n, f in folders.items()}
    monkeypatch.setattr(study, "run_campaigns", lambda folder, *a, **k: ran)
    monkeypatch.setattr(study, "figure", labelled_figure)
    results = tmp_path / "results"
    results.mkdir()
    assert study.main(["--out", str(results / "uncertainty")]) == 0
    page = (results / "uncertainty" / "README.md").read_text(encoding="utf-8")
    assert f"on {20 - n_outside} of 20 roads × metrics ({100 * share:.0f} %;" in page
    assert f"→ target ≥ 85 % {outcome}." in page
    # the held-out window's own verdict line (80 %: missed) and whether the first window's verdict carries over
    held_line = "- Leaf stack, held out (3 s from 10 s into each drive, a window not looked at while the corner was built): "
    assert held_line + "inside the total 5–95 % band on 16 of 20 roads × metrics (80 %;" in page
    assert (
        "on the other side of the 85 % mark than on the first seconds (below against at or above)."
        if outcome == "met"
        else "on the same side of the 85 % mark as on the first seconds (below against below), so it carries over"
    ) in page
    assert "| inside, first | deviation, first [%] |" in page and "| 4 of 4 |" in page and "| 0 of 4 |" in page
    assert "**no caption**" not in page and "](uncertainty_leafstack.png)" in page and "](uncertainty_truck.png)" in page
    summary = summarise_study(results / "uncertainty", ROOT / "studies")
    assert (summary.met, summary.missed) == ((2, 1) if outcome == "met" else (1, 2))
    front = "\n".join(build_results_page(results, ROOT / "studies"))
    assert f"| [{summary.title}](uncertainty/README.md) | {summary.met} | {summary.missed} |" in front
    assert summary.title.startswith("Study 08")


def test_coverage_counts_only_rows_with_a_reference_value():
    bands = pd.DataFrame(
        {
            "road": ["a", "a", "b"],
            "metric": ["x", "y", "x"],
            "reference_value": [1.0, np.nan, 2.0],
            "inside": [True, False, False],
            "inside_parameters": [False, False, False],
        }
    )
    c = coverage(bands, 0.5)
    assert (c["cases"], c["inside"], c["share"], c["met"]) == (2, 1, 0.5, True)
    assert c["by_metric"] == {"x": 0.5} and c["outside"] == ["x on b"]


def test_the_stamp_covers_the_stages_import_closure():
    closure = import_closure()
    for module in ("exleaf.experiments.uncertainty", "exleaf.fit.covariance", "exleaf.analysis.spread", "exleaf.exudyn.vehicle", "exleaf"):
        assert module in closure
    assert "exleaf.studykit.uncertainty" not in closure and "exleaf.campaign.runner" not in closure
    assert code_stamp() == code_stamp() and len(code_stamp()) == 64


def test_runs_made_by_other_code_are_dropped_and_runs_of_this_code_kept(tmp_path):
    folder = tmp_path / "campaign_truck"
    (folder / "runs").mkdir(parents=True)
    (folder / "runs" / "a.json").write_text("{}")
    assert clear_stale(folder, "new") and not (folder / "runs").exists()  # no stamp: made by unknown code
    (folder / "runs").mkdir()
    (folder / "runs" / "a.json").write_text("{}")
    assert not clear_stale(folder, "new") and (folder / "runs" / "a.json").is_file()
    assert clear_stale(folder, "newer") and not (folder / "runs").exists()
    assert '"newer"' in (folder / STAMP).read_text()


def test_studies_list_has_08_and_a_data_folder_gets_one_line(tmp_path):
    r = inproc("studies", "--list")
    assert r.returncode == 0 and "08_uncertainty" in r.stdout.split()
    mine = tmp_path / "mine"
    mine.mkdir()
    assert "needs the shipped truck" in one_error_line(inproc("studies", "--data", mine, "--only", "08"))
