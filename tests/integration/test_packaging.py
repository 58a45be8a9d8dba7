"""A wheel carries what a normal install needs (``setup.py`` maps the checkout's ``data/``,
``studies/`` and ``campaigns/`` into the package), and an unpacked wheel finds them through
``importlib.resources`` from a folder that is no checkout.  About 10 s: the wheel is built
without build isolation (the ``test`` extra brings a setuptools that needs nothing else)."""

import os
import shutil
import subprocess
import sys
import zipfile
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
SHIPPED = {"data": "exleaf/data", "studies": "exleaf/studies", "campaigns": "exleaf/campaigns"}


def _tracked_files(folder: str) -> list[str]:
    """Files of a shipped folder as the wheel should hold them (caches and ``__init__`` aside)."""
    out = []
    for p in sorted((ROOT / folder).rglob("*")):
        rel = p.relative_to(ROOT / folder)
        if (
            p.is_file()
            and not any(part.startswith(("__pycache__", ".")) for part in rel.parts)
            and p.suffix in (".json", ".csv", ".md", ".toml", ".py")
        ):
            out.append(f"{SHIPPED[folder]}/{rel.as_posix()}")
    return out


@pytest.fixture(scope="module")
def wheel(tmp_path_factory) -> Path:
    """The wheel, built from a copy of the checkout (the build writes ``build/`` beside it)."""
    tmp = tmp_path_factory.mktemp("wheel")
    tree = tmp / "tree"
    tree.mkdir()
    for name in ("src", *SHIPPED):
        shutil.copytree(ROOT / name, tree / name, ignore=shutil.ignore_patterns("__pycache__", "*.egg-info"))
    for name in ("setup.py", "pyproject.toml", "README.md"):
        shutil.copy2(ROOT / name, tree / name)
    r = subprocess.run(
        [sys.executable, "-m", "pip", "wheel", "-q", "--no-deps", "--no-build-isolation", str(tree), "-w", str(tmp / "dist")],
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert r.returncode == 0, r.stderr[-3000:]
    (built,) = (tmp / "dist").glob("exleaf-*.whl")
    return built


@pytest.mark.slow
def test_the_wheel_holds_the_data_the_studies_and_the_campaigns(wheel):
    names = set(zipfile.ZipFile(wheel).namelist())
    for folder in SHIPPED:
        expected = _tracked_files(folder)
        assert expected, folder
        missing = [f for f in expected if f not in names]
        assert not missing, f"not in the wheel: {missing}"
    for must in (
        "exleaf/data/rig/multileaf_normal_outer.csv",
        "exleaf/data/springs/multileaf.json",
        "exleaf/data/params/multileaf_epls.json",
        "exleaf/data/hangers/flat_normal.json",
        "exleaf/data/suspension/multileaf_rig.json",
        "exleaf/data/vehicle/truck_4x2.json",
        "exleaf/data/layouts.json",
        "exleaf/data/examples/displacement_random.csv",
        "exleaf/studies/01_spring_only.py",
        "exleaf/studies/pages/06_vehicle.md",
        "exleaf/campaigns/spring_only.toml",
        "exleaf/paths.py",
        "exleaf/py.typed",
    ):
        assert must in names
    assert not [n for n in names if n.startswith(("data/", "studies/", "campaigns/", "results/", "tests/"))]


@pytest.mark.slow
def test_an_unpacked_wheel_finds_its_folders_outside_any_checkout(wheel, tmp_path):
    site = tmp_path / "site"
    zipfile.ZipFile(wheel).extractall(site)
    elsewhere = tmp_path / "elsewhere"
    elsewhere.mkdir()
    code = (
        "import exleaf.paths as p; "
        "print(p.data_dir()); print(p.studies_dir()); print(p.campaigns_dir()); "
        "print(p.results_dir()); print(p.is_checkout()); "
        "print(p.find_data_file('multileaf', 'springs'))"
    )
    env = {k: v for k, v in os.environ.items() if k not in ("EXLEAF_ROOT", "EXLEAF_RESULTS")}
    env["PYTHONPATH"] = str(site)
    # -S: no site-packages, so the editable install of this test run cannot answer instead
    r = subprocess.run([sys.executable, "-S", "-c", code], cwd=elsewhere, env=env, capture_output=True, text=True, timeout=60)
    assert r.returncode == 0, r.stderr
    data, studies, campaigns, results, checkout, spring = r.stdout.split("\n")[:6]
    pkg = (site / "exleaf").resolve()
    assert Path(data) == pkg / "data" and Path(studies) == pkg / "studies"
    assert Path(campaigns) == pkg / "campaigns"
    assert Path(results) == elsewhere.resolve() / "results"
    assert checkout == "False"
    assert Path(spring) == pkg / "data" / "springs" / "multileaf.json"
