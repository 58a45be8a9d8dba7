"""Line numbers of the keys of a TOML file, so that campaign errors can name the line.

:mod:`tomllib` parses a file into plain dicts and keeps no positions.  This module scans the
text once more, line by line, and records where every key is defined: table headers
(``[a.b]``), arrays of tables (``[[runs]]``, the n-th one becoming index ``n``) and
``key = value`` lines (dotted and quoted keys too).  It only runs on text that :mod:`tomllib`
has accepted, so it can stay small: it skips the bodies of multi-line strings and arrays and
does not interpret values.

A key path is a tuple such as ``("runs", 1, "parameters", "yield_fraction")``;
:meth:`KeyLines.line` falls back to the nearest enclosing key it knows (an element of a
multi-line array gets the line of its key).
"""

from __future__ import annotations

import re

_BARE = re.compile(r"[A-Za-z0-9_-]+")


def _split_key(text: str) -> list[str]:
    """``a."b.c".d`` -> ``["a", "b.c", "d"]`` (whitespace around the dots allowed)."""
    parts, i, n = [], 0, len(text)
    while i < n:
        c = text[i]
        if c in " \t.":
            i += 1
            continue
        if c in "\"'":
            j = text.index(c, i + 1)
            parts.append(text[i + 1 : j])
            i = j + 1
            continue
        m = _BARE.match(text, i)
        if not m:
            break
        parts.append(m.group(0))
        i = m.end()
    return parts


def _key_end(line: str) -> int:
    """Index of the ``=`` that ends the key of a ``key = value`` line, or -1."""
    quote = None
    for i, c in enumerate(line):
        if quote:
            if c == quote:
                quote = None
        elif c in "\"'":
            quote = c
        elif c == "=":
            return i
        elif c == "#":
            return -1
    return -1


class _ValueScanner:
    """Tracks whether a value continues on the next line (open brackets, triple quotes)."""

    def __init__(self):
        self.depth = 0
        self.triple = None

    @property
    def open(self) -> bool:
        return self.depth > 0 or self.triple is not None

    def feed(self, text: str) -> None:
        i, n = 0, len(text)
        while i < n:
            if self.triple:
                j = text.find(self.triple, i)
                if j < 0:
                    return
                self.triple, i = None, j + 3
                continue
            c = text[i]
            if text.startswith('"""', i) or text.startswith("'''", i):
                self.triple, i = text[i : i + 3], i + 3
            elif c in "\"'":
                j = i + 1
                while j < n and text[j] != c:
                    j += 2 if (c == '"' and text[j] == "\\") else 1
                i = j + 1
            elif c == "#":
                return
            else:
                if c in "[{":
                    self.depth += 1
                elif c in "]}":
                    self.depth -= 1
                i += 1


class KeyLines:
    """Where each key of a TOML text is defined.

    Parameters
    ----------
    text : str
        TOML source that :func:`tomllib.loads` accepts.
    """

    def __init__(self, text: str):
        self._lines: dict[tuple, int] = {}
        arrays: dict[tuple, int] = {}
        table: tuple = ()
        scanner = _ValueScanner()
        for number, raw in enumerate(text.splitlines(), start=1):
            if scanner.open:
                scanner.feed(raw)
                continue
            line = raw.strip()
            if not line or line.startswith("#"):
                continue
            if line.startswith("["):
                is_array = line.startswith("[[")
                inner = line[2 : line.index("]]")] if is_array else line[1 : line.index("]")]
                raw_parts = _split_key(inner)
                table = self._resolve(raw_parts, arrays, new_array=is_array)
                self._lines.setdefault(table, number)
                if is_array:
                    self._lines.setdefault(table[:-1], number)
                continue
            eq = _key_end(line)
            if eq < 0:
                continue
            path = table + tuple(_split_key(line[:eq]))
            for end in range(len(table) + 1, len(path) + 1):  # a dotted key defines its prefixes too
                self._lines.setdefault(path[:end], number)
            scanner.feed(line[eq + 1 :])

    @staticmethod
    def _resolve(parts, arrays, new_array):
        resolved, raw = [], ()
        for i, part in enumerate(parts):
            raw += (part,)
            resolved.append(part)
            last = i == len(parts) - 1
            if last and new_array:
                arrays[raw] = arrays.get(raw, -1) + 1
                resolved.append(arrays[raw])
            elif raw in arrays:
                resolved.append(arrays[raw])
        return tuple(resolved)

    def line(self, path) -> int | None:
        """Line number (1-based) of ``path`` or of its nearest known parent; None if unknown."""
        path = tuple(path)
        while path:
            if path in self._lines:
                return self._lines[path]
            path = path[:-1]
        return None


def format_path(path) -> str:
    """``("runs", 1, "signals")`` -> ``runs[1].signals``."""
    out = ""
    for p in path:
        if isinstance(p, int):
            out += f"[{p}]"
        else:
            out += ("." if out else "") + str(p)
    return out
