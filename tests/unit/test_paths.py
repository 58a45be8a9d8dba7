"""Where exleaf finds its data, studies and campaigns, and where results go (``exleaf.paths``).

The shipped folders are found through ``importlib.resources``, for an editable install (this
test run's) as for a wheel; a checkout named by ``EXLEAF_ROOT`` or standing in the current
folder wins; an installed package outside a checkout writes ``./results``.
"""

import importlib.resources
from pathlib import Path

import pytest

import exleaf.paths as paths
from exleaf.errors import ExleafError

ROOT = Path(__file__).resolve().parents[2]


@pytest.fixture
def elsewhere(tmp_path, monkeypatch):
    """An empty current folder, with no checkout named."""
    for name in ("EXLEAF_ROOT", "EXLEAF_RESULTS"):
        monkeypatch.delenv(name, raising=False)
    monkeypatch.chdir(tmp_path)
    return tmp_path


def test_outside_a_checkout_the_shipped_folders_come_through_importlib_resources(elsewhere):
    assert paths.checkout_root() is None
    for folder, package in paths.SHIPPED.items():
        assert paths.shipped_dir(folder) == Path(importlib.resources.files(package))
    assert paths.data_dir() == paths.shipped_dir("data")
    assert (paths.data_dir() / "springs" / "multileaf.json").is_file()
    assert (paths.data_dir() / "rig" / "multileaf_normal_outer.csv").is_file()
    assert sorted(paths.studies_dir().glob("01_*.py"))
    assert (paths.studies_dir() / "pages").is_dir()
    assert (paths.campaigns_dir() / "spring_only.toml").is_file()


def test_an_editable_install_reads_the_checkout_itself(elsewhere):
    if not Path(paths.__file__).resolve().is_relative_to(ROOT / "src"):
        pytest.skip("exleaf is installed from a wheel here (CI's wheel step), not editable from this checkout")
    assert paths.repo_root() == ROOT
    assert paths.data_dir() == ROOT / "data"
    assert paths.is_checkout()
    assert paths.results_dir() == ROOT / "results"
    assert paths.shown_path(ROOT / "data" / "rig" / "x.csv") == "data/rig/x.csv"


def test_a_named_checkout_wins(tmp_path, monkeypatch):
    monkeypatch.delenv("EXLEAF_RESULTS", raising=False)
    monkeypatch.setenv("EXLEAF_ROOT", str(tmp_path))
    assert paths.repo_root() == tmp_path.resolve()
    assert paths.data_dir() == tmp_path.resolve() / "data"
    assert paths.studies_dir() == tmp_path.resolve() / "studies"
    assert paths.results_dir() == tmp_path.resolve() / "results"


def test_the_current_folder_is_a_checkout_when_it_holds_data_and_studies(elsewhere):
    (elsewhere / "data").mkdir()
    assert paths.checkout_root() is None
    (elsewhere / "studies").mkdir()
    assert paths.checkout_root() == elsewhere
    assert paths.data_dir() == elsewhere / "data"


def test_an_installed_package_outside_a_checkout_writes_results_here(elsewhere, monkeypatch):
    installed = elsewhere / "site-packages" / "exleaf"
    for folder in paths.SHIPPED:
        (installed / folder).mkdir(parents=True)
    run_in = elsewhere / "work"
    run_in.mkdir()
    monkeypatch.chdir(run_in)
    monkeypatch.setattr(paths, "__file__", str(installed / "paths.py"))
    monkeypatch.setattr(paths, "shipped_dir", lambda folder: installed / folder)
    assert paths.repo_root() == installed
    assert not paths.is_checkout()
    assert paths.results_dir() == run_in / "results"
    assert paths.shown_path(installed / "data" / "rig" / "x.csv") == "data/rig/x.csv"
    monkeypatch.setenv("EXLEAF_RESULTS", str(elsewhere / "out"))
    assert paths.results_dir() == elsewhere / "out"


def test_an_unknown_shipped_folder_is_refused():
    with pytest.raises(ExleafError, match="not a shipped folder"):
        paths.shipped_dir("results")


def test_src_on_the_path_alone_finds_the_checkout_beside_it(tmp_path):
    """An editable install made before the folders were mapped puts only ``src/`` on the path:
    ``exleaf.data`` is then no package, and the checkout beside ``src/`` serves."""
    import os
    import subprocess
    import sys

    env = {k: v for k, v in os.environ.items() if k not in ("EXLEAF_ROOT", "EXLEAF_RESULTS")}
    env["PYTHONPATH"] = str(ROOT / "src")
    code = "import exleaf.paths as p; print(p.data_dir()); print(p.studies_dir()); print(p.results_dir())"
    r = subprocess.run([sys.executable, "-S", "-c", code], cwd=tmp_path, env=env, capture_output=True, text=True, timeout=60)
    assert r.returncode == 0, r.stderr
    assert r.stdout.split() == [str(ROOT / "data"), str(ROOT / "studies"), str(ROOT / "results")]
