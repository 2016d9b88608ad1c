"""Reading a library file field by field, so that every refusal names the file, the field and why.

A :class:`Fields` reads one mapping of a :class:`Document`: each read checks the type and range of
one field and returns it as a plain Python value; the keys no read asked for are refused at the end
(:meth:`Fields.refuse_unknown`), so a misspelt field never silently falls back to a default.
"""

import difflib
import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ait.config_error import ConfigError

UNIT_TOLERANCE = 1e-3  # quaternions and directions are written with a few decimals
REQUIRED = object()


class ModelLibraryError(ConfigError):
    """A library file that cannot be used; ``file``, ``field`` (a path like ``grasps[1].approach``)
    and ``reason`` say what to fix."""

    def __init__(self, file: Path, field: str, reason: str):
        self.file, self.field, self.reason = Path(file), field, reason
        super().__init__(f"{file}: {field}: {reason}" if field else f"{file}: {reason}")


Origin = tuple[Path, str]  # a file, and a field path within it


def child_path(parent: str, key: str | int) -> str:
    if isinstance(key, int):
        return f"{parent}[{key}]"
    return f"{parent}.{key}" if parent else key


@dataclass(frozen=True)
class Document:
    """A file's data with its bases merged in, and where each value was written."""

    data: dict
    file: Path  # the file asked for
    origins: Mapping[str, Origin]  # merged field path -> where it was written

    def error(self, parent: str, key: str | int, reason: str) -> ModelLibraryError:
        """An error in field ``key`` of the mapping at ``parent``, placed where that field was
        written, or for a missing field, where its mapping was last written."""
        path = child_path(parent, key)
        if path in self.origins:
            file, written_at = self.origins[path]
        else:
            file, parent_written_at = self.origins.get(parent, (self.file, parent))
            written_at = child_path(parent_written_at, key)
        return ModelLibraryError(file, written_at, reason)


@dataclass(frozen=True)
class Interval:
    """The range a number must lie in, printed the way a reader of the error expects."""

    low: float = -math.inf
    high: float = math.inf
    open_low: bool = False
    open_high: bool = False

    def __contains__(self, x: float) -> bool:
        return ((self.low < x if self.open_low else self.low <= x)
                and (x < self.high if self.open_high else x <= self.high))

    def __str__(self) -> str:
        if self.high == math.inf:
            return f"{'>' if self.open_low else '>='} {self.low:g}"
        opening, closing = "(" if self.open_low else "[", ")" if self.open_high else "]"
        return f"in {opening}{self.low:g}, {self.high:g}{closing}"


ANY = Interval()
POSITIVE = Interval(0.0, open_low=True)
NON_NEGATIVE = Interval(0.0)
FRACTION = Interval(0.0, 1.0)


class Fields:
    """One mapping of a document being read."""

    def __init__(self, document: Document, data: Mapping, path: str = "", opened: list | None = None):
        self._document, self._data, self._path = document, data, path
        self._read: set[str] = set()
        self._opened = [] if opened is None else opened  # all Fields of the document: refuse_unknown
        self._opened.append(self)

    @classmethod
    def of(cls, document: Document) -> "Fields":
        return cls(document, document.data)

    def __contains__(self, key: str) -> bool:
        return key in self._data

    def error(self, key: str | int, reason: str) -> ModelLibraryError:
        return self._document.error(self._path, key, reason)

    def text(self, key: str, default=REQUIRED) -> str:
        value = self._raw(key, default)
        if not isinstance(value, str) or not value.strip():
            raise self.error(key, f"expected non-empty text, got {value!r}")
        return value

    def choice(self, key: str, options: Sequence[str], default=REQUIRED) -> str:
        value = self.text(key, default)
        if value not in options:
            raise self.error(key, f"expected one of {', '.join(options)}, got {value!r}")
        return value

    def flag(self, key: str, default=REQUIRED) -> bool:
        value = self._raw(key, default)
        if not isinstance(value, bool):
            raise self.error(key, f"expected true or false, got {value!r}")
        return value

    def number(self, key: str, interval: Interval = ANY, default=REQUIRED) -> float:
        value = self._raw(key, default)
        if not _is_number(value):
            raise self.error(key, f"expected a number, got {value!r}{_yaml_hint(value)}")
        if value not in interval:
            raise self.error(key, f"must be {interval}, got {value:g}")
        return float(value)

    def integer(self, key: str, interval: Interval = ANY, default=REQUIRED) -> int:
        value = self._raw(key, default)
        if isinstance(value, bool) or not isinstance(value, int):
            raise self.error(key, f"expected a whole number, got {value!r}")
        if value not in interval:
            raise self.error(key, f"must be {interval}, got {value}")
        return value

    def vector(self, key: str, size: int, interval: Interval = ANY, default=REQUIRED) -> tuple[float, ...]:
        value = self._raw(key, default)
        if not isinstance(value, list) or len(value) != size or not all(map(_is_number, value)):
            raise self.error(key, f"expected a list of {size} numbers, got {value!r}{_yaml_hint(value)}")
        if not all(x in interval for x in value):
            raise self.error(key, f"every value must be {interval}, got {value}")
        return tuple(float(x) for x in value)

    def unit_vector(self, key: str) -> tuple[float, float, float]:
        return self._unit(key, 3, "a unit vector", REQUIRED)

    def quaternion(self, key: str, default=REQUIRED) -> tuple[float, float, float, float]:
        return self._unit(key, 4, "a unit quaternion (x, y, z, w)", default)

    def mapping(self, key: str, default=REQUIRED) -> "Fields":
        value = self._raw(key, default)
        if not isinstance(value, dict):
            raise self.error(key, f"expected a mapping of fields, got {value!r}")
        return Fields(self._document, value, child_path(self._path, key), self._opened)

    def records(self, key: str, default=REQUIRED, min_count: int = 0) -> list["Fields"]:
        value = self._raw(key, default)
        if not isinstance(value, list) or len(value) < min_count:
            at_least = f" (at least {min_count})" if min_count else ""
            raise self.error(key, f"expected a list of mappings{at_least}, got {value!r}")
        path = child_path(self._path, key)
        for i, item in enumerate(value):
            if not isinstance(item, dict):
                raise self._document.error(path, i, f"expected a mapping of fields, got {item!r}")
        return [Fields(self._document, item, child_path(path, i), self._opened)
                for i, item in enumerate(value)]

    def entries(self, key: str, default=REQUIRED) -> list[tuple[str, "Fields"]]:
        """A mapping of names to mappings (e.g. compliance profiles by task)."""
        table = self.mapping(key, default)
        return [(name, table.mapping(name)) for name in table._data]

    def refuse_unknown(self) -> None:
        """Refuses any key that no read of this document asked for."""
        for fields in self._opened:
            for key in fields._data:
                if key not in fields._read:
                    known = ", ".join(sorted(fields._read)) or "none"
                    raise fields.error(key, f"unknown field (known here: {known})")

    def _raw(self, key: str, default):
        self._read.add(key)
        if key in self._data:
            return self._data[key]
        if default is not REQUIRED:
            return default
        misspelt = difflib.get_close_matches(key, [k for k in self._data if k not in self._read], 1, 0.8)
        raise self.error(key, "missing" + (f" (is {misspelt[0]!r} a misspelling?)" if misspelt else ""))

    def _unit(self, key: str, size: int, what: str, default) -> tuple[float, ...]:
        vector = np.asarray(self.vector(key, size, default=default))
        norm = np.linalg.norm(vector)
        if abs(norm - 1.0) > UNIT_TOLERANCE:
            raise self.error(key, f"must be {what}, got length {norm:.4g}")
        return tuple(float(x) for x in vector / norm)


def _is_number(value) -> bool:
    return isinstance(value, int | float) and not isinstance(value, bool) and math.isfinite(value)


def _yaml_hint(value) -> str:
    """YAML 1.1 reads ``1e-3`` (no dot) as text: say so, since the file looks right to its author."""
    for item in value if isinstance(value, list) else [value]:
        if isinstance(item, str) and _reads_as_number(item):
            return f" (YAML reads {item} as text: write it with a dot, as in 1.0e-3)"
    return ""


def _reads_as_number(text: str) -> bool:
    try:
        float(text)
    except ValueError:
        return False
    return True
