"""``exleaf identify RECORD.csv [MORE.csv ...] --model MODEL [--envelope line|curve]
[--transition linear|exponential] [--layout A,B | --layouts A1,B1 A2,B2 ...] [--layout-law KIND]
[--clamp-length M] [--leaf-half-lengths M ...] [--taper TC,TE,S1] [-o PARAMS.json] [--report REPORT.json]``
and ``exleaf identify RECORD.csv --model fancher [--approach closed-form|integrated] [--knots N]``
and ``exleaf identify RECORD.csv --model exudyn-friction``
and ``exleaf identify RECORD.csv --model auto`` (every law kind, the best on a held-out part kept)."""

from __future__ import annotations

import json
import sys

from ..analysis.record_checks import check_layout
from ..errors import ExleafError
from ..params import EPLS_MODELS, TRANSITIONS, params_to_json
from .layout_options import add_layout_options, apply_layout_law, record_layouts
from .user_input import accepted, add_accept_option, checked_layout, read_checked_record


def register(sub) -> None:
    from ..fit.identify import DEFAULT_KNOTS, ENVELOPES

    p = sub.add_parser(
        "identify",
        help="identify EPLS properties (or a Fancher law) from a measured record",
        description="Identify k, k_L, k_UL (or curved envelopes), the yield fraction and "
        "the transition from RECORD.csv (columns time, displacement, force; "
        "SI, compression negative): any record kind, dense or coarse, noisy or not. "
        "With --model fancher: the loading and unloading tables and the decay "
        "length of the tabulated exponential law instead.",
    )
    p.add_argument(
        "record",
        nargs="+",
        help="CSV(s) with columns time, displacement, force; the first is identified, the others (with --layouts) calibrate a layout law",
    )
    p.add_argument(
        "--model",
        choices=EPLS_MODELS + ("fancher", "exudyn-friction", "auto"),
        required=True,
        help="EPLS formulation, or fancher: the tabulated exponential law (loading and unloading "
        "tables and a decay length; Fancher et al., SAE 800905), or exudyn-friction: Exudyn's "
        "native friction spring (stiffness, offset, friction force, sticking stiffness), or auto: "
        "every law kind fitted on the first 70 %% of the record and checked on the rest, the "
        "best refitted on the whole record and written, its table in fit.auto",
    )
    p.add_argument(
        "--approach",
        choices=("closed-form", "integrated"),
        help="fancher: Fancher's closed form from the turning point (default) or the decay integrated along the path",
    )
    p.add_argument("--envelope", choices=ENVELOPES, default="line", help="lines through the origin (the seed's, default) or monotone curves")
    p.add_argument(
        "--knots",
        type=int,
        help=f"knots of a curved envelope over the record's range (default {DEFAULT_KNOTS}; fancher: knots per table, default 12)",
    )
    p.add_argument(
        "--transition",
        choices=TRANSITIONS,
        default="linear",
        help="elastic-nonlinear transition after yield: linear stiffness ramp (default) or exponential approach (one length)",
    )
    p.add_argument(
        "--layout", help="hanger layout of the record: a name of data/layouts.json (pos1, ...) or 'A,B' [m] (default: the seed's normal layout)"
    )
    p.add_argument("--no-refine", action="store_true", help="skip the least-squares refinement")
    p.add_argument("-o", "--output", help="parameter file to write (default: standard output)")
    p.add_argument(
        "--report",
        metavar="REPORT.json",
        help="also write the fit report (nrmse, energy_error, noise, parameters with standard errors, at_bound) as JSON",
    )
    add_layout_options(p)
    p.add_argument("-q", "--quiet", action="store_true", help="do not print the fit report on stderr")
    p.add_argument(
        "--accept-poor-fit",
        action="store_true",
        help="write an EPLS fit whose dissipated energy misses the record's by more than 10 %% "
        "although the record's band stands clear of its noise (otherwise: exit 2, nothing written)",
    )
    add_accept_option(p)
    p.set_defaults(func=run)


def run(args) -> int:
    from ..fit.blas import single_thread

    with single_thread():  # every identification on one BLAS thread (fit/blas.py), --model auto's too
        return _run(args)


def _run(args) -> int:
    from ..fit.identify import DEFAULT_KNOTS, identify
    from ..io import atomic_write_text, write_output

    if args.model == "fancher":
        return _fancher(args)
    if args.model == "exudyn-friction":
        return _friction(args)
    if args.model == "auto":
        return _auto(args)
    if args.approach is not None:
        raise ExleafError("--approach goes with --model fancher")
    pairs = record_layouts(args)
    path, layout = pairs[0]
    if args.layout:
        if args.layouts:
            raise ExleafError("give the record's layout by --layout or --layouts, not both")
        layout = checked_layout(args.layout, args)
    for other, lay in pairs:
        if lay is not None:
            check_layout(lay.a, lay.b, f"--layouts {lay.a:g},{lay.b:g}", accepted(args))
        if other != path:
            read_checked_record(other, args)
    df = read_checked_record(path, args)
    params, report = identify(
        df["time"].to_numpy(),
        df["displacement"].to_numpy(),
        df["force"].to_numpy(),
        model=args.model,
        layout=layout,
        refine=not args.no_refine,
        source=f"identified by exleaf from {path}",
        envelope=args.envelope,
        transition=args.transition,
        knots=DEFAULT_KNOTS if args.knots is None else args.knots,
    )
    if report.poor_fit and not args.accept_poor_fit:
        raise ExleafError(f"poor fit ({args.model}, {args.envelope} envelopes): {report.poor_fit}; --accept-poor-fit writes it anyway")
    params = apply_layout_law(args, params)
    if args.report:
        atomic_write_text(args.report, report.report_json())
    write_output(params_to_json(params, extra={"fit": report.to_dict()}), args.output)
    if not args.quiet:
        print(report.summary(), file=sys.stderr)
    return 0


def _fancher(args) -> int:
    """``--model fancher``: the tables and decay length (:func:`exleaf.fit.fancher.identify_fancher`)."""
    from ..fit.fancher import DEFAULT_KNOTS as FANCHER_KNOTS
    from ..fit.fancher import identify_fancher

    path, df = _one_record(args, "fancher", _LAYOUT_OPTIONS)
    params, report = identify_fancher(
        df["time"].to_numpy(),
        df["displacement"].to_numpy(),
        df["force"].to_numpy(),
        approach=args.approach or "closed-form",
        knots=FANCHER_KNOTS if args.knots is None else args.knots,
        refine=not args.no_refine,
        source=f"identified by exleaf from {path}",
    )
    return _write_fit(args, params.to_json(extra={"fit": report.to_dict()}), report.report_json(), report.summary())


def _friction(args) -> int:
    """``--model exudyn-friction``: the four parameters of Exudyn's native friction spring
    (:func:`exleaf.fit.friction.identify_friction`)."""
    from ..fit.friction import identify_friction

    path, df = _one_record(args, "exudyn-friction", (*_LAYOUT_OPTIONS, "--approach", "--knots"))
    params, report = identify_friction(
        df["time"].to_numpy(),
        df["displacement"].to_numpy(),
        df["force"].to_numpy(),
        refine=not args.no_refine,
        source=f"identified by exleaf from {path}",
    )
    return _write_fit(args, params.to_json(extra={"fit": report.to_dict()}), report.report_json(), report.summary())


def _auto(args) -> int:
    """``--model auto``: every law kind, the best on the held-out part (:func:`exleaf.fit.auto.identify_auto`)."""
    from ..fit.auto import identify_auto, params_json, table_text

    path, df = _one_record(args, "auto", (*_LAYOUT_OPTIONS, "--approach", "--knots", "--no-refine"))
    params, fit = identify_auto(
        df["time"].to_numpy(), df["displacement"].to_numpy(), df["force"].to_numpy(), source=f"identified by exleaf (auto) from {path}"
    )
    return _write_fit(args, params_json(params, fit), json.dumps(fit, indent=2) + "\n", table_text(fit))


def _one_record(args, model: str, refused: tuple[str, ...]):
    """The record of a law kind fitted from one record alone: ``(path, frame)``; one-line errors for
    the options (of ``refused``, names from :data:`_OPTIONS_OF_ONE_RECORD`) that do not apply to it."""
    given = [name for name in refused if _OPTIONS_OF_ONE_RECORD[name](args)]
    if given:
        raise ExleafError(f"{', '.join(given)} do(es) not apply to --model {model}")
    if len(args.record) > 1:
        raise ExleafError(f"--model {model} identifies one record")
    return args.record[0], read_checked_record(args.record[0], args)


#: How each option shows that the user gave it (for :func:`_one_record`).
_OPTIONS_OF_ONE_RECORD = {
    "--envelope": lambda a: a.envelope != "line",
    "--transition": lambda a: a.transition != "linear",
    "--approach": lambda a: a.approach is not None,
    "--knots": lambda a: a.knots is not None,
    "--layout": lambda a: bool(a.layout),
    "--layouts": lambda a: bool(a.layouts),
    "--layout-law": lambda a: bool(getattr(a, "layout_law", None)),
    "--no-refine": lambda a: a.no_refine,
}
_LAYOUT_OPTIONS = ("--envelope", "--transition", "--layout", "--layouts", "--layout-law")


def _write_fit(args, params_text: str, report_text: str, summary: str) -> int:
    """Write the parameter file (and ``--report``), print the summary unless ``-q``."""
    from ..io import atomic_write_text, write_output

    if args.report:
        atomic_write_text(args.report, report_text)
    write_output(params_text, args.output)
    if not args.quiet:
        print(summary, file=sys.stderr)
    return 0
