"""Which records a study needs from a ``--data`` folder, read without running (or importing) it.

A study ``studies/NN_*.py`` is one call of an experiment ``exleaf.experiments.<rung>``; the
experiment module declares, as a module-level literal next to its ``Config``, the records its
``run`` reads with the default configuration::

    NEEDS = {"all": ["{multileaf,parabolic}_normal_{outer,signal1,random}"]}

A study's records are those of the experiments it imports (at most one of them declares
``NEEDS``); a study may also declare ``NEEDS`` itself, which then wins.

Keys (each optional; names are record names without ``.csv``, with shell-like brace
alternatives ``{a,b}`` that :func:`expand` spells out):

``all``
    Records that must all be in the folder.
``any``
    Groups (one brace pattern each) of which at least one must be in the folder completely
    (study 00 identifies each spring whose outer loop and random record are there).
``optional``
    Records the study also reads when they are there.
``columns``
    Columns every record must have (default ``time``, ``displacement``, ``force``).

``NEEDS = None``, or no experiment with a declaration, is a study that reads no records (it
builds its own inputs): a ``--data`` folder cannot serve it.  A module-level string
``NEEDS_WHY`` next to ``NEEDS = None`` says why in the study's own words (default
:data:`READS_NONE`).  :func:`needs_of` reads the
declarations with :mod:`ast` (no import, no run: importing the experiments takes seconds and
Exudyn), :func:`lacking` says what a folder misses for a study, :func:`plan`
splits the chosen studies into those a folder serves and those it does not.
"""

from __future__ import annotations

import ast
import re
from dataclasses import dataclass
from pathlib import Path

from ..errors import ExleafError
from ..paths import module_file

#: The columns a record must have unless a study declares others.
DEFAULT_COLUMNS = ("time", "displacement", "force")
#: Why a study that reads no records is not run on a ``--data`` folder.
READS_NONE = "reads no records (it builds its own inputs): run it without --data"
_BRACES = re.compile(r"\{([^{}]*)\}")


def expand(pattern: str) -> list[str]:
    """``"a_{x,y}_{1,2}"`` -> ``["a_x_1", "a_x_2", "a_y_1", "a_y_2"]`` (in that order)."""
    m = _BRACES.search(pattern)
    if not m:
        return [pattern]
    head, tail = pattern[: m.start()], pattern[m.end() :]
    return [name for option in m.group(1).split(",") for name in expand(f"{head}{option}{tail}")]


@dataclass(frozen=True)
class Needs:
    """A study's declared records (see the module docstring); ``reads`` False: none at all."""

    all: tuple = ()
    any: tuple = ()  # groups: tuple of tuples of names
    optional: tuple = ()
    columns: tuple = DEFAULT_COLUMNS
    reads: bool = True
    why: str = READS_NONE  # why a study that reads no records does not run on a --data folder

    @classmethod
    def from_declaration(cls, value, where: str = "NEEDS", why: str | None = None) -> "Needs":
        """From the literal a study assigns to ``NEEDS`` (a dict of the module docstring's keys, or
        None; ``why``: its ``NEEDS_WHY``, for None)."""
        if value is None:
            return cls(reads=False, why=why or READS_NONE)
        if not isinstance(value, dict) or set(value) - {"all", "any", "optional", "columns"}:
            raise ExleafError(f"{where} must be None or a dict with keys all, any, optional, columns")
        for key, v in value.items():
            if not isinstance(v, (list, tuple)) or not all(isinstance(p, str) for p in v):
                raise ExleafError(f"{where}[{key!r}] must be a list of strings")
        names = lambda key: tuple(n for p in value.get(key, ()) for n in expand(p))  # noqa: E731
        return cls(
            all=names("all"),
            any=tuple(tuple(expand(p)) for p in value.get("any", ())),
            optional=names("optional"),
            columns=tuple(value.get("columns", DEFAULT_COLUMNS)),
        )


def _declared(path: Path, name: str = "NEEDS"):
    """``(found, value)`` of a module-level ``<name> = <literal>`` in the Python file ``path``."""
    tree = ast.parse(path.read_text(), filename=str(path))
    for node in tree.body:
        target = (
            node.target if isinstance(node, ast.AnnAssign) else (node.targets[0] if isinstance(node, ast.Assign) and len(node.targets) == 1 else None)
        )
        if isinstance(target, ast.Name) and target.id == name and node.value is not None:
            try:
                return True, ast.literal_eval(node.value)
            except ValueError:
                raise ExleafError(f"{path.name}: {name} must be a literal" + (" (dict or None)" if name == "NEEDS" else "")) from None
    return False, None


def _why(path: Path) -> str | None:
    """The ``NEEDS_WHY`` string of the Python file ``path``, or None."""
    found, value = _declared(path, "NEEDS_WHY")
    return value if found and isinstance(value, str) else None


def experiments_of(script) -> list[str]:
    """The ``exleaf.experiments`` modules (``"spring_only"``, ``"networks"``...) a study file
    imports, in order, read with :mod:`ast`."""
    tree = ast.parse(Path(script).read_text())
    found = []
    for node in tree.body:
        if isinstance(node, ast.ImportFrom) and node.module:
            if node.module == "exleaf.experiments":
                found += [a.name for a in node.names]
            elif node.module.startswith("exleaf.experiments."):
                found.append(node.module.split(".")[2])
        elif isinstance(node, ast.Import):
            found += [a.name.split(".")[2] for a in node.names if a.name.startswith("exleaf.experiments.")]
    return list(dict.fromkeys(found))


def experiment_file(name: str) -> Path | None:
    """The source file of ``exleaf.experiments.<name>`` (module or package), or None."""
    return module_file(f"exleaf.experiments.{name}")


def needs_of(script) -> Needs:
    """The records a study file needs: its own ``NEEDS``, else that of the one experiment it
    imports that declares one, else none (the study reads no records).

    Raises
    ------
    ExleafError
        A declaration is not a literal of the module docstring's shape, or two of the study's
        experiments declare records.
    """
    script = Path(script)
    found, value = _declared(script)
    if found:
        return Needs.from_declaration(value, f"{script.name}: NEEDS", _why(script))
    declared = []
    for name in experiments_of(script):
        path = experiment_file(name)
        if path is not None:
            found, value = _declared(path)
            if found:
                declared.append((name, value))
    if len(declared) > 1:
        raise ExleafError(f"{script.name}: experiments {', '.join(n for n, _ in declared)} all declare NEEDS; declare the study's own NEEDS")
    if not declared:
        return Needs(reads=False)
    name, value = declared[0]
    return Needs.from_declaration(value, f"exleaf.experiments.{name}: NEEDS", _why(experiment_file(name)))


def _present(folder: Path, name: str) -> bool:
    return (folder / f"{name}.csv").is_file()


def lacking(needs: Needs, folder) -> str | None:
    """What ``folder`` misses for a study with ``needs``, as a phrase naming the files
    (``"needs a.csv, b.csv and one of c.csv or d.csv"``), or None when it serves the study."""
    folder = Path(folder)
    if not needs.reads:
        return needs.why
    parts = []
    missing = [f"{n}.csv" for n in needs.all if not _present(folder, n)]
    if missing:
        parts.append(", ".join(missing))
    if needs.any and not any(all(_present(folder, n) for n in group) for group in needs.any):
        groups = [" + ".join(f"{n}.csv" for n in group) for group in needs.any]
        parts.append(groups[0] if len(groups) == 1 else f"one of {', '.join(groups[:-1])} or {groups[-1]}")
    return None if not parts else "needs " + " and ".join(parts)


def records_used(needs: Needs, folder) -> list[str]:
    """Names of the records a study with ``needs`` reads from ``folder`` (it serves the study):
    every ``all`` record, every complete ``any`` group, every ``optional`` record there."""
    folder = Path(folder)
    names = list(needs.all)
    for group in needs.any:
        if all(_present(folder, n) for n in group):
            names += group
    names += [n for n in needs.optional if _present(folder, n)]
    return list(dict.fromkeys(names))


def plan(scripts, folder) -> tuple[list, dict]:
    """``(served, skipped)``: the scripts ``folder`` serves, in order, and ``{stem: why}`` of
    the others (:func:`lacking`)."""
    served, skipped = [], {}
    for script in scripts:
        why = lacking(needs_of(script), folder)
        if why is None:
            served.append(script)
        else:
            skipped[Path(script).stem] = why
    return served, skipped


def check_records(scripts, folder, accept_unusual: bool = False) -> int:
    """Read every record the ``scripts`` (all served by ``folder``) use, with their columns, and
    refuse the first unreadable or implausible one
    (:func:`exleaf.analysis.record_checks.check_frame`); returns how many were read."""
    from ..analysis.record_checks import check_frame
    from ..io import read_record

    seen = {}
    for script in scripts:
        needs = needs_of(script)
        for name in records_used(needs, folder):
            columns = tuple(dict.fromkeys(seen.get(name, ()) + tuple(needs.columns)))
            if columns != seen.get(name):
                path = Path(folder) / f"{name}.csv"
                check_frame(read_record(path, columns=columns), f"record {path}", accept_unusual)
                seen[name] = columns
    return len(seen)


def studies_for_folder(scripts, folder, named: bool, accept_unusual: bool = False) -> tuple[list, dict]:
    """The studies of ``scripts`` to run on the user's ``folder``, and ``{stem: why}`` of those
    it cannot serve; every record they read is checked (readable, plausible) first.

    Parameters
    ----------
    scripts : list of Path
        The chosen studies, in order.
    folder : str or Path
        The ``--data`` folder.
    named : bool
        The user named the studies (``--only``): each must be served, else nothing runs.
    accept_unusual : bool
        Take implausible records as they are (:func:`exleaf.analysis.record_checks.check_record`).

    Raises
    ------
    ExleafError
        One line: no such folder; a named study the folder cannot serve (with what it needs);
        no study served at all (each with what it needs); an unreadable or implausible record.
    """
    path = Path(folder)
    if not path.is_dir():
        raise ExleafError(f"--data {folder}: no such folder")
    served, skipped = plan(scripts, path)
    listing = "; ".join(f"{stem} ({why})" for stem, why in skipped.items())
    if named and skipped:
        hint = f" (it serves: --only {' '.join(s.stem for s in served)})" if served else ""
        raise ExleafError(f"--data {folder} cannot serve {listing}{hint}")
    if not served:
        raise ExleafError(f"--data {folder} serves none of the studies: {listing}")
    check_records(served, path, accept_unusual)
    return served, skipped
