"""Records in and out: CSV reading with clear errors, atomic writes.

A record is a CSV with a header row; the columns exleaf reads are ``time`` [s],
``displacement`` [m] and ``force`` [N] (SI, compression negative).  Every output file is
written to a temporary file in the target folder and renamed over the target, so a failed
run never leaves a half-written file nor clobbers an existing one.
"""

from __future__ import annotations

import io as _io
import os
import sys
import tempfile
from pathlib import Path

import numpy as np
import pandas as pd

from .errors import ExleafError


def read_record(path, columns=("time", "displacement", "force")) -> pd.DataFrame:
    """Read a CSV record and check the named columns.

    Parameters
    ----------
    path : str or Path
        CSV file with a header row.
    columns : sequence of str
        Columns that must be present, numeric and finite.

    Returns
    -------
    pandas.DataFrame
        The whole file; the checked columns are float.

    Raises
    ------
    ExleafError
        Missing or empty file, missing column, non-numeric or NaN value, time not increasing.
    """
    path = Path(path)
    if not path.is_file():
        raise ExleafError(f"record not found: {path}")
    try:
        df = pd.read_csv(path)
    except pd.errors.EmptyDataError:
        raise ExleafError(f"record is empty: {path}") from None
    except (pd.errors.ParserError, UnicodeDecodeError) as e:
        raise ExleafError(f"cannot parse record {path}: {str(e).splitlines()[0]}") from None
    df.columns = [str(c).strip() for c in df.columns]
    missing = [c for c in columns if c not in df.columns]
    if missing:
        raise ExleafError(f"record {path} misses column(s) {', '.join(missing)} (has {', '.join(df.columns)})")
    if len(df) == 0:
        raise ExleafError(f"record {path} has a header but no rows")
    for c in columns:
        values = pd.to_numeric(df[c], errors="coerce")
        bad = ~np.isfinite(values.to_numpy(dtype=float))
        if bad.any():
            row = int(np.argmax(bad)) + 2  # header is line 1
            raise ExleafError(f"record {path}: column {c!r} has a missing, NaN or non-numeric value at line {row}")
        df[c] = values.astype(float)
    if "time" in columns and len(df) > 1 and np.any(np.diff(df["time"].to_numpy()) <= 0):
        raise ExleafError(f"record {path}: time must increase strictly")
    return df


def check_output_file(path) -> Path | None:
    """Refuse, before any work, an output file that cannot be written: a folder, or a file in
    a folder that does not exist (exleaf creates no missing folder for an output, in any
    command).  ``None`` and ``-`` (standard output) pass.

    Returns
    -------
    Path or None
    """
    if path is None or str(path) == "-":
        return None
    path = Path(path)
    if path.is_dir():
        raise ExleafError(f"output {path} is a folder; give a file name in it")
    folder = path.parent if str(path.parent) else Path(".")
    if not folder.is_dir():
        raise ExleafError(f"output folder does not exist: {folder}")
    return path


def check_output_folder(path) -> Path:
    """Refuse an output folder (a results folder that exleaf fills) that is a file or whose
    parent folder does not exist; the folder itself is created when it is written."""
    path = Path(path)
    if path.exists() and not path.is_dir():
        raise ExleafError(f"output {path} is a file, not a folder")
    parent = path.resolve().parent
    if not parent.is_dir():
        raise ExleafError(f"output folder does not exist: {parent}")
    return path


def atomic_write_bytes(path, data: bytes) -> None:
    """Write ``data`` to ``path`` through a temporary file in the same folder and a rename.

    The file gets the ordinary mode of a new file (:func:`default_file_mode`); a failure
    leaves neither a temporary file nor a changed target.  A folder as ``path`` or a missing
    folder is a one-line :class:`ExleafError` (:func:`check_output_file`).
    """
    path = check_output_file(path)
    folder = path.parent if str(path.parent) else Path(".")
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=folder)
    try:
        with os.fdopen(fd, "wb") as f:
            f.write(data)
        os.chmod(tmp, default_file_mode())
        os.replace(tmp, path)
    except BaseException:
        if os.path.exists(tmp):
            os.unlink(tmp)
        raise


def atomic_write_text(path, text: str) -> None:
    """Write ``text`` (UTF-8) to ``path`` atomically (:func:`atomic_write_bytes`)."""
    atomic_write_bytes(path, text.encode("utf-8"))


def default_file_mode() -> int:
    """The mode an ordinary new file gets (0666 less the umask); mkstemp's own is 0600."""
    umask = os.umask(0)
    os.umask(umask)
    return 0o666 & ~umask


def frame_to_csv_text(df: pd.DataFrame) -> str:
    buf = _io.StringIO()
    df.to_csv(buf, index=False, float_format="%.10g")
    return buf.getvalue()


def write_output(text: str, path=None) -> None:
    """Write to ``path`` atomically, or to standard output when ``path`` is None or ``-``."""
    if path is None or str(path) == "-":
        sys.stdout.write(text)
        sys.stdout.flush()
    else:
        atomic_write_text(path, text)


def write_csv(df: pd.DataFrame, path=None) -> None:
    """CSV of a frame, atomically (or to standard output)."""
    write_output(frame_to_csv_text(df), path)
