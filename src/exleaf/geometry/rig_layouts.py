"""The rig's seven hanger layouts (``data/layouts.json``).

Four are the seed's Table 3.4 (``normal``, ``min``, ``pos3``, ``pos5``; also
:data:`exleaf.params.TABLE_3_4`); ``pos1``, ``pos2`` and ``pos4`` lie between them (our choice,
the file's ``source`` says so).  Ordered by loaded length: min, pos1, pos2, pos3, normal, pos4,
pos5.
"""

from __future__ import annotations

import json
from pathlib import Path

from ..errors import ExleafError
from ..params import Layout
from ..paths import data_dir


def load_layouts(path=None) -> dict:
    """All named layouts, ordered by loaded length: ``{name: Layout}``.

    ``path`` defaults to ``layouts.json`` in :func:`exleaf.paths.data_dir`.
    """
    path = data_dir() / "layouts.json" if path is None else path
    try:
        d = json.loads(Path(path).read_text())
    except FileNotFoundError:
        raise ExleafError(f"layout file not found: {path}") from None
    except json.JSONDecodeError as e:
        raise ExleafError(f"broken JSON in {path}: {e.msg} at line {e.lineno}") from None
    out = {}
    for name, v in d.get("layouts", {}).items():
        if not isinstance(v, dict) or set(v) != {"a", "b"}:
            raise ExleafError(f'layout {name!r} in {path} must be {{"a": m, "b": m}}')
        out[name] = Layout(v["a"], v["b"])
    return dict(sorted(out.items(), key=lambda kv: kv[1].loaded_length))


def get_layout(name_or_spacings: str) -> Layout:
    """A layout by name (``normal``, ``min``, ``pos1`` ... ``pos5``) or as ``"A,B"`` in metres."""
    layouts = load_layouts()
    if name_or_spacings in layouts:
        return layouts[name_or_spacings]
    if "," in name_or_spacings:
        return Layout.parse(name_or_spacings)
    raise ExleafError(f"unknown layout {name_or_spacings!r}; known: {', '.join(layouts)} or 'A,B' in m")
