"""Connector kinds: which force law a leaf-spring connector carries, and how it is evaluated.

A kind is written ``<law>/<engine>``: the law (``epls``, ``epls_variable``, ``masing``,
``linear``, ``exudyn-friction``, ``network``) and whether the connector's force is a compiled symbolic expression
(``compiled``) or a Python force function (``python``).  These strings are the keys of the
vehicle experiment's runs, of its ``metrics.json`` and of the campaign files, so the values
never change; :class:`ConnectorKind` names them and parses them.
"""

from __future__ import annotations

from enum import Enum

from ..errors import ExleafError

COMPILED = "compiled"
PYTHON = "python"


class ConnectorKind(str, Enum):
    """A connector kind ``<law>/<engine>``; a member equals (and hashes as) its string value."""

    EPLS_COMPILED = "epls/compiled"
    EPLS_PYTHON = "epls/python"
    EPLS_VARIABLE_COMPILED = "epls_variable/compiled"
    EPLS_VARIABLE_PYTHON = "epls_variable/python"
    MASING_COMPILED = "masing/compiled"
    MASING_PYTHON = "masing/python"
    LINEAR_PYTHON = "linear/python"
    #: Exudyn's native friction spring (its own connector, no Python in a step)
    EXUDYN_FRICTION_COMPILED = "exudyn-friction/compiled"
    NETWORK_PYTHON = "network/python"
    NETWORK_COMPILED = "network/compiled"

    # written, formatted and printed as the bare value (as the standard library's StrEnum)
    __str__ = str.__str__
    __format__ = str.__format__

    @property
    def law(self) -> str:
        """The force law's part of the kind (``epls``, ``masing``, ...)."""
        return self.value.split("/")[0]

    @property
    def compiled(self) -> bool:
        """True for a compiled symbolic force expression, False for a Python force function."""
        return self.value.split("/")[1] == COMPILED

    @classmethod
    def of(cls, law: str, compiled: bool) -> "ConnectorKind":
        """The kind of ``law`` compiled or as a Python force function."""
        return cls.parse(f"{law}/{COMPILED if compiled else PYTHON}")

    @classmethod
    def parse(cls, text, where: str = "connector") -> "ConnectorKind":
        """The kind named ``text``, or an :class:`~exleaf.errors.ExleafError` naming the known ones."""
        try:
            return cls(text)
        except ValueError:
            raise ExleafError(f"{where}: unknown connector kind {text!r}; known: {', '.join(k.value for k in cls)}") from None


#: The connectors of the vehicle experiment, in the order its runs and tables list them.
VEHICLE_CONNECTORS = tuple(k for k in ConnectorKind if k is not ConnectorKind.NETWORK_COMPILED)


def parse_connector_kinds(values, allowed=tuple(ConnectorKind), where: str = "connectors") -> tuple[ConnectorKind, ...]:
    """Every entry of ``values`` as a :class:`ConnectorKind` among ``allowed``; an
    :class:`~exleaf.errors.ExleafError` naming all unknown ones (or an empty list) at once."""
    values = tuple(values)
    bad = [v for v in values if v not in allowed]
    if bad or not values:
        raise ExleafError(f"unknown connector(s) {bad or '(none given)'}; known: {', '.join(str(k) for k in allowed)}")
    return tuple(ConnectorKind(v) for v in values)
