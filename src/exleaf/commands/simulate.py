"""``exleaf simulate MODEL.json INPUT.csv [-o OUT.csv] [--layout A,B] [--engine core|exudyn]``."""

from __future__ import annotations

import warnings
from pathlib import Path

import numpy as np

from ..errors import ExleafWarning
from .user_input import add_accept_option, checked_layout, read_checked_record

ENGINES = ("core", "exudyn")
#: The column the prediction is written to; the input's own columns stay as they are.
PREDICTED = "force_predicted"
#: Share of the identified span beyond which an input counts as outside it.
RANGE_MARGIN = 0.05


def register(sub) -> None:
    p = sub.add_parser(
        "simulate",
        help="force history of a model for a displacement record",
        description="Simulate a model file (EPLS, linear, Masing, Fancher or network) on INPUT.csv "
        "(columns time, displacement; SI, compression negative). "
        f"Writes every column of INPUT plus the prediction as {PREDICTED!r} "
        "(a measured force column stays as it is).",
    )
    p.add_argument("model", help="model file (PARAMS.json from `exleaf identify`, or a network file)")
    p.add_argument("input", help="CSV with columns time, displacement")
    p.add_argument("-o", "--output", help="output CSV (default: standard output)")
    p.add_argument(
        "--layout",
        help="simulate at another hanger layout (Eq. 3.8): a name of data/layouts.json (min, pos1, ..., as `exleaf rig` takes) or 'A,B' [m]",
    )
    p.add_argument("--engine", choices=ENGINES, default="core", help="core: the numpy law; exudyn: the connector on Exudyn's spring-only rig")
    p.add_argument("-q", "--quiet", action="store_true", help="no warnings on stderr (errors still are)")
    add_accept_option(p)
    p.set_defaults(func=run)


def identified_range(model_file) -> dict:
    """``{"displacement": (lo, hi), "force": (lo, hi)}`` [m, N] that a parameter file says it was
    identified on (``identified_range`` in its ``fit`` report, written by ``exleaf identify``), or
    ``{}`` when it does not say."""
    from ..validate import read_json_object

    if Path(model_file).suffix.lower() != ".json":
        return {}
    fit = read_json_object(model_file, "model file").get("fit")
    rng = fit.get("identified_range") if isinstance(fit, dict) else None
    if not isinstance(rng, dict):
        return {}
    out = {}
    for name in ("displacement", "force"):
        v = rng.get(name)
        if isinstance(v, (list, tuple)) and len(v) == 2 and all(isinstance(e, (int, float)) for e in v):
            out[name] = (float(min(v)), float(max(v)))
    return out


def warn_outside(values: np.ndarray, name: str, unit: str, bounds) -> None:
    """An :class:`ExleafWarning` when ``values`` leave ``bounds`` by more than :data:`RANGE_MARGIN`."""
    if values.size == 0:
        return
    lo, hi = bounds
    margin = RANGE_MARGIN * (hi - lo)
    vmin, vmax = float(np.min(values)), float(np.max(values))
    if vmin < lo - margin or vmax > hi + margin:
        warnings.warn(
            f"input {name} spans [{vmin:.4g}, {vmax:.4g}] {unit}, outside the range the model was "
            f"identified on [{lo:.4g}, {hi:.4g}] {unit}: the prediction there is an extrapolation",
            ExleafWarning,
            stacklevel=2,
        )


def run(args) -> int:
    from ..io import check_output_file, write_csv
    from ..laws.registry import load_law
    from ..validate import check_spans
    from .train import warn_out_of_range

    if args.quiet:
        warnings.simplefilter("ignore", ExleafWarning)
    check_output_file(args.output)
    layout = checked_layout(args.layout, args) if args.layout else None
    if layout is not None:
        check_spans(layout.a, layout.b)
    law = load_law(args.model, layout=layout)
    df = read_checked_record(args.input, args, columns=("time", "displacement"))
    t = df["time"].to_numpy()
    x = df["displacement"].to_numpy()
    bounds = identified_range(args.model)
    if "displacement" in bounds:
        warn_outside(x, "displacement", "m", bounds["displacement"])
    if "force" in bounds and "force" in df.columns:
        warn_outside(pd_numeric(df["force"]), "force", "N", bounds["force"])
    if args.engine == "core":
        F = law.simulate(x, t)
    else:
        from ..exudyn.rig import simulate_record

        F = simulate_record(law, t, x)
    warn_out_of_range(law, F, args.input)
    out = df.copy()
    out[PREDICTED] = F
    write_csv(out, args.output)
    return 0


def pd_numeric(column) -> np.ndarray:
    """A column as floats, NaN where it is not a number (the measured force is not checked)."""
    import pandas as pd

    values = pd.to_numeric(column, errors="coerce").to_numpy(dtype=float)
    return values[np.isfinite(values)]
