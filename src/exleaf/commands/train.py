"""``exleaf train RECORD.csv [RECORD2.csv ...] [--validate HELD_OUT.csv] [--kind K] [--arch 2-15-1] -o NET.json``."""

from __future__ import annotations

import sys
import warnings
from pathlib import Path

from ..errors import ExleafError, ExleafWarning
from .user_input import add_accept_option, read_checked_record

#: Network kinds (the keys of :data:`exleaf.fit.training.KINDS`, kept here so that building the
#: parser does not import the training code; a test checks that the two agree).
KIND_CHOICES = ("velocity", "rate-independent", "recurrent")


def register(sub) -> None:
    p = sub.add_parser(
        "train",
        help="train a neural-network spring model on measured records",
        description="Train a network leaf-spring model (seed §5) by Levenberg-Marquardt "
        "with a validation split and early stopping, on one or more records "
        "(CSV columns time, displacement, force; SI, compression negative; "
        "each record starting at rest). The model file can be given to "
        "`exleaf simulate` in place of EPLS parameters.",
    )
    p.add_argument("records", nargs="+", metavar="RECORD.csv", help="training records")
    p.add_argument(
        "--validate",
        action="append",
        default=[],
        metavar="RECORD.csv",
        help="held-out record, not trained on: the restart with the lowest error on it is kept and its error is reported (repeatable)",
    )
    p.add_argument(
        "--no-force-band",
        dest="force_band",
        action="store_false",
        help="rate-independent kind: do not clip the force into the band of the training records' envelopes",
    )
    p.add_argument("-o", "--output", required=True, help="model file to write: NET.json (weights as lists) or NET.npz (arrays)")
    p.add_argument(
        "--kind",
        choices=KIND_CHOICES,
        default="velocity",
        help="velocity: inputs x and smoothed velocity (seed 2-35-1/2-15-1); "
        "rate-independent: x, x - x_tp, F_tp; recurrent: the loading/unloading pair "
        "of Ghazi Zadeh et al. (default: velocity)",
    )
    p.add_argument("--arch", help="layer sizes, e.g. 2-15-1 (default: 2-15-1, 3-15-1 or 3-10-20-1 by kind)")
    p.add_argument("--seed", type=int, default=0, help="seed of the first initialisation and of the split (default 0)")
    p.add_argument("--restarts", type=int, default=3, help="independent initialisations; best validation error wins (default 3)")
    p.add_argument("--validation-fraction", type=float, default=0.15, help="share of samples held out for early stopping (default 0.15; 0: none)")
    p.add_argument("--max-epochs", type=int, default=200, help="LM iterations per restart (default 200)")
    p.add_argument("--max-samples", type=int, help="train on a seeded random subset of at most this many samples (default: all)")
    p.add_argument("--velocity-window", type=int, default=4, help="points of the moving average on the velocity input (default 4, §5.1.1)")
    p.add_argument("-q", "--quiet", action="store_true", help="no progress and no fit report on stderr")
    p.add_argument(
        "--reversal-tolerance",
        default="auto",
        help="turning-point dead band in m for the rate-independent kind, or 'auto': 4 x the displacement noise of the records (default auto)",
    )
    add_accept_option(p)
    p.set_defaults(func=run)


def run(args) -> int:
    from ..fit.training import Record, TrainingOptions, train_network
    from ..io import check_output_file
    from ..progress import Progress

    out = check_output_file(args.output)
    if out.suffix.lower() not in (".json", ".npz"):
        raise ExleafError(f"output must end in .json or .npz, got {out.name!r}")
    for option, value, low in (("--max-samples", args.max_samples, 10), ("--restarts", args.restarts, 1), ("--max-epochs", args.max_epochs, 1)):
        if value is not None and value < low:
            raise ExleafError(f"{option} must be at least {low}, got {value}")
    if not 0.0 <= args.validation_fraction < 0.9:
        raise ExleafError(f"--validation-fraction must lie in [0, 0.9), got {args.validation_fraction}")
    options = TrainingOptions(
        seed=args.seed, restarts=args.restarts, validation_fraction=args.validation_fraction, max_epochs=args.max_epochs, max_samples=args.max_samples
    )
    tol = args.reversal_tolerance
    if tol != "auto":
        try:
            tol = float(tol)
        except ValueError:
            raise ExleafError(f"--reversal-tolerance takes a length in m or 'auto', got {tol!r}") from None

    def read(path):
        df = read_checked_record(path, args)
        return Record(df["time"].to_numpy(), df["displacement"].to_numpy(), df["force"].to_numpy(), Path(path).name)

    records = [read(path) for path in args.records]
    held_out = [read(path) for path in args.validate]
    from ..laws.network_files import save_network

    with Progress(f"train {args.kind} on {', '.join(r.name for r in records)}", quiet=args.quiet):
        law, report = train_network(
            records,
            kind=args.kind,
            architecture=args.arch,
            options=options,
            velocity_window=args.velocity_window,
            reversal_tolerance=tol,
            validation=held_out,
            force_band=args.force_band,
            source=f"exleaf train on {', '.join(r.name for r in records)}",
        )
    save_network(law, out)
    lines = [f"{law.model} {report['architecture']} (seed {args.seed}, {args.restarts} restart(s)) -> {out}"]
    lines += [f"  {name}: NRMSE {100 * e:.2f} %" for name, e in report["fit_nrmse"].items()]
    lines += [f"  {r.name} (held out): NRMSE {100 * report['validation_nrmse'][r.name]:.2f} %" for r in held_out]
    if not args.quiet:
        print("\n".join(lines), file=sys.stderr)
    for r in held_out:
        warn_out_of_range(law, law.simulate(r.displacement, r.time), r.name)
    return 0


def warn_out_of_range(law, F, input_name: str) -> None:
    """An :class:`~exleaf.errors.ExleafWarning` (one line from the CLI) if a network's force
    ``F`` [N] on ``input_name`` leaves the force range of its training records (nothing for other laws)."""
    share = law.out_of_range(F) if hasattr(law, "out_of_range") else 0.0
    if share > 0.0:
        lo, hi = law.force_range
        warnings.warn(
            f"on {input_name} the network leaves the force range of its training records "
            f"[{lo:.6g}, {hi:.6g}] N in {100 * share:.1f} % of the samples (extrapolation)",
            ExleafWarning,
            stacklevel=2,
        )
