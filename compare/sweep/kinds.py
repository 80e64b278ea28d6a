"""Task kinds: the parameters a plan may give each kind of task, and the function that runs one.

A kind is the contract between a plan and the code it drives. Its function is called as
``run(params, seed, folder, scratch) -> dict`` with the validated parameters of one task, the
task's integer seed (``None`` for deterministic kinds), a fresh folder for the task's files
and a scratch folder that survives a kill (for checkpoints; deleted once the task is
recorded); it returns the task's scalar observables (``int``, ``float``, ``bool``, ``str``
or ``None``).
"""

from __future__ import annotations

import math
import numbers
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

from meshes.errors import InputError

__all__ = [
    "Kind",
    "Param",
    "base_spec",
    "boolean",
    "choice",
    "fraction",
    "non_negative_int",
    "positive_float",
    "positive_int",
    "text",
]

_MISSING = object()


@dataclass(frozen=True)
class Param:
    """One parameter of a kind.

    Attributes
    ----------
    check : callable
        ``check(value, where) -> value`` normalises one value or raises ``InputError``.
    default : object
        The value used when a plan omits the key; ``REQUIRED`` (the default) makes it mandatory.
    axis : bool
        Axis parameters take a value or a list of values; lists of every axis of a group are crossed.
    doc : str
        One line for error messages and the README.
    """

    check: Callable[[Any, str], Any]
    default: Any = _MISSING
    axis: bool = False
    doc: str = ""

    @property
    def required(self) -> bool:
        return self.default is _MISSING


@dataclass(frozen=True)
class Kind:
    """A kind of task: its name, parameters and run function.

    ``random`` kinds take a ``seeds`` key (a replicate count or a list of replicate labels)
    and receive an integer seed; deterministic kinds receive ``seed=None``.
    """

    name: str
    params: dict[str, Param]
    run: Callable[[dict, int | None, Any, Any], dict]
    random: bool = True
    doc: str = ""
    #: Parameters whose values name the task's folder, in order (the rest only enter its hash).
    label: tuple[str, ...] = field(default=())
    #: ``revision(params)``: the revision of the model a task runs when it is not the first (None):
    #: it enters the task's id and seed, so a finished task of an earlier model is never taken
    #: for one of the revised model.
    revision: Callable[[dict], int | None] | None = None


# -- value checks ------------------------------------------------------------------------------


def _is_int(v) -> bool:
    return isinstance(v, numbers.Integral) and not isinstance(v, bool)


def positive_int(value, where: str) -> int:
    """A strictly positive integer (``bool`` and floats such as ``2.0`` are refused)."""
    if not _is_int(value):
        raise InputError(f"{where}: expected a positive integer, got {value!r}")
    if value <= 0:
        raise InputError(f"{where}: expected a positive integer, got {value}")
    return int(value)


def non_negative_int(value, where: str) -> int:
    """An integer >= 0 (``bool`` and floats are refused)."""
    if not _is_int(value) or value < 0:
        raise InputError(f"{where}: expected a non-negative integer, got {value!r}")
    return int(value)


def boolean(value, where: str) -> bool:
    """``true`` or ``false``."""
    if not isinstance(value, bool):
        raise InputError(f"{where}: expected true or false, got {value!r}")
    return value


def fraction(value, where: str) -> float:
    """A number in [0, 1]."""
    if isinstance(value, bool) or not isinstance(value, numbers.Real) or not 0 <= value <= 1:
        raise InputError(f"{where}: expected a number in [0, 1], got {value!r}")
    return float(value)


def positive_float(value, where: str) -> float:
    """A finite strictly positive number."""
    if isinstance(value, bool) or not isinstance(value, numbers.Real):
        raise InputError(f"{where}: expected a positive number, got {value!r}")
    if not math.isfinite(value) or value <= 0:
        raise InputError(f"{where}: expected a positive finite number, got {value!r}")
    return float(value)


def text(value, where: str) -> str:
    """A non-empty string."""
    if not isinstance(value, str) or not value.strip():
        raise InputError(f"{where}: expected a non-empty string, got {value!r}")
    return value.strip()


def choice(*allowed) -> Callable[[Any, str], Any]:
    """A check accepting exactly one of ``allowed`` (strings or integers; ``True`` is not ``1``)."""
    names = ", ".join(map(str, allowed))

    def check(value, where: str):
        if isinstance(value, bool) or value not in allowed:
            raise InputError(f"{where}: expected one of {names}; got {value!r}")
        return value

    check.__doc__ = f"One of {names}."
    return check


def base_spec(value, where: str) -> str:
    """A base spec string that ``meshes.parse_base`` accepts (checked now, built again in the task)."""
    spec = text(value, where)
    from meshes import parse_base

    try:
        parse_base(spec)
    except InputError as exc:
        raise InputError(f"{where}: {exc}") from None
    return spec
