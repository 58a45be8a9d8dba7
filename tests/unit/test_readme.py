"""The README's "Using it" works as pasted: its cheap shell commands and its Python snippet run in a
fresh folder that holds only the checkout's ``data/`` (identify and simulate with the core engine:
no Exudyn)."""

import re
import shlex
import subprocess
import sys
from pathlib import Path

import pandas as pd
import pytest

ROOT = Path(__file__).resolve().parents[2]
README = (ROOT / "README.md").read_text()
USING = README[README.index("## Using it") : README.index("\n## ", README.index("## Using it") + 1)]
#: Sub-commands cheap enough to run here (seconds, no Exudyn).
CHEAP = ("identify", "envelope", "simulate")
#: The README's commands write into this folder, which .gitignore covers.
OUTPUT_MKDIR = "mkdir -p out"


def blocks(text: str, language: str) -> list[str]:
    return re.findall(rf"```{language}\n(.*?)```", text, flags=re.S)


def shell_commands(text: str) -> list[list[str]]:
    """The exleaf commands of the bash blocks, continuation lines joined, as argument lists
    (the ``mkdir -p out`` that makes their output folder left out)."""
    commands = []
    for block in blocks(text, "bash"):
        for line in block.replace("\\\n", " ").splitlines():
            if line.strip() and not line.lstrip().startswith("#") and line.strip() != OUTPUT_MKDIR:
                commands.append(shlex.split(line))
    return commands


def test_readme_keeps_the_two_set_up_commands():
    setup = README[README.index("## Set-up") : README.index("## Using it")]
    assert [b.strip() for b in blocks(setup, "bash")] == [
        "python3 -m venv .venv && .venv/bin/pip install -e . && .venv/bin/exleaf studies",
        "python3 -m venv .venv && .venv/bin/pip install -q -e '.[test]' && .venv/bin/python -m pytest -q -n auto --dist worksteal",
    ]


def test_every_readme_command_names_the_environment_and_existing_inputs():
    commands = shell_commands(USING)
    assert len(commands) >= 8
    for argv in commands:
        assert argv[0] == ".venv/bin/exleaf", argv  # works as pasted after the set-up line
        for arg in argv[2:]:
            if arg.startswith(("data/", "campaigns/")):
                assert (ROOT / arg).is_file(), f"{arg} named in the README does not exist"


def test_every_readme_command_writes_into_the_ignored_out_folder():
    assert OUTPUT_MKDIR in blocks(USING, "bash")[0].splitlines()[0]
    assert "out/" in (ROOT / ".gitignore").read_text().split()
    outputs = []
    for argv in shell_commands(USING):
        for option, value in zip(argv, argv[1:]):
            if option in ("-o", "--output", "--report"):
                outputs.append(value)
    assert len(outputs) >= 9
    assert all(v.startswith("out/") for v in outputs if not v.startswith("campaign-results")), outputs


@pytest.fixture
def fresh_folder(tmp_path):
    (tmp_path / "data").symlink_to(ROOT / "data")
    (tmp_path / "out").mkdir()
    return tmp_path


@pytest.mark.slow
def test_readme_commands_and_python_snippet_run_as_written(fresh_folder, monkeypatch, capsys):
    """The commands run in this process (the console script's ``exleaf.cli.main``, in the fresh
    folder; the console script itself: ``test_cli.py``), the snippet in a new interpreter."""
    from exleaf.cli import main

    monkeypatch.chdir(fresh_folder)
    ran = []
    for argv in shell_commands(USING):
        if argv[1] not in CHEAP or "--engine" in argv:
            continue
        rc = main(argv[1:])
        assert rc == 0, f"{shlex.join(argv)}: {capsys.readouterr().err}"
        ran.append(argv[1])
    assert ran.count("identify") >= 1 and ran.count("simulate") >= 2
    predicted = pd.read_csv(fresh_folder / "out" / "predicted.csv")
    example = pd.read_csv(ROOT / "data" / "examples" / "displacement_random.csv")
    assert list(predicted.columns) == [*example.columns, "force_predicted"]
    assert (predicted["force_predicted"] < 0).mean() > 0.9  # compression negative

    (snippet,) = blocks(USING, "python")
    r = subprocess.run([sys.executable, "-c", snippet], cwd=fresh_folder, capture_output=True, text=True, timeout=300)
    assert r.returncode == 0, r.stderr
    assert r.stdout.startswith("EPLS: peak compression ")  # read the file identify wrote


@pytest.mark.slow  # a subprocess that compiles the network's kernels: about 10 s
def test_the_python_snippet_runs_on_a_network_file_too(fresh_folder):
    """ "any model file": the snippet once read ``law.params``, which a network has not."""
    import numpy as np

    from exleaf.laws.network import VelocityNetwork
    from exleaf.laws.network_files import save_network
    from exleaf.laws.network_mlp import MLP, n_parameters

    sizes = (2, 6, 1)
    net = MLP(sizes, np.random.default_rng(0).normal(0, 0.8, n_parameters(sizes)), [-0.12, -0.05], [0.0, 0.05], -1e5, 0.0)
    save_network(VelocityNetwork(net), fresh_folder / "out" / "multileaf.json")
    (snippet,) = blocks(USING, "python")
    r = subprocess.run([sys.executable, "-c", snippet], cwd=fresh_folder, capture_output=True, text=True, timeout=120)
    assert r.returncode == 0, r.stderr
    assert r.stdout.startswith("VelocityNetwork: peak compression ")


def test_example_input_is_what_its_script_writes(tmp_path):
    """The example inputs in ``data/examples`` are reproducible from ``make_examples.py``."""
    script = (ROOT / "data" / "examples" / "make_examples.py").read_text()
    copy = tmp_path / "examples" / "make_examples.py"
    copy.parent.mkdir()
    copy.write_text(script.replace('HERE.parent / "springs"', f'Path({str(ROOT / "data")!r}) / "springs"'))
    subprocess.run([sys.executable, str(copy)], check=True, timeout=120)
    for name in ("displacement_random.csv", "curves_progressive.csv"):
        assert (tmp_path / "examples" / name).read_text() == (ROOT / "data" / "examples" / name).read_text()
