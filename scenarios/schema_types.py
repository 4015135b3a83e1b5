"""The rows of the scenario schema: a :class:`Key` (a leaf) and a :class:`Section`."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

__all__ = ["RIGID", "SCHEMA_VERSION", "Key", "Section"]

SCHEMA_VERSION = 1
RIGID = "rigid"


@dataclass(frozen=True)
class Key:
    """One leaf key of the scenario file.

    Parameters
    ----------
    path : str
        Dotted path, e.g. ``"gearset.teeth.sun"``.
    kind : {'int', 'float', 'floats', 'bool', 'str', 'choice', 'stiffness'}
        Value type; ``'stiffness'`` is a number >= 0 or the string ``'rigid'`` (infinite);
        ``'floats'`` a list of numbers, each within the bounds (per-planet values; the loader
        checks there is one per planet).
    unit : str
        Unit of the value in the file (also spelled in the key's name).
    si : float
        Factor converting the file's unit to SI.
    gt, ge, lt, le : float or None
        Exclusive and inclusive bounds, in the file's unit.
    choices : tuple
        Allowed values of a ``'choice'``.
    default : object
        Value taken when the key is absent (file units).
    required : bool
        The key must be given (when its section applies).
    nullable : bool
        ``null`` is a valid value (meaning "derive it").
    when : tuple or None
        ``(other_key, values)``: required while ``other_key`` has one of ``values``.
    doc : str
        One-line description.
    """

    path: str
    kind: str
    unit: str = "-"
    si: float = 1.0
    gt: float | None = None
    ge: float | None = None
    lt: float | None = None
    le: float | None = None
    choices: tuple[Any, ...] = ()
    default: Any = None
    required: bool = False
    nullable: bool = False
    when: tuple[str, tuple[Any, ...]] | None = None
    doc: str = ""


@dataclass(frozen=True)
class Section:
    """One section (mapping) of the scenario file.

    Parameters
    ----------
    path : str
        Dotted path; ``""`` is the document itself.
    presence : bool
        Being present means something (a fault, an eccentricity); absent, its keys take no
        defaults and its required keys are not asked for.
    alternatives : tuple of tuple of str
        Groups of child key names of which exactly one group must be given.
    doc : str
        One-line description.
    """

    path: str
    presence: bool = False
    alternatives: tuple[tuple[str, ...], ...] = ()
    doc: str = ""


def _number(path: str, unit: str = "-", si: float = 1.0, **kw: Any) -> Key:
    return Key(path, "float", unit, si, **kw)


def _numbers(path: str, unit: str = "-", si: float = 1.0, **kw: Any) -> Key:
    return Key(path, "floats", unit, si, default=(), **kw)


def _integer(path: str, **kw: Any) -> Key:
    return Key(path, "int", **kw)


def _choice(path: str, choices: tuple[Any, ...], **kw: Any) -> Key:
    return Key(path, "choice", choices=choices, **kw)
