"""``exleaf rig SPRING --layout NAME --signal NAME [--noise] [-o OUT.csv]``: the leaf-stack rig."""

from __future__ import annotations

import sys

from ..errors import ExleafError
from ..io import write_csv
from .user_input import add_accept_option, checked_layout


def register(sub) -> None:
    p = sub.add_parser(
        "rig",
        help="reference record from the high-fidelity leaf-stack model in Exudyn",
        description="Drive the seat of the leaf-stack spring model (ANCF leaves, frictional "
        "leaf-to-leaf and hanger contact) through a rig signal, quasi-statically. "
        "Writes time, displacement, force and the hanger forces and contact points "
        "(SI, compression negative). The hanger forces *_force_x, *_force_y are the "
        "hangers' forces on the spring, y upwards: the vertical ones are positive while "
        "the hangers carry the spring and add up to minus the seat's `force`, which is "
        "negative in compression.",
    )
    p.add_argument("spring", help="spring name in data/springs (multileaf, parabolic) or a JSON path")
    p.add_argument("--layout", default="normal", help="hanger layout: min, pos1, pos2, pos3, normal, pos4, pos5, or 'A,B' in m")
    p.add_argument("--signal", default="outer", help="outer, outer_f<ratio> (e.g. outer_f2), signal1, random")
    p.add_argument("--noise", action="store_true", help="add load-cell (30 N) and LVDT (0.02 mm) noise")
    p.add_argument("--hanger-radius", type=float, help="hanger face radius [m] (0: knife edge)")
    p.add_argument("--hanger-friction", type=float, help="friction coefficient on the hangers")
    p.add_argument("--sample-rate", type=float, default=None, help="signal sample rate [Hz] (default 5)")
    p.add_argument("--seed", type=int, default=0, help="seed of the random signal and the noise")
    p.add_argument("-o", "--output", help="output CSV (default: standard output)")
    p.add_argument("--info", action="store_true", help="print model size, steps and run time on stderr")
    p.add_argument("-q", "--quiet", action="store_true", help="no progress on stderr")
    add_accept_option(p)
    p.set_defaults(func=run)


def run(args) -> int:
    from ..analysis.signals import named_signal
    from ..exudyn.leafstack_run import DEFAULT_NOISE, RIG_SAMPLE_RATE, run_named
    from ..geometry.stack import load_spring
    from ..io import check_output_file
    from ..progress import Progress
    from ..validate import check_spans

    check_output_file(args.output)  # everything is checked before the long run
    fs = RIG_SAMPLE_RATE if args.sample_rate is None else args.sample_rate
    if not fs > 0:
        raise ExleafError(f"--sample-rate must be positive, got {fs} Hz")
    spec = load_spring(args.spring)
    layout = checked_layout(args.layout, args)
    check_spans(layout.a, layout.b, spec.clamp.half_length)
    samples = named_signal(args.signal, *spec.working_range, fs=fs, seed=args.seed).time.size
    what = f"rig {args.spring}, layout {args.layout}, signal {args.signal} ({samples} samples)"
    with Progress(what, quiet=args.quiet):
        df, info = run_named(
            spec,
            layout,
            args.signal,
            noise=DEFAULT_NOISE if args.noise else None,
            hanger_radius=args.hanger_radius,
            hanger_friction=args.hanger_friction,
            sample_rate=fs,
            seed=args.seed,
            return_info=True,
        )
    write_csv(df, args.output)
    if args.info:
        print(" ".join(f"{k}={v:.4g}" if isinstance(v, float) else f"{k}={v}" for k, v in info.items()), file=sys.stderr)
    return 0
