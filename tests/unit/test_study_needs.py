"""What a --data folder serves (exleaf.studykit.needs): read from the declarations, no study runs."""

import shutil
from pathlib import Path

import pytest

from exleaf.errors import ExleafError
from exleaf.studykit.needs import Needs, expand, lacking, needs_of, plan, records_used, studies_for_folder

ROOT = Path(__file__).resolve().parents[2]
RIG = ROOT / "data" / "rig"
STUDIES = sorted((ROOT / "studies").glob("[0-9][0-9]_*.py"))
SIX = [f"{s}_normal_{sig}" for s in ("multileaf", "parabolic") for sig in ("outer", "signal1", "random")]


def folder_with(tmp_path, names):
    data = tmp_path / "records"
    data.mkdir()
    for n in names:
        shutil.copy(RIG / f"{n}.csv", data)
    return data


def test_expand_spells_out_every_brace_alternative_in_order():
    assert expand("a_{x,y}_{1,2}") == ["a_x_1", "a_x_2", "a_y_1", "a_y_2"]
    assert expand("plain") == ["plain"]


def test_every_study_declares_what_it_reads():
    needs = {s.stem: needs_of(s) for s in STUDIES}
    assert set(needs["01_spring_only"].all) == set(SIX)
    assert set(needs["04_neural_network"].all) == {n for n in SIX if n.startswith("multileaf")}
    assert "multileaf_min_outer" in needs["02_loaded_length"].all
    assert "front_contact_x" in needs["03_hanger"].columns
    assert not needs["05_simplified_suspension"].reads and not needs["06_vehicle"].reads
    for stem, n in needs.items():  # every record a study reads is in data/rig: the built-in data serves it
        assert lacking(n, RIG) is None or not n.reads or stem == "03_hanger", (stem, lacking(n, RIG))


def test_the_readmes_six_records_serve_00_01_04_and_name_what_the_others_need(tmp_path):
    data = folder_with(tmp_path, SIX)
    served, skipped = plan(STUDIES, data)
    assert [s.stem for s in served] == ["00_identification", "01_spring_only", "04_neural_network"]
    assert "multileaf_min_outer.csv" in skipped["02_loaded_length"]
    assert "parabolic_normal_outer_R50.csv" in skipped["03_hanger"]
    assert "reads no records" in skipped["06_vehicle"]


def test_only_a_study_the_folder_cannot_serve_is_one_line_naming_its_files(tmp_path):
    data = folder_with(tmp_path, SIX)
    two = [s for s in STUDIES if s.stem == "02_loaded_length"]
    with pytest.raises(ExleafError) as e:
        studies_for_folder(two, data, named=True)
    assert "\n" not in str(e.value) and "02_loaded_length" in str(e.value) and "min_outer.csv" in str(e.value)
    (tmp_path / "e").mkdir()
    with pytest.raises(ExleafError, match="serves none"):
        studies_for_folder(STUDIES, folder_with(tmp_path / "e", []), named=False)
    with pytest.raises(ExleafError, match="no such folder"):
        studies_for_folder(STUDIES, tmp_path / "nowhere", named=False)


def test_a_study_02_folder_without_a_third_multileaf_layout_is_not_served(tmp_path):
    """The crash of the issue: the normal layouts alone (or with min) gave study 02 nothing to judge."""
    n02 = needs_of(ROOT / "studies" / "02_loaded_length.py")
    base = [f"{s}_{lay}_outer" for s in ("multileaf", "parabolic") for lay in ("normal", "min")]
    data = folder_with(tmp_path, base)
    assert "one of multileaf_pos1_outer.csv" in lacking(n02, data)
    shutil.copy(RIG / "multileaf_pos3_outer.csv", data)
    shutil.copy(RIG / "parabolic_pos2_outer.csv", data)
    assert lacking(n02, data) is None
    assert set(records_used(n02, data)) == set(base) | {"multileaf_pos3_outer", "parabolic_pos2_outer"}


def test_records_of_served_studies_are_checked_for_plausibility(tmp_path):
    import pandas as pd

    data = folder_with(tmp_path, SIX)
    df = pd.read_csv(data / "multileaf_normal_signal1.csv")
    df["displacement"] *= 1000
    df.to_csv(data / "multileaf_normal_signal1.csv", index=False)
    with pytest.raises(ExleafError, match="multileaf_normal_signal1.csv: displacement .* mm"):
        studies_for_folder(STUDIES, data, named=False)
    served, _ = studies_for_folder(STUDIES, data, named=False, accept_unusual=True)
    assert served


def test_a_bad_declaration_is_refused(tmp_path):
    with pytest.raises(ExleafError, match="keys"):
        Needs.from_declaration({"every": ["a"]})
    study = tmp_path / "09_x.py"
    study.write_text("NEEDS = dict(all=['a'])\n")
    with pytest.raises(ExleafError, match="literal"):
        needs_of(study)
    study.write_text("from exleaf.experiments import bench\n")
    assert not needs_of(study).reads
