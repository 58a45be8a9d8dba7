"""Where the project's data, studies, campaigns and results live.

The checkout's top-level folders ``data``, ``studies`` and ``campaigns`` travel with the package
as ``exleaf.data``, ``exleaf.studies`` and ``exleaf.campaigns`` (``setup.py`` maps them), and
are found through :mod:`importlib.resources`.  The same lookup serves every kind of install: a
wheel reads them from the installed package, an editable install (``pip install -e .``) from the
checkout itself.  A checkout named outright wins over the shipped copy:

1. ``EXLEAF_ROOT``, when set, is the root (its ``data``, ``studies``, ``campaigns``, ``results``);
2. else the current folder, when it holds ``data`` and ``studies``;
3. else the folders shipped with the package.

Results go to ``EXLEAF_RESULTS`` when it is set (``exleaf studies`` sets it for its scripts, so
``--out`` and ``--data`` never land in the committed ``results/``); else to ``results/`` of the
checkout, when there is one (1., 2., or the checkout an editable install points at); else, for an
installed wheel run from any folder, to ``./results`` of the current folder.
"""

from __future__ import annotations

import importlib.resources
import os
from pathlib import Path

from .errors import ExleafError

#: Top-level folders of the checkout that ship inside the package, by their package names.
SHIPPED = {"data": "exleaf.data", "studies": "exleaf.studies", "campaigns": "exleaf.campaigns"}


def checkout_root() -> Path | None:
    """The checkout named by ``EXLEAF_ROOT`` or standing in the current folder, else ``None``."""
    env = os.environ.get("EXLEAF_ROOT")
    if env:
        return Path(env).resolve()
    cwd = Path.cwd()
    if (cwd / "data").is_dir() and (cwd / "studies").is_dir():
        return cwd
    return None


def shipped_dir(folder: str) -> Path:
    """The shipped copy of a top-level folder (``data``, ``studies`` or ``campaigns``).

    Read through :func:`importlib.resources.files`; it must be a folder on the file system
    (exleaf is not run from a zip archive).  An editable install made before these folders were
    mapped into the package finds them beside ``src/`` instead.

    Raises
    ------
    ExleafError
        ``folder`` is not one of the shipped folders, or it cannot be found.
    """
    if folder not in SHIPPED:
        raise ExleafError(f"{folder!r} is not a shipped folder (known: {', '.join(SHIPPED)})")
    try:
        found = importlib.resources.files(SHIPPED[folder])
    except ModuleNotFoundError:
        found = Path(__file__).resolve().parents[2] / folder  # an older editable install
    path = Path(os.fspath(found)) if isinstance(found, os.PathLike) else None
    if path is None or not path.is_dir():
        raise ExleafError(f"the package's {folder}/ folder was not found ({found}); reinstall exleaf, or set EXLEAF_ROOT to a checkout")
    return path


def repo_root() -> Path:
    """The folder holding ``data``, ``studies`` and ``campaigns``: the checkout (see the module
    docstring), else the installed package's folder, which holds the shipped copies."""
    return checkout_root() or shipped_dir("data").parent


def is_checkout() -> bool:
    """Whether :func:`repo_root` is a source checkout (it is not the installed package)."""
    return repo_root().resolve() != Path(__file__).resolve().parent


def data_dir() -> Path:
    root = checkout_root()
    return root / "data" if root else shipped_dir("data")


def studies_dir() -> Path:
    root = checkout_root()
    return root / "studies" if root else shipped_dir("studies")


def campaigns_dir() -> Path:
    root = checkout_root()
    return root / "campaigns" if root else shipped_dir("campaigns")


def results_dir() -> Path:
    """``EXLEAF_RESULTS``, else ``results/`` of the checkout, else ``./results`` (an installed
    wheel run outside a checkout)."""
    env = os.environ.get("EXLEAF_RESULTS")
    if env:
        return Path(env).resolve()
    return repo_root() / "results" if is_checkout() else Path.cwd().resolve() / "results"


def shown_path(path) -> str:
    """``path`` as written into results and pages: relative to the checkout's root (or to the
    installed package, for the shipped data) when it lies inside it, so committed files hold
    no machine path; else as given."""
    p = Path(path)
    try:
        return p.resolve().relative_to(repo_root().resolve()).as_posix()
    except ValueError:
        return str(path)


def find_data_file(name_or_path: str, subfolder: str, suffix: str = ".json") -> Path:
    """A file given by path, or by name inside ``data/<subfolder>``; clear error if neither."""
    p = Path(name_or_path)
    if p.is_file():
        return p
    candidate = data_dir() / subfolder / (name_or_path if name_or_path.endswith(suffix) else name_or_path + suffix)
    if candidate.is_file():
        return candidate
    folder = data_dir() / subfolder
    known = sorted(f.stem for f in folder.glob(f"*{suffix}")) if folder.is_dir() else []
    raise ExleafError(f"{name_or_path!r} is neither a file nor a name in {folder} (known: {', '.join(known) or 'none'})")


def module_file(name: str) -> Path | None:
    """The source file of exleaf module ``name`` (``"exleaf.experiments.uncertainty"``, a module
    or a package's ``__init__.py``), found without importing it; None when there is none."""
    parts = name.split(".")[1:]
    base = Path(__file__).resolve().parent.joinpath(*parts)
    for path in (base.with_suffix(".py") if parts else None, base / "__init__.py"):
        if path is not None and path.is_file():
            return path
    return None
