"""The layout-law options of ``exleaf identify`` (:mod:`exleaf.geometry.layout_law`).

``exleaf identify R1.csv R2.csv --model elastic-linear --layouts A1,B1 A2,B2 --layout-law calibrated``
identifies the parameters from the first record (at the first layout) and the layout law that
carries them to the others; ``--layout-law effective-length --clamp-length M`` and
``--layout-law clamped-stack --stack SPRING`` need no second record.  ``--leaf-half-lengths``
gives a graduated spring's leaf lengths (effective-length, calibrated), with ``--taper`` the
drawing of tapered leaves (effective-length).

:func:`add_layout_options` adds the options to a parser, :func:`record_layouts` pairs the
records with their layouts, :func:`apply_layout_law` puts the law into the parameters.
"""

from __future__ import annotations

from dataclasses import replace

from ..errors import ExleafError
from ..fit.layout_calibration import calibrate_layout_law
from ..geometry.layout import Layout
from ..geometry.layout_law import LAW_KINDS, RIGID_CLAMP_FACTOR, LayoutLaw
from ..geometry.leaf_taper import LeafTaper
from ..validate import number


def add_layout_options(parser) -> None:
    """Add ``--layouts``, ``--layout-law``, ``--clamp-length``, ``--clamp-factor``, ``--stack``,
    ``--leaf-half-lengths`` and ``--taper``."""
    parser.add_argument("--layouts", nargs="+", metavar="A,B", help="hanger layout of each record 'A,B' [m], in the order of the records")
    parser.add_argument(
        "--layout-law",
        choices=LAW_KINDS,
        help="layout law written into the parameters (default: none written, i.e. Eq. 3.8); "
        "calibrated: identified from records at two or more layouts",
    )
    parser.add_argument(
        "--clamp-length", type=float, metavar="M", help="clamp (U-bolt) length [m] for effective-length (and to report calibrated's factor)"
    )
    parser.add_argument(
        "--clamp-factor",
        type=float,
        default=None,
        metavar="F",
        help=f"ineffective length per clamp length for effective-length (default {RIGID_CLAMP_FACTOR}, a rigid U-bolt clamp)",
    )
    parser.add_argument("--stack", metavar="SPRING", help="stack description for clamped-stack (a name in data/springs or a path)")
    parser.add_argument(
        "--leaf-half-lengths",
        nargs="+",
        metavar="M",
        help="half length [m] of each leaf, master first, for effective-length and calibrated: "
        "graduated leaves of one thickness (or, with --taper, tapered ones)",
    )
    parser.add_argument(
        "--taper",
        metavar="TC,TE,S1",
        help="drawing of tapered (parabolic) leaves for effective-length: centre thickness, end "
        "thickness and taper start from the seat [m]; the taper runs to each leaf's tip",
    )


def record_layouts(args) -> list:
    """``[(record path, Layout or None), ...]`` from ``args.record`` (one path or a list) and
    ``args.layouts``; one layout per record when ``--layouts`` is given."""
    records = [args.record] if isinstance(args.record, str) else list(args.record)
    if not args.layouts:
        if len(records) > 1:
            raise ExleafError(f"{len(records)} records need --layouts with one 'A,B' per record")
        return [(records[0], None)]
    if len(args.layouts) != len(records):
        raise ExleafError(f"--layouts gives {len(args.layouts)} layouts for {len(records)} records: give one per record")
    return [(path, Layout.parse(text)) for path, text in zip(records, args.layouts)]


def apply_layout_law(args, params):
    """``params`` with the layout law the options ask for (unchanged without ``--layout-law``).

    Parameters
    ----------
    args : argparse.Namespace
        With the options of :func:`add_layout_options` and ``record``.
    params : EPLSParams
        Identified from the first record, at the first layout.
    """
    kind = args.layout_law
    leaves = _numbers("--leaf-half-lengths", args.leaf_half_lengths)
    taper = _taper(args.taper)
    if kind is None:
        if args.clamp_length is not None or args.stack or args.clamp_factor is not None or leaves or taper:
            raise ExleafError("--clamp-length, --clamp-factor, --stack, --leaf-half-lengths and --taper need --layout-law")
        return params
    if taper and kind != "effective-length":
        raise ExleafError(f"--taper is for --layout-law effective-length, not {kind}")
    if kind == "effective-length":
        if args.clamp_length is None:
            raise ExleafError("--layout-law effective-length needs --clamp-length M (the clamp's length)")
        law = LayoutLaw(kind, clamp_length=args.clamp_length, factor=args.clamp_factor, leaf_half_lengths=leaves, taper=taper)
    elif kind == "clamped-stack":
        law = LayoutLaw(kind, stack=args.stack, leaf_half_lengths=leaves)
    elif kind == "calibrated":
        from ..io import read_record

        pairs = record_layouts(args)
        if len(pairs) < 2 or pairs[0][1] is None:
            raise ExleafError(
                "--layout-law calibrated needs records at two or more layouts (exleaf identify R1.csv R2.csv --layouts A1,B1 A2,B2 ...)"
            )
        law = calibrate_layout_law(
            [read_record(path) for path, _ in pairs], [lay for _, lay in pairs], params, clamp_length=args.clamp_length, leaf_half_lengths=leaves
        )
    else:
        law = LayoutLaw(leaf_half_lengths=leaves)
    return replace(params, layout_law=law)


def _numbers(option: str, texts) -> tuple:
    """The numbers [m] of an option that takes several, or an :class:`ExleafError` naming it."""
    return tuple(number(f"{option} value", t, text=True) for t in texts or ())


def _taper(text):
    """``--taper TC,TE,S1`` as a :class:`exleaf.geometry.leaf_taper.LeafTaper` (None if not given)."""
    if text is None:
        return None
    parts = text.split(",")
    if len(parts) != 3:
        raise ExleafError(f"--taper takes 'TC,TE,S1' (centre thickness, end thickness, taper start) in metres, got {text!r}")
    return LeafTaper(*_numbers("--taper", parts))
