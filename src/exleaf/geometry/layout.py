"""The hanger layout of a simply supported spring: front and rear spacing from the axle seat."""

from __future__ import annotations

from dataclasses import dataclass

from ..errors import ExleafError
from ..validate import number


@dataclass(frozen=True)
class Layout:
    """Hanger layout of a simply supported spring (seed Fig. 3.25, Table 3.4).

    Attributes
    ----------
    a : float
        Front spacing, axle seat to front hanger [m].
    b : float
        Rear spacing, axle seat to rear hanger [m].
    """

    a: float
    b: float

    def __post_init__(self):
        for name in ("a", "b"):
            v = number(f"layout {name}", getattr(self, name))
            if v <= 0:
                raise ExleafError(f"layout spacing {name} must be positive, got {v} m")
            object.__setattr__(self, name, v)

    @property
    def loaded_length(self) -> float:
        """Loaded length L = a + b [m]."""
        return self.a + self.b

    @classmethod
    def parse(cls, text: str) -> "Layout":
        """Read ``"A,B"`` (metres), as the command line's ``--layout`` takes it."""
        parts = text.split(",")
        if len(parts) != 2:
            raise ExleafError(f"--layout takes two spacings 'A,B' in metres, got {text!r}")
        return cls(*(number("layout spacing", p, text=True) for p in parts))
