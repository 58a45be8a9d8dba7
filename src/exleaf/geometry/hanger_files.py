"""Hangers and hanger geometries from descriptions: hanger files, inline objects, spring files.

A hanger file (``data/hangers/*.json``) or its object inline gives :class:`Hangers`
(:func:`hangers_from_dict`, :func:`load_hangers`, :func:`hangers_from_value`); a description's
``beam`` block on them gives the :class:`HangerGeometry` (:func:`geometry_from_dict`), from the
camber and seat it names or from the leaf-stack spring it names (:func:`geometry_for_spring`).
Bad input is reported as a one-line :class:`~exleaf.errors.ExleafError`.
"""

from __future__ import annotations

from pathlib import Path

from ..errors import ExleafError
from ..paths import find_data_file
from ..validate import check_keys, read_json
from .beam import layered_bending_stiffness, nip_preload, tip_coupled_response
from .hanger import HangerGeometry, HangerProfile, Hangers
from .hanger_split import read_vertical_share
from .layout import Layout
from .stack import load_spring


def hangers_from_dict(d, name: str = "") -> Hangers:
    """Build :class:`Hangers` from a JSON-like dict; unknown keys are refused.

    Keys: ``layout`` ``{"a": m, "b": m}``, ``front`` and ``rear`` profiles
    ``{"kind": "flat"|"arc", "radius": m}`` (or ``hangers`` for both at once), ``source``,
    optional ``name`` and ``note``.
    """
    if not isinstance(d, dict):
        raise ExleafError("hanger file must hold a JSON object")
    if d.get("kind") == "eye_shackle":
        raise ExleafError("this is an eye-and-shackle file (exleaf.geometry.shackle.load_eye_shackle), not hangers")
    unknown = sorted(set(d) - {"name", "source", "layout", "front", "rear", "hangers", "note"})
    if unknown:
        raise ExleafError(f"hanger file: unknown key(s) {', '.join(unknown)}")
    lay = d.get("layout")
    if not isinstance(lay, dict) or set(lay) != {"a", "b"}:
        raise ExleafError('hanger file needs layout {"a": m, "b": m}')
    if "hangers" in d:
        if "front" in d or "rear" in d:
            raise ExleafError("hanger file: give either 'hangers' or 'front' and 'rear'")
        front = rear = HangerProfile.from_dict(d["hangers"], "hangers")
    else:
        if "front" not in d or "rear" not in d:
            raise ExleafError("hanger file needs 'front' and 'rear' profiles (or 'hangers')")
        front = HangerProfile.from_dict(d["front"], "front hanger")
        rear = HangerProfile.from_dict(d["rear"], "rear hanger")
    return Hangers(Layout(lay["a"], lay["b"]), front, rear, d.get("source", ""), str(d.get("name", name)))


def load_hangers(path) -> Hangers:
    """Read a hanger geometry JSON file (``data/hangers/*.json``)."""
    path = Path(path)
    d = read_json(path, "hanger file")
    return hangers_from_dict(d, name=path.stem)


def hangers_from_value(h, base: Path) -> Hangers:
    """Hangers named in a description: a hanger file (path relative to ``base``, or a name in
    ``data/hangers``) or the file's object inline."""
    if isinstance(h, dict):
        return hangers_from_dict(h, name="inline")
    if not isinstance(h, str):
        raise ExleafError("hangers must be a hanger file (path or name in data/hangers) or an inline object")
    path = Path(base) / h
    return load_hangers(path if path.is_file() else find_data_file(h, "hangers"))


def geometry_from_dict(beam: dict, hangers: Hangers, base: Path) -> HangerGeometry:
    """The :class:`HangerGeometry` of a description's ``beam`` block on ``hangers``.

    ``beam``: ``{"camber_radius": m (null: straight), "seat": "pinned"|"clamped",
    "clamp_half_length": m}``, or ``{"stack": spring file, "beam": "stack"|"layered"|"design"}``
    (:func:`geometry_for_spring`; the spring file's path relative to ``base`` or a name in
    ``data/springs``); either may add ``"vertical_share"`` (clamped seat: the front hanger's
    measured share of the vertical seat force).
    """
    check_keys(beam, {"camber_radius", "seat", "clamp_half_length", "stack", "beam", "vertical_share"}, "beam")
    share = read_vertical_share(beam.get("vertical_share"), base)
    stack = stack_from_beam(beam, base)
    if stack is not None:
        return geometry_for_spring(stack, hangers, beam.get("beam", "stack"), vertical_share=share)
    if "camber_radius" not in beam:
        raise ExleafError("beam needs 'camber_radius' [m] (null: straight) or 'stack'")
    return HangerGeometry(hangers, beam["camber_radius"], beam.get("seat", "pinned"), beam.get("clamp_half_length", 0.0), vertical_share=share)


def stack_from_beam(beam: dict, base: Path):
    """The leaf-stack description a ``beam`` block names (``"stack"``: a spring file's path
    relative to ``base`` or a name in ``data/springs``), or None when it names none."""
    if "stack" not in beam:
        return None
    path = Path(base) / beam["stack"]
    return load_spring(str(path) if path.is_file() else beam["stack"])


def geometry_for_spring(spring, hangers: Hangers, beam: str = "stack", vertical_share: float | None = None) -> HangerGeometry:
    """The hanger geometry of a leaf-stack spring description on a pair of hangers.

    Parameters
    ----------
    spring : object
        With ``camber_radius`` [m], ``clamp.half_length`` [m], ``leaves`` and ``material.E``
        (:class:`exleaf.geometry.stack.SpringStack`).
    hangers : Hangers
    beam : {"stack", "layered", "design"}
        ``stack``: the beam as the spring is built: a clamped seat (pinned if the clamp has no
        length) and, if the leaves touch along their length, the layered stack's ``EI(s)`` and
        the nip's preload of the free shape (:func:`~exleaf.geometry.beam.nip_preload`), if they touch only at their
        tips (``contact == "tip"``), :func:`~exleaf.geometry.beam.tip_coupled_response` (its nip preload is not
        modelled: the free shape is the built arc); ``layered``: the layered ``EI(s)`` and nip
        preload whatever the contact; ``design``: the design formulas of :mod:`exleaf.geometry.hanger` as written, a pinned
        seat, uniform ``EI`` and the built arc.
    vertical_share : float, optional
        A measured front share of the vertical seat force (:class:`HangerGeometry`).
    """
    if beam == "design":
        return HangerGeometry(hangers, spring.camber_radius, "pinned", vertical_share=vertical_share)
    if beam not in ("stack", "layered"):
        raise ExleafError(f"beam must be 'stack', 'layered' or 'design', got {beam!r}")
    c = float(spring.clamp.half_length)
    seat = "clamped" if c > 0 else "pinned"
    kinds = {getattr(lf, "contact", "full") for lf in tuple(spring.leaves)[1:]}
    lay = hangers.layout
    if beam == "stack" and kinds == {"tip"}:
        if seat != "clamped":
            raise ExleafError("tip-coupled leaves need a clamp of some length (clamped seat)")
        gf, af = tip_coupled_response(spring.leaves, spring.material.E, lay.a, c)
        gr, ar = tip_coupled_response(spring.leaves, spring.material.E, lay.b, c)
        return HangerGeometry(hangers, spring.camber_radius, seat, c, response=((gf, gr), (af, ar)), vertical_share=vertical_share)
    if beam == "stack" and len(kinds) > 1:
        raise ExleafError("a stack mixing full and tip contact is not modelled; use beam='layered'")
    return HangerGeometry(
        hangers,
        spring.camber_radius,
        seat,
        c,
        bending_stiffness=layered_bending_stiffness(spring.leaves, spring.material.E),
        preload=nip_preload(spring.leaves, c, (lay.a, lay.b)),
        vertical_share=vertical_share,
    )


def load_geometry(path, camber_radius: float | None = None, seat: str = "pinned", clamp_half_length: float = 0.0) -> HangerGeometry:
    """A hanger file and the spring's camber radius [m] as a :class:`HangerGeometry`."""
    return HangerGeometry(load_hangers(path), camber_radius, seat, clamp_half_length)
