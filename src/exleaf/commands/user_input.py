"""A user's numbers where they enter the command line: records and layouts, checked once.

Every sub-command that reads a user's record (identify, simulate, envelope, train, studies)
or a layout (identify, simulate, envelope, rig) goes through here, so one rule
(:mod:`exleaf.analysis.record_checks`) judges them all, and one option,
``--accept-unusual``, takes unusual input on purpose.
"""

from __future__ import annotations

from ..analysis.record_checks import ACCEPT_OPTION, check_frame, check_layout, check_record, check_stiffness


def add_accept_option(parser) -> None:
    """Add ``--accept-unusual``."""
    parser.add_argument(
        ACCEPT_OPTION,
        dest="accept_unusual",
        action="store_true",
        help="take a record or layout that looks like mm, kN or compression positive as it is (refused by default: SI units, compression negative)",
    )


def accepted(args) -> bool:
    return bool(getattr(args, "accept_unusual", False))


def read_checked_record(path, args, columns=("time", "displacement", "force")):
    """:func:`exleaf.io.read_record`, then refused in one line when it does not look like a leaf
    spring's record in SI units with compression negative (unless ``--accept-unusual``)."""
    from ..io import read_record

    df = read_record(path, columns=columns)
    check_frame(df, f"record {path}", accepted(args))
    return df


def checked_layout(text: str, args, option: str = "--layout"):
    """``--layout`` (a layout name of ``data/layouts.json``, e.g. ``pos1``, or ``'A,B'`` in m) as a
    :class:`~exleaf.geometry.layout.Layout`, refused outside a leaf spring's spacings."""
    from ..geometry.rig_layouts import get_layout

    layout = get_layout(text)
    check_layout(layout.a, layout.b, f"{option} {text}", accepted(args))
    return layout


__all__ = ["add_accept_option", "accepted", "checked_layout", "check_record", "check_stiffness", "read_checked_record"]
