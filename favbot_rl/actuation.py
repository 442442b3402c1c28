"""Actuation tables: the (frequency, duration) registered for each motion mode.

The fixed-table controller of the paper (Sec. V, Table II) maps the CNN's class to a
motion mode and drives the piezo at that mode's registered frequency for that mode's
registered duration. This module holds the validated table; ``firmware`` emulates the
integer protocol that registers one.

Firmware units (paper Sec. V): a frequency is an integer in kHz, 1..100; a duration is
sent as one integer ``n`` meaning ``n x 100 ms``. The paper gives no upper bound for
``n``; we bound it to ``1..DURATION_MAX_UNITS = 255`` (one byte, 25.5 s), which covers
Table II (at most 5 s) with a wide margin. ``n = 0`` would be a mode that never moves.

Usage::

    >>> t = load_table("set1")
    >>> t.left
    ModeSetting(freq_khz=11, duration_s=1.0)
    >>> freq, dur = t.as_arrays()   # indexed by CNN class: LEFT, STRAIGHT, RIGHT, SEARCH
    >>> freq.tolist(), dur.tolist()
    ([11, 5, 9, 57], [1.0, 2.0, 1.0, 1.0])
"""

from __future__ import annotations

import dataclasses
import enum
import math
import numbers
from pathlib import Path
from typing import Any, Mapping

import numpy as np
import yaml

from favbot_rl.config import ConfigError, from_dict, resolve_path, to_dict

FREQ_MIN_KHZ = 1            #: lowest commandable frequency (kHz)
FREQ_MAX_KHZ = 100          #: highest commandable frequency (kHz)
DURATION_UNIT_S = 0.1       #: firmware duration unit (100 ms)
DURATION_MAX_UNITS = 255    #: our bound on the duration integer n (one byte: 25.5 s)
CONFIG_GROUP = "actuation"  #: tables live under configs/actuation/<name>.yaml


class Mode(enum.IntEnum):
    """Motion modes, in firmware register order (commands 103..106 and 203..206)."""

    STRAIGHT = 0
    LEFT = 1
    RIGHT = 2
    SEARCH = 3

    @property
    def key(self) -> str:
        """Field name in ``ActuationTable`` and in the YAML configs."""
        return self.name.lower()


#: CNN class -> mode (paper Sec. IV): 0 star left, 1 middle, 2 right, 3 not in frame.
CLASS_TO_MODE: tuple[Mode, ...] = (Mode.LEFT, Mode.STRAIGHT, Mode.RIGHT, Mode.SEARCH)
#: mode -> CNN class (inverse of ``CLASS_TO_MODE``).
MODE_TO_CLASS: dict[Mode, int] = {m: c for c, m in enumerate(CLASS_TO_MODE)}

_DURATION_RANGE = (f"a positive multiple of {DURATION_UNIT_S} s from {DURATION_UNIT_S} "
                   f"to {DURATION_MAX_UNITS * DURATION_UNIT_S:.1f} s")


def check_freq_khz(value: Any, what: str = "frequency") -> int:
    """``value`` as an int in 1..100 kHz, or ``ConfigError`` naming it and the range."""
    if isinstance(value, bool) or not isinstance(value, numbers.Integral):
        raise ConfigError(f"{what} {value!r} is not an integer number of kHz; "
                          f"valid: integers {FREQ_MIN_KHZ}..{FREQ_MAX_KHZ}")
    if not FREQ_MIN_KHZ <= int(value) <= FREQ_MAX_KHZ:
        raise ConfigError(f"{what} {value!r} kHz is out of range; "
                          f"valid: integers {FREQ_MIN_KHZ}..{FREQ_MAX_KHZ}")
    return int(value)


def check_duration_units(value: Any, what: str = "duration") -> int:
    """``value`` (the firmware integer n, unit 100 ms) as an int in 1..255."""
    if isinstance(value, bool) or not isinstance(value, numbers.Integral):
        raise ConfigError(f"{what} {value!r} is not an integer count of 100 ms; "
                          f"valid: integers 1..{DURATION_MAX_UNITS}")
    if not 1 <= int(value) <= DURATION_MAX_UNITS:
        raise ConfigError(f"{what} {value!r} x 100 ms is out of range; "
                          f"valid: integers 1..{DURATION_MAX_UNITS}")
    return int(value)


def duration_to_units(duration_s: Any, what: str = "duration") -> int:
    """Seconds -> firmware integer n (exact multiple of 100 ms required)."""
    if isinstance(duration_s, bool) or not isinstance(duration_s, numbers.Real) \
            or not math.isfinite(duration_s):
        raise ConfigError(f"{what} {duration_s!r} s is not a finite number; "
                          f"valid: {_DURATION_RANGE}")
    n = round(float(duration_s) / DURATION_UNIT_S)
    if abs(n * DURATION_UNIT_S - duration_s) > 1e-6 or not 1 <= n <= DURATION_MAX_UNITS:
        raise ConfigError(f"{what} {duration_s!r} s is invalid; valid: {_DURATION_RANGE}")
    return n


@dataclasses.dataclass(frozen=True)
class ModeSetting:
    """What one mode drives: the square-wave frequency and one actuation cycle's length."""

    freq_khz: int       # drive frequency, integer kHz in 1..100
    duration_s: float   # one actuation cycle, a multiple of 0.1 s in 0.1..25.5

    def __post_init__(self) -> None:
        object.__setattr__(self, "freq_khz", check_freq_khz(self.freq_khz, "freq_khz"))
        n = duration_to_units(self.duration_s, "duration_s")
        object.__setattr__(self, "duration_s", n / 10)   # canonical: 0.3, not 0.30000000000000004

    @property
    def duration_units(self) -> int:
        """The firmware integer n: the duration is n x 100 ms."""
        return round(self.duration_s / DURATION_UNIT_S)

    @classmethod
    def from_units(cls, freq_khz: int, n: int) -> "ModeSetting":
        """Build from firmware integers (frequency kHz, duration n x 100 ms)."""
        return cls(freq_khz, check_duration_units(n) / 10)


@dataclasses.dataclass(frozen=True)
class ActuationTable:
    """One setting per mode; fields in firmware register order (``Mode``)."""

    straight: ModeSetting   # class 1: star in the middle third
    left: ModeSetting       # class 0: star in the left third (LEFT = counter-clockwise)
    right: ModeSetting      # class 2: star in the right third
    search: ModeSetting     # class 3: no star in frame

    def __post_init__(self) -> None:
        for mode in Mode:
            if not isinstance(getattr(self, mode.key), ModeSetting):
                raise ConfigError(f"{mode.key}: expected a ModeSetting, "
                                  f"got {getattr(self, mode.key)!r}")

    def __getitem__(self, mode: Mode | int) -> ModeSetting:
        """Setting of ``mode`` (a ``Mode`` or its register index 0..3)."""
        return getattr(self, Mode(mode).key)

    def for_class(self, cnn_class: int) -> ModeSetting:
        """Setting actuated when the CNN predicts ``cnn_class`` (0..3)."""
        return self[CLASS_TO_MODE[cnn_class]]

    def as_arrays(self) -> tuple[np.ndarray, np.ndarray]:
        """``(freq_khz int32[4], duration_s float32[4])`` indexed by CNN class 0..3.

        Plain numpy, so they can be closed over or passed (as traced pytree leaves) into
        jitted code: ``freq[jnp.argmax(logits)]``.
        """
        settings = [self.for_class(c) for c in range(len(CLASS_TO_MODE))]
        return (np.array([s.freq_khz for s in settings], np.int32),
                np.array([s.duration_s for s in settings], np.float32))

    def scaled(self, factor: float) -> "ActuationTable":
        """Same frequencies, durations x ``factor``, rounded to 100 ms (half up, min 100 ms)."""
        if isinstance(factor, bool) or not isinstance(factor, numbers.Real) \
                or not math.isfinite(factor) or factor <= 0:
            raise ValueError(f"scale factor {factor!r} must be a finite number > 0")
        out = {}
        for mode in Mode:
            s = self[mode]
            n = max(1, math.floor(s.duration_units * factor + 0.5))
            if n > DURATION_MAX_UNITS:
                raise ValueError(f"{mode.key}: {s.duration_s} s x {factor} = {n / 10} s exceeds "
                                 f"the maximum {DURATION_MAX_UNITS / 10} s")
            out[mode.key] = ModeSetting.from_units(s.freq_khz, n)
        return ActuationTable(**out)

    def to_dict(self) -> dict[str, dict[str, Any]]:
        """Plain mapping in the YAML layout (``from_dict`` inverts it)."""
        return to_dict(self)

    @classmethod
    def from_dict(cls, data: Mapping[str, Any], where: str = "") -> "ActuationTable":
        """Strict build from ``{mode: {freq_khz, duration_s}}``; errors name the mode."""
        prefix = f"{where}: " if where else ""
        if not isinstance(data, Mapping):
            raise ConfigError(f"{prefix}expected a mapping of modes, got {data!r}")
        keys = [m.key for m in Mode]
        unknown = sorted(set(map(str, data)) - set(keys))
        missing = [k for k in keys if k not in data]
        if unknown or missing:
            raise ConfigError(f"{prefix}unknown modes {unknown}, missing modes {missing}; "
                              f"a table has exactly the modes {keys}")
        settings = {}
        for key in keys:
            try:
                settings[key] = from_dict(ModeSetting, data[key], _where=key)
            except ConfigError as exc:
                msg = str(exc)
                raise ConfigError(prefix + (msg if msg.startswith(key) else f"{key}: {msg}")) \
                    from None
        return cls(**settings)

    @classmethod
    def from_yaml(cls, path: str | Path) -> "ActuationTable":
        """Load a table from a YAML file."""
        with open(path, encoding="utf-8") as fh:
            data = yaml.safe_load(fh) or {}
        return cls.from_dict(data, where=str(path))


def load_table(name_or_path: str | Path) -> ActuationTable:
    """A table by name (``configs/actuation/<name>.yaml``: "set1", "set2") or YAML path."""
    if isinstance(name_or_path, ActuationTable):
        return name_or_path
    return ActuationTable.from_yaml(resolve_path(name_or_path, CONFIG_GROUP))
