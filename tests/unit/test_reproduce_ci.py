"""CI runs the README's test command verbatim, then the linter, the docs, the suite on
requirements-lock.txt and on the installed wheel; the lock pins every declared dependency."""

import re
import subprocess
import sys
from pathlib import Path

if sys.version_info >= (3, 11):
    import tomllib
else:
    import tomli as tomllib

ROOT = Path(__file__).resolve().parents[2]
CI = (ROOT / ".ci" / "run").read_text()
README = (ROOT / "README.md").read_text()
LOCK = (ROOT / "requirements-lock.txt").read_text().splitlines()


def _name(requirement: str) -> str:
    return re.split(r"[\s<>=!~;\[]", requirement, maxsplit=1)[0].lower().replace("_", "-")


def test_ci_runs_the_readme_test_command_verbatim_then_the_lock():
    setup = README[README.index("## Set-up") : README.index("## Using it")]
    test_command = re.findall(r"```bash\n(.*?)```", setup, flags=re.S)[1].strip()
    lines = CI.splitlines()
    first = next(i for i, line in enumerate(lines) if line.startswith(test_command))
    lock = next(i for i, line in enumerate(lines) if "-c requirements-lock.txt" in line)
    assert first < lock
    assert "set -euo pipefail" in CI


def test_a_failure_of_any_step_fails_the_script():
    """The status logic of .ci/run with every step replaced by true or false."""
    body = CI[CI.index("# steps") :]
    steps = re.findall(r"for step in ([a-z ]+); do", body)[0].split()
    assert steps[0] == "newest" and "locked" in steps and "lint" in steps and "docs" in steps
    for failing in [None, *steps]:
        stubs = "".join(f"{s}() {{ {'false' if s == failing else 'true'}; }}\n" for s in steps)
        r = subprocess.run(["bash", "-c", "set -euo pipefail\n" + stubs + body], capture_output=True, text=True)
        assert r.returncode == (0 if failing is None else 1), (failing, r.stdout, r.stderr)
        assert (f"{failing} FAILED" in r.stdout) if failing else ("FAILED" not in r.stdout)


def test_the_lock_pins_every_declared_dependency_exactly():
    project = tomllib.loads((ROOT / "pyproject.toml").read_text())["project"]
    declared = [r for r in project["dependencies"] + project["optional-dependencies"]["test"] if "python_version < '3.11'" not in r]
    pins = [line for line in LOCK if line.strip() and not line.startswith("#")]
    assert all(re.fullmatch(r"[A-Za-z0-9_.\-]+==[A-Za-z0-9_.+\-]+", p) for p in pins), pins
    pinned = {_name(p) for p in pins}
    assert {_name(r) for r in declared} <= pinned
    assert "exleaf" not in pinned  # the checkout itself is not pinned
