"""The time-series log of a run, its metrics, and saving without pickle.

A :class:`Log` holds named series sampled at the control instants: ``log.time`` (s)
and ``log["obs.wrench"]`` (an ``(N, 3)`` array), ``log["true.tip_pose"]``... Names are
prefixed by where they came from: ``obs.`` (what the controller saw), ``cmd.`` (what it
commanded), ``ctrl.`` (its diagnostics), ``true.`` (the plant's truth). ``save`` writes
one ``.npz`` file (arrays plus a JSON metadata string, loadable with
``allow_pickle=False``) atomically; ``to_csv`` flattens vectors into columns.

Storage is columnar: each series is a preallocated ``float64`` array, grown in chunks
(doubling), filled with NaN where a row did not carry the series. A group of signals
that arrives as one :class:`~interact.signals.SignalRecord` (the arm's observation, the
hybrid controller's diagnostics, the plant's truth) is stored as one block, its whole
flat vector written in one operation; ``log[name]`` is then a view of the block's
columns.
"""

from __future__ import annotations

import io
import json
import zipfile
import zlib
from collections.abc import Iterable, Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from interact._io import atomic_write_bytes, atomic_write_text
from interact.errors import ConfigurationError, LogFormatError, SignalError
from interact.signals import SignalLayout, SignalRecord

__all__ = ["Log", "peak", "rms", "settling_time"]

_META_KEY = "__meta__"
_TIME_KEY = "time"
_FIRST_CAPACITY = 1024
_UNSEEN: Any = object()  # a layout the log has not decided on yet


def _nan_array(rows: int, shape: tuple[int, ...]) -> np.ndarray:
    return np.full((rows, *shape), np.nan)


class _Block:
    """The columns of one record layout under one prefix: a ``(capacity, size)`` array."""

    def __init__(self, prefix: str, layout: SignalLayout, rows: int):
        self.prefix = prefix
        self.layout = layout
        self.array = _nan_array(rows, (layout.size,))

    @property
    def names(self) -> list[str]:
        """The prefixed series names."""
        return [self.prefix + name for name in self.layout.names]

    def grow(self, rows: int, used: int) -> None:
        bigger = _nan_array(rows, (self.layout.size,))
        bigger[:used] = self.array[:used]
        self.array = bigger

    def series(self, name: str, used: int) -> np.ndarray:
        """Return the rows of prefixed series ``name``: a view, ``(used, *shape)``."""
        entry = self.layout.entry(name[len(self.prefix) :])
        columns = self.array[:used, entry.start : entry.stop]
        return columns[:, 0] if not entry.shape else columns.reshape((used, *entry.shape))


class Log:
    """Named time series of one run.

    Args:
        metadata: JSON-serialisable facts about the run (parameters, seeds, versions).
    """

    def __init__(self, metadata: Mapping[str, Any] | None = None):
        self.metadata: dict[str, Any] = dict(metadata or {})
        self._used = 0
        self._capacity = _FIRST_CAPACITY
        self._time = np.full(self._capacity, np.nan)
        self._columns: dict[str, np.ndarray] = {}  # name -> (capacity, *shape)
        # (prefix, layout) -> its block, or None: write per name
        self._blocks: dict[tuple[str, SignalLayout], _Block | None] = {}
        self._in_block: dict[str, _Block] = {}  # name -> its block

    # --------------------------------------------------------------- writing

    def append(self, t: float, values: Mapping[str, Any]) -> None:
        """Record ``values`` (name -> number or array) at time ``t`` (s).

        A series that first appears late is NaN for the earlier samples, and one that a
        row leaves out is NaN in that row, so every series has one row per time stamp.

        Raises:
            ConfigurationError: A series changes shape.
        """
        self.append_groups(t, (("", values),))

    def append_groups(self, t: float, groups: Sequence[tuple[str, Mapping[str, Any]]]) -> None:
        """Record one row from several sources, each name prefixed (``"obs."``, ...).

        A :class:`~interact.signals.SignalRecord` source is stored as one block; any
        other mapping one series per name.
        """
        row = self._used
        if row == self._capacity:
            self._grow()
        self._time[row] = t
        blocks = self._blocks
        for prefix, values in groups:
            if isinstance(values, SignalRecord):
                block = blocks.get((prefix, values.layout), _UNSEEN)
                if block is _UNSEEN:
                    block = self._block(prefix, values.layout)
                if block is not None:
                    block.array[row] = values.vector
                    continue
            for name, value in values.items():
                key = prefix + name if prefix else name
                column = self._columns.get(key)
                if column is None:
                    column = self._new_series(key, value)
                try:
                    column[row] = value
                except (ValueError, TypeError) as error:
                    raise ConfigurationError(
                        "series", key, f"changed shape: {np.shape(value)} after {column.shape[1:]}"
                    ) from error
        self._used = row + 1

    def _block(self, prefix: str, layout: SignalLayout) -> _Block | None:
        key = (prefix, layout)
        if key in self._blocks:
            return self._blocks[key]
        block = _Block(prefix, layout, self._capacity)
        if any(name in self for name in block.names):
            # Some names are stored already (another layout, or loose values): write
            # this layout's values one series at a time.
            self._blocks[key] = None
            return None
        self._blocks[key] = block
        for name in block.names:
            self._in_block[name] = block
        return block

    def _new_series(self, name: str, value: Any) -> np.ndarray:
        block = self._in_block.get(name)
        if block is not None:
            # A name of a block now arrives loose: the block becomes plain columns.
            self._dissolve(block)
            return self._columns[name]
        column = self._columns[name] = _nan_array(self._capacity, np.shape(value))
        return column

    def _dissolve(self, block: _Block) -> None:
        for name in block.names:
            entry = block.layout.entry(name[len(block.prefix) :])
            column = _nan_array(self._capacity, entry.shape)
            column[: self._used] = block.series(name, self._used)
            self._columns[name] = column
            del self._in_block[name]
        for key, candidate in self._blocks.items():
            if candidate is block:
                self._blocks[key] = None

    def _grow(self) -> None:
        used, rows = self._used, 2 * self._capacity
        time = np.full(rows, np.nan)
        time[:used] = self._time[:used]
        self._time = time
        for name, column in self._columns.items():
            bigger = _nan_array(rows, column.shape[1:])
            bigger[:used] = column[:used]
            self._columns[name] = bigger
        for block in self._blocks.values():
            if block is not None:
                block.grow(rows, used)
        self._capacity = rows

    # --------------------------------------------------------------- reading

    def __len__(self) -> int:
        return self._used

    @property
    def time(self) -> np.ndarray:
        """Time stamps (s)."""
        return self._time[: self._used]

    @property
    def names(self) -> list[str]:
        """Names of the recorded series."""
        return sorted({*self._columns, *self._in_block})

    def __contains__(self, name: object) -> bool:
        return name in self._columns or name in self._in_block

    def __getitem__(self, name: str) -> np.ndarray:
        column = self._columns.get(name)
        if column is not None:
            return column[: self._used]
        block = self._in_block.get(name)
        if block is None:
            raise SignalError(name, self.names)
        return block.series(name, self._used)

    def window(self, start: float, stop: float) -> np.ndarray:
        """Boolean mask of the samples with ``start <= t < stop``."""
        t = self.time
        return (t >= start) & (t < stop)

    # ------------------------------------------------------------ persistence

    def save(self, path: str | Path) -> Path:
        """Write the log to ``path`` (``.npz`` appended if missing), atomically."""
        path = Path(path)
        if path.suffix != ".npz":
            path = path.with_suffix(path.suffix + ".npz")
        arrays = {name: self[name] for name in self.names}
        if _TIME_KEY in arrays or _META_KEY in arrays:
            raise ConfigurationError("series name", _TIME_KEY, "is reserved")
        buffer = io.BytesIO()
        meta = json.dumps(self.metadata, sort_keys=True, default=_json_default)
        arrays = {_TIME_KEY: self.time, _META_KEY: np.array(meta), **arrays}
        np.savez_compressed(buffer, allow_pickle=False, **arrays)
        atomic_write_bytes(path, buffer.getvalue())
        return path

    @classmethod
    def load(cls, path: str | Path) -> Log:
        """Read a log written by :meth:`save` (no pickle involved).

        Anything else is refused with :class:`~interact.errors.LogFormatError` before
        more memory is allocated than the file can hold: each array's declared size is
        checked against the archive's own sizes first.

        Raises:
            FileNotFoundError: No file at ``path``.
            LogFormatError: Not an ``.npz`` archive, no or bad metadata, no time stamps,
                an array that is not numeric, larger than the file can hold, or a series
                whose length differs from the time stamps'.
        """
        path = Path(path)
        label = str(path)
        if not path.is_file():
            raise FileNotFoundError(f"no log file at {label!r}")
        if not zipfile.is_zipfile(path):
            raise LogFormatError(label, "not an .npz archive")
        try:
            with zipfile.ZipFile(path) as archive:
                arrays = {
                    info.filename.removesuffix(".npy"): _read_member(archive, info, label)
                    for info in archive.infolist()
                }
        except (
            zipfile.BadZipFile,
            zlib.error,
            EOFError,
            OSError,
            ValueError,
            NotImplementedError,  # a compression method zipfile lacks
            RuntimeError,  # an encrypted entry
        ) as error:
            if isinstance(error, LogFormatError):
                raise
            raise LogFormatError(label, f"a damaged archive ({error})") from None
        meta, time = arrays.pop(_META_KEY, None), arrays.pop(_TIME_KEY, None)
        if meta is None or meta.dtype.kind != "U" or meta.shape != ():
            raise LogFormatError(label, f"no {_META_KEY!r} text entry")
        try:
            metadata = json.loads(str(meta))
        except json.JSONDecodeError as error:
            raise LogFormatError(label, f"{_META_KEY!r} is not JSON ({error})") from None
        if not isinstance(metadata, dict):
            raise LogFormatError(label, f"{_META_KEY!r} is not a JSON object")
        if time is None or time.ndim != 1 or time.dtype.kind not in "fiub":
            raise LogFormatError(label, f"no numeric 1-D {_TIME_KEY!r} series")
        log = cls(metadata)
        log._used = log._capacity = len(time)
        log._time = np.array(time, dtype=float)
        for name, values in arrays.items():
            if values.dtype.kind not in "fiub" or values.ndim == 0:
                raise LogFormatError(label, f"series {name!r} is not a numeric array")
            if len(values) != len(time):
                raise LogFormatError(
                    label, f"series {name!r} has {len(values)} rows for {len(time)} time stamps"
                )
            log._columns[name] = np.array(values, dtype=float)
        return log

    def to_csv(self, path: str | Path, names: Iterable[str] | None = None) -> Path:
        """Write ``time`` and the chosen series as CSV columns (vectors flattened)."""
        chosen = list(names) if names is not None else self.names
        columns = [self.time[:, None]]
        header = ["time"]
        for name in chosen:
            array = self[name].reshape(len(self), -1)
            columns.append(array)
            header += (
                [name] if array.shape[1] == 1 else [f"{name}[{i}]" for i in range(array.shape[1])]
            )
        table = np.hstack(columns) if columns else np.empty((0, 0))
        buffer = io.StringIO()
        buffer.write(",".join(header) + "\n")
        np.savetxt(buffer, table, delimiter=",", fmt="%.9g")
        atomic_write_text(Path(path), buffer.getvalue())
        return Path(path)


def _read_member(archive: zipfile.ZipFile, info: zipfile.ZipInfo, label: str) -> np.ndarray:
    """One ``.npy`` entry of a log archive, its declared size checked before reading.

    The ``.npy`` header declares the array's shape; the archive's directory gives the
    entry's size, and deflate inflates at most ~1032:1, so an entry whose header
    declares more bytes than it holds, or that claims to inflate beyond deflate's
    bound, is refused before anything is allocated.
    """
    if not info.filename.endswith(".npy"):
        raise LogFormatError(label, f"entry {info.filename!r} is not an .npy array")
    if info.file_size > _DEFLATE_MAX_RATIO * max(info.compress_size, 1):
        raise LogFormatError(label, f"entry {info.filename!r} claims an impossible size")
    with archive.open(info) as stream:
        version = np.lib.format.read_magic(stream)
        if version == (1, 0):
            shape, fortran, dtype = np.lib.format.read_array_header_1_0(stream)
        else:
            shape, fortran, dtype = np.lib.format.read_array_header_2_0(stream)
        if dtype.hasobject:
            raise LogFormatError(label, f"entry {info.filename!r} holds Python objects")
        declared = int(np.prod(shape, dtype=object)) * dtype.itemsize
        if declared > info.file_size:
            raise LogFormatError(
                label,
                f"entry {info.filename!r} declares {declared} bytes in {info.file_size}",
            )
        data = stream.read(declared)
    if len(data) != declared:
        raise LogFormatError(label, f"entry {info.filename!r} is truncated")
    array = np.frombuffer(data, dtype=dtype)
    return array.reshape(shape, order="F" if fortran else "C")


# Deflate's largest compression ratio (a long run of one byte): about 1032 to 1.
_DEFLATE_MAX_RATIO = 1100


def _json_default(value: Any) -> Any:
    if isinstance(value, np.ndarray):
        return value.tolist()
    if isinstance(value, np.generic):
        return value.item()
    raise TypeError(f"cannot store {type(value).__name__} in log metadata")


# ---------------------------------------------------------------- metrics


def rms(values: np.ndarray, axis: int | None = 0) -> np.ndarray | float:
    """Root mean square, ignoring NaN. Over ``axis`` 0 a ``(N, k)`` array gives k values.

    Seed 004 eq 41 divides by ``N - 1``; for the thousands of samples of a run the
    difference is below 0.1 %, and we use the plain mean.
    """
    result = np.sqrt(np.nanmean(np.square(values), axis=axis))
    return float(result) if np.ndim(result) == 0 else result


def peak(values: np.ndarray) -> float:
    """Largest absolute value, ignoring NaN."""
    return float(np.nanmax(np.abs(values)))


def settling_time(time: np.ndarray, values: np.ndarray, target: float, band: float) -> float:
    """First time after which ``|values - target| <= band`` holds to the end (s).

    Returns ``inf`` if the signal is outside the band at the last sample.
    """
    outside = np.abs(np.asarray(values) - target) > band
    if outside[-1]:
        return float("inf")
    indices = np.flatnonzero(outside)
    return float(time[0]) if indices.size == 0 else float(time[indices[-1] + 1])
