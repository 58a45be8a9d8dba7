"""``exleaf envelope CURVES.csv -k K [--model M] [--yield-fraction F] [--transition-length L]
[--lift-off] [--layout A,B] [--source TEXT] [-o PARAMS.json]`` and
``exleaf envelope CURVES.csv --model fancher --beta B [--approach closed-form|integrated]``."""

from __future__ import annotations

from ..errors import ExleafError
from ..laws.fancher import APPROACHES
from ..laws.fancher import MODEL as FANCHER_MODEL
from ..params import EPLS_MODELS, params_from_dict, params_to_json
from .user_input import accepted, add_accept_option, check_record, check_stiffness, checked_layout

COLUMNS = ("displacement", "loading_force", "unloading_force")


def register(sub) -> None:
    p = sub.add_parser(
        "envelope",
        help="a parameter file from tabulated loading and unloading curves",
        description="Turn CURVES.csv (columns displacement, loading_force, unloading_force; "
        "SI, compression negative, the origin implied, tension the mirror "
        "image) into an EPLS parameter file with curved envelopes; or, with "
        "--model fancher, into the tabulated exponential law (Fancher et al., SAE "
        "800905: the tables as they are, loading while moving towards compression, "
        "and a decay length --beta).",
    )
    p.add_argument("curves", help="CSV with columns displacement, loading_force, unloading_force")
    p.add_argument(
        "-k",
        type=float,
        help="EPLS: solid-beam stiffness [N/m], the slope just after a reversal (steeper than every segment); required for the EPLS models",
    )
    p.add_argument(
        "--model",
        choices=EPLS_MODELS + (FANCHER_MODEL,),
        help="EPLS formulation (default: elastic-nonlinear with --transition-length, else elastic-linear), or fancher",
    )
    p.add_argument("--beta", type=float, help="fancher: decay length [m] of the approach to the table ahead")
    p.add_argument(
        "--approach",
        choices=APPROACHES,
        help="fancher: Fancher's closed form from the turning point (default) or the decay integrated along the path",
    )
    p.add_argument("--yield-fraction", type=float, help="yield fraction f_y (elastic-nonlinear)")
    p.add_argument("--transition-length", type=float, help="decay length [m] of an exponential transition to the envelope (elastic-nonlinear)")
    p.add_argument("--lift-off", action="store_true", help="the spring carries no tension (F = 0 for x > 0)")
    p.add_argument("--layout", help="hanger layout of the curves 'A,B' [m] (default: the seed's normal layout)")
    p.add_argument("--source", help="where the curves come from (default: the CSV's name)")
    p.add_argument("-o", "--output", help="parameter file to write (default: standard output)")
    add_accept_option(p)
    p.set_defaults(func=run)


def run(args) -> int:
    from ..io import read_record, write_output

    df = read_record(args.curves, columns=COLUMNS).sort_values("displacement")
    if args.model == FANCHER_MODEL:
        return _fancher(args, df, write_output)
    for name in ("beta", "approach"):
        if getattr(args, name) is not None:
            raise ExleafError(f"--{name} goes with --model fancher")
    if args.k is None:
        raise ExleafError("the EPLS models need the solid-beam stiffness -k [N/m]")
    check_stiffness(args.k, "-k", accepted(args))
    origin = df["displacement"] == 0.0
    if (df.loc[origin, ["loading_force", "unloading_force"]] != 0.0).any(axis=None):
        raise ExleafError(f"{args.curves}: a row at displacement 0 must have zero forces")
    df = df[~origin]
    x = df["displacement"].tolist()
    envelope = {
        "loading": {"displacement": x, "force": df["loading_force"].tolist()},
        "unloading": {"displacement": x, "force": df["unloading_force"].tolist()},
    }
    exponential = args.transition_length is not None
    model = args.model or ("elastic-nonlinear" if exponential else "elastic-linear")
    d = {"model": model, "k": args.k, "envelope": envelope, "source": args.source or f"tabulated curves from {args.curves}"}
    if args.yield_fraction is not None:
        d["yield_fraction"] = args.yield_fraction
    if exponential:
        d.update(transition="exponential", transition_length=args.transition_length)
    if args.lift_off:
        d["lift_off"] = True
    if args.layout:
        layout = checked_layout(args.layout, args)
        d["layout"] = {"a": layout.a, "b": layout.b}
    params = params_from_dict(d)  # a table's own faults (order, monotony) are named first
    _check_curves(args, df)
    write_output(params_to_json(params), args.output)
    return 0


def _fancher(args, df, write_output) -> int:
    """The Fancher parameter file of the tables (every row, the origin not implied)."""
    from ..laws.fancher import FancherParams, Table

    extra = [
        "-k" if args.k is not None else None,
        "--yield-fraction" if args.yield_fraction is not None else None,
        "--transition-length" if args.transition_length is not None else None,
        "--lift-off" if args.lift_off else None,
        "--layout" if args.layout else None,
    ]
    extra = [e for e in extra if e]
    if extra:
        raise ExleafError(f"{', '.join(extra)} do(es) not apply to --model fancher")
    if args.beta is None:
        raise ExleafError("--model fancher needs the decay length --beta [m]")
    x = df["displacement"].tolist()
    params = FancherParams(
        Table(x, df["loading_force"].tolist(), "loading"),
        Table(x, df["unloading_force"].tolist(), "unloading"),
        args.beta,
        args.approach or "closed-form",
        args.source or f"tabulated curves from {args.curves}",
    )
    _check_curves(args, df)
    write_output(params.to_json(), args.output)
    return 0


def _check_curves(args, df) -> None:
    """Refuse tables that look like mm, kN or compression positive (unless accepted)."""
    for column in ("loading_force", "unloading_force"):
        check_record(df["displacement"].to_numpy(), df[column].to_numpy(), f"curves {args.curves} ({column})", accepted(args))
