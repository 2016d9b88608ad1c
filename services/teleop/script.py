"""A teleop script: the commands to send, as timed segments read from a YAML file.

The file is a list of segments, each held for its duration::

    - {duration_s: 2.0, velocity_m_s: [0.1, 0.0, 0.0], grasp: 0.0}
    - {duration_s: 1.0, velocity_m_s: [0.0, 0.0, 0.0], grasp: 1.0}

Every field is required and checked on load, and an error names the file, the field and the
reason: a script that the contract would refuse halfway through a run is refused before it starts.
"""

import bisect
import math
from dataclasses import dataclass
from itertools import accumulate
from pathlib import Path

import yaml

from ait.config_error import ConfigError
from ait.validation import MAX_USER_SPEED_M_S
from services.teleop.mapping import Command

FIELDS = ("duration_s", "velocity_m_s", "grasp")
MIN_DURATION_S = 1e-6  # the runtime's clock resolution


class ScriptError(ConfigError):
    """A script that cannot be used; the message names the file, the field and the reason."""

    def __init__(self, file: Path | str, field: str, reason: str):
        super().__init__(f"{file}: {field}: {reason}" if field else f"{file}: {reason}")


@dataclass(frozen=True)
class Segment:
    duration_s: float
    command: Command


class Script:
    """Segments played back to back."""

    def __init__(self, segments: tuple[Segment, ...]):
        self.segments = segments
        self.ends_us = [round(1e6 * end_s) for end_s in accumulate(s.duration_s for s in segments)]

    @property
    def duration_us(self) -> int:
        return self.ends_us[-1]

    def segment_at(self, elapsed_us: int) -> Segment:
        """The segment in force ``elapsed_us`` (0 <= elapsed_us < duration_us) after the start."""
        return self.segments[bisect.bisect_right(self.ends_us, elapsed_us)]


def load_script(path: Path | str) -> Script:
    try:
        data = yaml.safe_load(Path(path).read_text())
    except OSError as error:
        raise ScriptError(path, "", f"cannot read: {error.strerror}") from None
    except yaml.YAMLError as error:
        raise ScriptError(path, "", f"not valid YAML: {error}") from None
    if not isinstance(data, list) or not data:
        raise ScriptError(path, "", f"expected a non-empty list of segments, got {data!r}")
    return Script(tuple(_segment(path, f"[{index}]", item) for index, item in enumerate(data)))


def _segment(path: Path | str, where: str, item) -> Segment:
    if not isinstance(item, dict):
        raise ScriptError(path, where, f"expected a mapping with {', '.join(FIELDS)}, got {item!r}")
    unknown = sorted(set(item) - set(FIELDS))
    if unknown:
        raise ScriptError(path, f"{where}.{unknown[0]}", f"unknown field (a segment has {', '.join(FIELDS)})")
    missing = [key for key in FIELDS if key not in item]
    if missing:
        raise ScriptError(path, f"{where}.{missing[0]}", "missing")
    duration_s, velocity_m_s, grasp = (item[key] for key in FIELDS)
    if not _is_number(duration_s) or duration_s < MIN_DURATION_S:
        raise ScriptError(path, f"{where}.duration_s", f"expected a number >= {MIN_DURATION_S:g} s, got {duration_s!r}")
    if not isinstance(velocity_m_s, list) or len(velocity_m_s) != 3 or not all(map(_is_number, velocity_m_s)):
        raise ScriptError(path, f"{where}.velocity_m_s", f"expected 3 numbers [x, y, z], got {velocity_m_s!r}")
    if math.hypot(*velocity_m_s) > MAX_USER_SPEED_M_S:
        raise ScriptError(path, f"{where}.velocity_m_s", f"faster than the contract's {MAX_USER_SPEED_M_S} m/s")
    if not _is_number(grasp) or not -1.0 <= grasp <= 1.0:
        raise ScriptError(path, f"{where}.grasp", f"expected a number in -1..1, got {grasp!r}")
    return Segment(float(duration_s), Command(tuple(float(v) for v in velocity_m_s), float(grasp)))


def _is_number(value) -> bool:
    return isinstance(value, int | float) and not isinstance(value, bool) and math.isfinite(value)

