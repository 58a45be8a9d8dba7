"""What an ``exleaf studies`` run ran on: ``<results>/provenance.json``.

The file names exleaf's git commit (with a flag for uncommitted changes to tracked files outside
``results/``; the package version when exleaf is not run from a git checkout), the Python
version, the versions of the numerical libraries the studies use, and the BLAS libraries loaded
in the process with their kernel (OpenBLAS picks its kernel from the processor at load time,
or from ``OPENBLAS_CORETYPE``; a different kernel sums in a different order, which moves the
last digits of a result). It holds no time stamp and no machine path, so two runs of the same
commit on the same environment write the same file.

The BLAS libraries are read with ``threadpoolctl`` when it is installed, else by asking every
OpenBLAS library mapped into the process for its configuration and core name (Linux), else
from numpy's build configuration.
"""

from __future__ import annotations

import ctypes
import json
import os
import platform
import subprocess
import sys
from importlib import metadata
from pathlib import Path

from ..io import atomic_write_text

#: File name of the provenance record in a results folder.
PROVENANCE_FILE = "provenance.json"
#: Distributions whose versions are recorded (``None`` when not installed).
RECORDED_PACKAGES = ("numpy", "scipy", "pandas", "numba", "llvmlite", "exudyn", "matplotlib")
#: Environment variables that choose the BLAS kernel or its threads.
BLAS_VARIABLES = ("OPENBLAS_CORETYPE", "OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS")


def _git(root: Path, *args: str) -> str | None:
    try:
        r = subprocess.run(["git", "-C", str(root), *args], capture_output=True, text=True, timeout=30)
    except (OSError, subprocess.SubprocessError):
        return None
    return r.stdout.strip() if r.returncode == 0 else None


def exleaf_identity(root: Path) -> dict:
    """exleaf's version, and its git commit when ``root`` is a git checkout.

    Returns
    -------
    dict
        ``version`` (the installed package's), ``commit`` (40 hex digits or ``None``) and
        ``dirty`` (tracked files outside ``results/`` differ from the commit; ``None`` without git).
    """
    from .. import __version__

    commit = _git(root, "rev-parse", "HEAD")
    dirty = None
    if commit:
        status = _git(root, "status", "--porcelain", "--untracked-files=no", "--", ".", ":(exclude)results")
        dirty = None if status is None else bool(status)
    return {"version": __version__, "commit": commit, "dirty": dirty}


def package_versions(names=RECORDED_PACKAGES) -> dict:
    """``{distribution: version or None}``, read from the installed metadata (nothing is imported)."""
    found = {}
    for name in names:
        try:
            found[name] = metadata.version(name)
        except metadata.PackageNotFoundError:
            found[name] = None
    return found


def _openblas_libraries() -> list[dict]:
    """Every OpenBLAS library mapped into this process, asked for its configuration (Linux)."""
    maps = Path("/proc/self/maps")
    if not maps.is_file():
        return []
    paths = sorted({line.split()[-1] for line in maps.read_text().splitlines() if line.split() and "openblas" in Path(line.split()[-1]).name.lower()})
    found = []
    for path in paths:
        try:
            lib = ctypes.CDLL(path, mode=getattr(os, "RTLD_NOLOAD", 0))
        except OSError:
            continue
        for prefix in ("openblas", "scipy_openblas"):
            for suffix in ("", "64_"):
                corename = getattr(lib, f"{prefix}_get_corename{suffix}", None)
                config = getattr(lib, f"{prefix}_get_config{suffix}", None)
                if corename is None or config is None:
                    continue
                corename.restype = config.restype = ctypes.c_char_p
                text = (config() or b"").decode(errors="replace")
                words = text.split()
                found.append(
                    {
                        "internal_api": "openblas",
                        "library": Path(path).name,
                        "version": words[1] if len(words) > 1 and words[0] == "OpenBLAS" else None,
                        "architecture": (corename() or b"").decode(errors="replace") or None,
                        "config": text,
                    }
                )
                break
            else:
                continue
            break
    return found


def blas_libraries() -> list[dict]:
    """The BLAS libraries that numpy and scipy.linalg load, with their kernel.

    Returns
    -------
    list of dict
        One entry per library: ``internal_api`` (``openblas``, ``mkl``, ...), ``version``,
        ``architecture`` (OpenBLAS's core name, e.g. ``Haswell``), ``library`` (file name).
    """
    import numpy  # noqa: F401  (loads numpy's BLAS)

    try:
        import scipy.linalg  # noqa: F401  (loads scipy's BLAS)
    except ImportError:
        pass
    try:
        from threadpoolctl import threadpool_info
    except ImportError:
        threadpool_info = None
    if threadpool_info is not None:
        return [
            {
                "internal_api": i.get("internal_api"),
                "version": i.get("version"),
                "architecture": i.get("architecture"),
                "library": Path(i.get("filepath", "")).name,
            }
            for i in threadpool_info()
            if i.get("user_api") == "blas"
        ]
    found = _openblas_libraries()
    if found:
        return found
    import numpy as np

    try:
        blas = np.show_config(mode="dicts")["Build Dependencies"]["blas"]
    except (TypeError, KeyError, ValueError):
        return []
    return [
        {
            "internal_api": blas.get("name"),
            "version": blas.get("version"),
            "architecture": None,
            "library": None,
            "config": blas.get("openblas configuration"),
        }
    ]


def processor() -> str | None:
    """The processor's model name (``/proc/cpuinfo`` on Linux, else :func:`platform.processor`)."""
    cpuinfo = Path("/proc/cpuinfo")
    if cpuinfo.is_file():
        for line in cpuinfo.read_text(errors="replace").splitlines():
            if line.lower().startswith("model name") and ":" in line:
                return line.split(":", 1)[1].strip() or None
    return platform.processor() or None


def collect(root: Path, environment=None) -> dict:
    """The provenance record of a run from checkout ``root``.

    Parameters
    ----------
    root : Path
        The checkout the studies ran from.
    environment : mapping, optional
        The environment the studies ran with (default: this process's); its
        :data:`BLAS_VARIABLES` are recorded (``None`` when unset).

    Returns
    -------
    dict
        ``exleaf``, ``python``, ``implementation``, ``platform`` (with the processor's model name), ``packages``, ``blas``, ``environment``.
    """
    env = os.environ if environment is None else environment
    return {
        "exleaf": exleaf_identity(Path(root)),
        "python": platform.python_version(),
        "implementation": sys.implementation.name,
        "platform": {"system": platform.system(), "machine": platform.machine(), "processor": processor()},
        "packages": package_versions(),
        "blas": blas_libraries(),
        "environment": {name: env.get(name) for name in BLAS_VARIABLES},
    }


def write_provenance(results: Path, record: dict) -> Path:
    """Write ``record`` to ``results/provenance.json`` (temporary file and rename).

    Returns
    -------
    Path
        The file written.
    """
    out = Path(results) / PROVENANCE_FILE
    atomic_write_text(out, json.dumps(record, indent=2, sort_keys=False) + "\n")
    return out


def read_provenance(results: Path) -> dict | None:
    """The provenance record of a results folder, or ``None`` when it has none or it is unreadable."""
    path = Path(results) / PROVENANCE_FILE
    try:
        record = json.loads(path.read_text(encoding="utf-8"))
    except (OSError, ValueError):
        return None
    return record if isinstance(record, dict) else None


def describe(record: dict | None) -> str:
    """One line naming the commit, Python, numpy, scipy, exudyn and the BLAS kernels of ``record``."""
    if not record:
        return "no provenance recorded"
    ex = record.get("exleaf") or {}
    commit = ex.get("commit")
    who = f"exleaf {commit[:12]}{' (dirty)' if ex.get('dirty') else ''}" if commit else f"exleaf {ex.get('version')}"
    pk = record.get("packages") or {}
    libs = ", ".join(f"{p}={pk.get(p)}" for p in ("numpy", "scipy", "pandas", "numba", "exudyn") if p in pk)
    blas = "; ".join(f"{b.get('internal_api')} {b.get('version')} {b.get('architecture') or '?'}" for b in record.get("blas") or [])
    coretype = (record.get("environment") or {}).get("OPENBLAS_CORETYPE")
    tail = f", OPENBLAS_CORETYPE={coretype}" if coretype else ""
    return f"{who}, Python {record.get('python')}, {libs}, BLAS: {blas or '?'}{tail}"
