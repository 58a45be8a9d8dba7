"""Experiments: one function per rung of the validation ladder, shared by studies and campaigns.

Layer 3 of the architecture (``docs/architecture.md``): above the pure core and the Exudyn adapter, below the faces
(CLI, campaigns, studies, reports).  An experiment computes; it draws no figure, writes no
file and prints nothing.  The studies (``studies/NN_*.py``) are thin pages around one
``run`` call; the campaign stages (``exleaf campaign stages``) call ``stage``.

The contract
------------
Every rung is one module ``exleaf.experiments.<rung>``: ``spring_only``, ``layouts``,
``hanger``, ``suspension``, ``vehicle``, ``networks``; ``identification`` (study 00) and
``rig_data`` (the reference records of ``data/rig``) have the same shape without a stage.
Each module has:

``Config``
    A frozen dataclass whose defaults are the study's case (springs, models, signals, layouts,
    step sizes, ...).  Fields are plain values (str, int, float, bool, tuples of those), so a
    config is hashable and picklable.  A campaign stage's small case is ``Config(...)`` with
    fewer or shorter items, never a different code path.

``run(config: Config = Config(), data=None) -> Result``
    Computes the rung.  ``data``: a folder of the user's records named as in ``data/rig``
    (None: ``data/rig``); a rung that reads no records accepts and ignores it.  Bad input
    raises :class:`exleaf.errors.ExleafError` with a one-line message.  ``Result.metrics`` is
    exactly what the study writes to ``results/<study>/metrics.json``.

``stage(spec: dict) -> dict``
    The campaign stage of the rung: one run of the campaign, i.e. a small case built from the
    run spec (read by :mod:`exleaf.experiments.run_spec`: ``spec["options"]`` holds the stage options
    declared in :mod:`exleaf.campaign.stages`, ``spec["spring"]``, ``spec["layout"]``,
    ``spec["signal"]``, ``spec["inputs"]["record"]`` (arrays ``time``, ``displacement``,
    ``force``), ``spec["inputs"]["params"]`` (the identified or given parameters as a dict,
    :func:`exleaf.params.params_from_dict`), ``spec["trace_points"]``).  It returns the
    campaign's stage result::

        {"metrics": {name: float, ...},   # flat; "nrmse" etc. where they apply
         "cost_s": float,                 # seconds in the model/solver
         "row": {column: scalar, ...},    # extra table columns (sizes, parameters used)
         "trace": dict or None}           # decimated histories, lists of float

    Build it with :func:`stage_result`.  The campaign registers the stage by the module path
    (``"exleaf.experiments.<rung>:stage"``) and imports the module only when a run executes,
    so no campaign module imports an experiment.

:class:`Result`
    ``metrics`` (nested dict of floats, JSON-able), ``tables`` (name -> pandas DataFrame),
    ``curves`` (name -> DataFrame or dict of arrays, what the figures draw) and ``texts``
    (file name -> text a study writes as it is, e.g. identified parameter files).

Records are found by :func:`record_path` and read by :func:`load_record` (``data/rig`` or the
user's folder).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Union

from ..io import read_record
from ..paths import data_dir

if TYPE_CHECKING:
    from collections.abc import Mapping

    import numpy
    import pandas

JSONValue = Union[float, int, str, bool, None, list, dict]
"""A value of ``metrics.json``: a number, a string, a flag, or a list or dict of such values."""

Curve = Union["pandas.DataFrame", "Mapping[str, numpy.ndarray]"]
"""A history or loop that a figure draws: a DataFrame, or named arrays of one length (SI units)."""


@dataclass(frozen=True)
class Result:
    """What an experiment returns (see the module docstring).

    The object is frozen (an experiment fills the four mappings, nobody swaps them), and each
    mapping is typed.

    Attributes
    ----------
    metrics : dict of str to JSONValue
        Nested ``{...: {metric: float}}``, exactly the study's ``metrics.json``.
    tables : dict of str to pandas.DataFrame
        Tables the study writes or shows, by name.
    curves : dict of str to Curve
        Histories and loops the figures draw, by name, SI units.
    texts : dict of str to str
        File name -> text the study writes as it is (identified parameter files, ...).
    """

    metrics: dict[str, JSONValue] = field(default_factory=dict)
    tables: dict[str, "pandas.DataFrame"] = field(default_factory=dict)
    curves: dict[str, Curve] = field(default_factory=dict)
    texts: dict[str, str] = field(default_factory=dict)

    def __post_init__(self):
        for name in ("metrics", "tables", "curves", "texts"):
            if not isinstance(getattr(self, name), dict):
                raise TypeError(f"Result.{name} must be a dict, got {type(getattr(self, name)).__name__}")


def stage_result(metrics: dict, cost_s: float, row: dict | None = None, trace: dict | None = None) -> dict:
    """The dict a campaign stage returns: flat float metrics, cost [s], table columns, trace."""
    return {"metrics": {str(k): float(v) for k, v in metrics.items()}, "cost_s": float(cost_s), "row": dict(row or {}), "trace": trace}


def record_path(name: str, data=None) -> Path:
    """``<name>.csv`` in the user's folder ``data`` when given, else in ``data/rig``."""
    folder = Path(data) if data else data_dir() / "rig"
    return folder / f"{name}.csv"


def load_record(name: str, data=None, columns=("time", "displacement", "force")):
    """Read a reference record by name (see :func:`record_path`) as a DataFrame, SI units."""
    return read_record(record_path(name, data), columns=columns)
