"""Named signals packed in one flat vector: what a plant observes, a controller reports.

A :class:`SignalLayout` fixes, once, the names, shapes and order of a set of signals; a
:class:`SignalRecord` is one set of values in that layout: a read-only
:class:`~collections.abc.Mapping` from a name to its value (a ``float`` for a scalar
signal, a read-only array view otherwise) over one flat ``float64`` vector. A plant or a
controller that reports the same signals every period builds its record from one flat
list of floats, and :class:`~interact.log.Log` stores the whole vector in one operation,
instead of one dictionary entry and one small array per signal.

    layout = SignalLayout([("q", 3), ("in_contact", ())])
    record = layout.record([0.1, 0.2, 0.3, 1.0])
    record["q"]           # array([0.1, 0.2, 0.3]), read-only
    record["in_contact"]  # 1.0
"""

from __future__ import annotations

from abc import ABCMeta
from collections.abc import Iterator, Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import ArrayLike

from interact.errors import ConfigurationError, SignalError

__all__ = ["ArrayRecord", "SignalLayout", "SignalRecord"]


@dataclass(frozen=True)
class _Entry:
    """Where one signal lies in the flat vector."""

    start: int
    stop: int
    shape: tuple[int, ...]


class SignalLayout:
    """The names, shapes and order of a set of signals.

    Attributes:
        names: The names in order.
        name_set: The same, as a frozenset.
        size: The length of the flat vector.
        scalars_only: Whether every signal is a scalar (the vector is the values).

    Args:
        signals: ``(name, shape)`` pairs in order; a shape is ``()`` for a scalar, an
            int ``k`` for a vector of ``k``, or a tuple.

    Raises:
        ConfigurationError: A repeated name, or a shape that is not non-negative ints.
    """

    def __init__(self, signals: Sequence[tuple[str, int | tuple[int, ...]]]):
        entries: dict[str, _Entry] = {}
        offset = 0
        for name, shape in signals:
            dims = (shape,) if isinstance(shape, int) else tuple(shape)
            if any(not isinstance(d, int) or d < 0 for d in dims):
                raise ConfigurationError("shape", shape, f"of signal {name!r} must be ints >= 0")
            if name in entries:
                raise ConfigurationError("signals", name, "each name may appear once")
            size = int(np.prod(dims)) if dims else 1
            entries[name] = _Entry(offset, offset + size, dims)
            offset += size
        self._entries = entries
        self.names: tuple[str, ...] = tuple(entries)
        self.name_set: frozenset[str] = frozenset(entries)
        self.size = offset
        self.scalars_only = all(not entry.shape for entry in entries.values())

    def __repr__(self) -> str:
        return f"SignalLayout({[(n, e.shape) for n, e in self._entries.items()]})"

    def entry(self, name: str) -> _Entry:
        """Where ``name`` lies; raises SignalError listing the names."""
        try:
            return self._entries[name]
        except KeyError:
            raise SignalError(name, self._entries) from None

    def record(self, values: ArrayLike) -> SignalRecord:
        """Return a record over ``values`` (``size`` numbers, copied into a new vector)."""
        vector = np.array(values, dtype=float)
        if vector.shape != (self.size,):
            raise ConfigurationError(
                "values", vector.shape, f"a record of this layout needs shape ({self.size},)"
            )
        return SignalRecord(self, vector)


class _RecordType(ABCMeta):
    """The metaclass of :class:`SignalRecord`: ``isinstance`` by inheritance alone.

    A :class:`~collections.abc.Mapping`'s ABC machinery costs ~0.2 us an ``isinstance``
    (a Python call); the log, the loop and the plants ask "is this a record?" several
    times a control period. Records have no virtual subclasses, so the type's own check
    (C, ~0.08 us) gives the same answers.
    """

    __instancecheck__ = type.__instancecheck__
    __subclasscheck__ = type.__subclasscheck__


class SignalRecord(Mapping[str, Any], metaclass=_RecordType):
    """One set of values of a :class:`SignalLayout`: name -> float or read-only view.

    Args:
        layout: The layout.
        vector: The flat vector (``layout.size`` floats); the record takes it over and
            makes it read-only.

    Attributes:
        layout: The layout.
        vector: The flat vector.
    """

    __slots__ = ("layout", "vector")

    def __init__(self, layout: SignalLayout, vector: np.ndarray):
        vector.setflags(write=False)
        self.layout = layout
        self.vector = vector

    def __getitem__(self, name: str) -> Any:
        entry = self.layout._entries.get(name)
        if entry is None:
            raise KeyError(name)
        if not entry.shape:
            return float(self.vector[entry.start])
        view = self.vector[entry.start : entry.stop]
        return view if len(entry.shape) == 1 else view.reshape(entry.shape)

    def __iter__(self) -> Iterator[str]:
        return iter(self.layout.names)

    def __len__(self) -> int:
        return len(self.layout.names)

    def __contains__(self, name: object) -> bool:
        return name in self.layout._entries

    def __repr__(self) -> str:
        return f"{type(self).__name__}({dict(self)})"


class ArrayRecord(SignalRecord):
    """A :class:`SignalRecord` whose every value is a read-only array view (0-d for a scalar).

    For a plant whose observation promises arrays (the rigs' sensor readings): a value
    is a view of the flat vector, made when first asked for and the same object after.
    The log and the controllers that know records read :attr:`vector` and make no view.
    """

    __slots__ = ("_views",)

    def __init__(self, layout: SignalLayout, vector: np.ndarray):
        vector.setflags(write=False)  # SignalRecord's, spelled out (a hot path)
        self.layout = layout
        self.vector = vector
        self._views: dict[str, np.ndarray] | None = None  # made on the first look-up

    def __getitem__(self, name: str) -> np.ndarray:
        views = self._views
        if views is None:
            views = self._views = {}
        view = views.get(name)
        if view is None:
            entry = self.layout._entries.get(name)
            if entry is None:
                raise KeyError(name)
            view = views[name] = self.vector[entry.start : entry.stop].reshape(entry.shape)
        return view
