"""``exleaf identify RECORD.csv --model MODEL [--layout A,B] [-o PARAMS.json]``."""

from __future__ import annotations

import sys

from ..params import EPLS_MODELS, Layout, params_to_json


def register(sub) -> None:
    p = sub.add_parser("identify", help="identify EPLS properties from a measured record",
                       description="Identify k, k_L, k_UL (and the yield fraction) from RECORD.csv "
                                   "(columns time, displacement, force; SI, compression negative).")
    p.add_argument("record", help="CSV with columns time, displacement, force")
    p.add_argument("--model", choices=EPLS_MODELS, required=True, help="EPLS formulation")
    p.add_argument("--layout", help="hanger layout of the record 'A,B' [m] (default: the seed's normal layout)")
    p.add_argument("--no-refine", action="store_true", help="skip the least-squares refinement")
    p.add_argument("-o", "--output", help="parameter file to write (default: standard output)")
    p.add_argument("-q", "--quiet", action="store_true", help="do not print the fit report on stderr")
    p.set_defaults(func=run)


def run(args) -> int:
    from ..identify import identify
    from ..io import read_record, write_output

    layout = Layout.parse(args.layout) if args.layout else None
    df = read_record(args.record)
    params, report = identify(df["time"].to_numpy(), df["displacement"].to_numpy(), df["force"].to_numpy(),
                              model=args.model, layout=layout, refine=not args.no_refine,
                              source=f"identified by exleaf from {args.record}")
    write_output(params_to_json(params, extra={"fit": report.to_dict()}), args.output)
    if not args.quiet:
        print(report.summary(), file=sys.stderr)
    return 0
