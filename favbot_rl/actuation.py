"""The command vocabulary: frequencies, durations, motion modes, actuation tables, and the
env actions that encode them.

The fixed-table controller of the paper (Sec. V, Table II) maps the CNN's class to a
motion mode and drives the piezo at that mode's registered frequency for that mode's
registered duration. This module holds the validated table; ``firmware`` emulates the
integer protocol that registers one.

Firmware units (paper Sec. V): a frequency is an integer in kHz, 1..100; a duration is
sent as one integer ``n`` meaning ``n x 100 ms``. The paper gives no upper bound for
``n``; we bound it to ``1..DURATION_MAX_UNITS = 255`` (one byte, 25.5 s), which covers
Table II (at most 5 s) with a wide margin. ``n = 0`` would be a mode that never moves.

Env actions (``ACTION_NVEC``): a frequency index k in 0..99 is (k + 1) kHz; a duration
index j in 0..49 is (j + 1) x 100 ms (the duration action reaches ``DURATION_ACTION_MAX_S``
= 5 s, below the firmware's 25.5 s); ``duration_flat`` is a = k * 50 + j; ``modes`` is
i -> the table's setting of ``Mode(i)``. ``decode_action`` (JAX) and ``encode_setting``
(host) are the only places that map between actions and (frequency, duration).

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

import jax.numpy as jnp
import numpy as np
import yaml

from favbot_rl.config import ConfigError, from_dict, resolve_path, to_dict

FREQ_MIN_KHZ = 1            #: lowest commandable frequency (kHz)
FREQ_MAX_KHZ = 100          #: highest commandable frequency (kHz)
N_FREQ = FREQ_MAX_KHZ - FREQ_MIN_KHZ + 1   #: frequency actions: k -> (k + 1) kHz
#: the commandable frequencies, kHz (the characterisation sweep's grid)
COMMANDED_KHZ = np.arange(FREQ_MIN_KHZ, FREQ_MAX_KHZ + 1)
DURATION_UNIT_S = 0.1       #: firmware duration unit (100 ms)
DURATION_MAX_UNITS = 255    #: our bound on the duration integer n (one byte: 25.5 s)
N_DURATION = 50             #: duration actions: j -> (j + 1) x 100 ms
DURATION_ACTION_MAX_S = N_DURATION * DURATION_UNIT_S   #: the longest duration action (5 s)
N_MODES = 4                 #: modes actions: i -> Mode(i)
#: choices per action component of each env action mode
ACTION_NVEC = {"frequency": (N_FREQ,), "duration": (N_FREQ, N_DURATION),
               "duration_flat": (N_FREQ * N_DURATION,), "modes": (N_MODES,)}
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


def check_action_duration(duration_s: Any, what: str = "duration") -> float:
    """``duration_s`` as a duration the env's actions can drive: a multiple of 100 ms in
    0.1..5 s (``DURATION_ACTION_MAX_S``; the firmware's own limit is 25.5 s), else
    ``ConfigError`` naming it and the range."""
    if isinstance(duration_s, numbers.Real) and not isinstance(duration_s, bool) \
            and math.isfinite(duration_s) and duration_s > DURATION_ACTION_MAX_S + 1e-6:
        n = N_DURATION + 1   # too long (also past the firmware's 25.5 s): one message for both
    else:
        n = duration_to_units(duration_s, what)
    if n > N_DURATION:
        raise ConfigError(f"{what} {duration_s!r} s is longer than the env's duration actions "
                          f"reach; valid: multiples of {DURATION_UNIT_S} s from {DURATION_UNIT_S} to "
                          f"{DURATION_ACTION_MAX_S:.1f} s (the firmware allows up to "
                          f"{DURATION_MAX_UNITS * DURATION_UNIT_S:.1f} s)")
    return n * DURATION_UNIT_S


def check_drivable_table(table: "ActuationTable", what: str = "table") -> "ActuationTable":
    """``table`` if the env's duration actions can drive every mode's duration
    (``check_action_duration``, naming the mode), else ``ConfigError``. A table itself may hold
    up to the firmware's 25.5 s (``ModeSetting``); a table the simulator drives may not."""
    for mode in Mode:
        check_action_duration(table[mode].duration_s, f"{what}: {mode.key}.duration_s")
    return table


def check_scale(value: Any, what: str) -> float:
    """``value`` as a float if it is a finite real number > 0, else a ``ValueError`` naming ``what``."""
    if isinstance(value, bool) or not isinstance(value, numbers.Real) or not math.isfinite(value) \
            or value <= 0:
        raise ValueError(f"{what} {value!r} must be a finite number > 0")
    return float(value)


def scaled_freq_khz(freq_khz, scale, xp=np):
    """The commandable frequency (kHz, as a float array of ``xp``) nearest ``freq_khz`` x ``scale``,
    half up, clipped to 1..100: where a robot whose resonances are x ``scale`` responds as the
    nominal one does at ``freq_khz`` (``ActuationTable.resonance_scaled``, ``control.rescale``)."""
    return xp.clip(xp.floor(xp.asarray(freq_khz, xp.float32) * scale + 0.5), FREQ_MIN_KHZ, FREQ_MAX_KHZ)


def encode_setting(freq_khz, duration_s) -> np.ndarray:
    """int32 (..., 2): the ``duration``-mode env action ``(k, j)`` of settings
    (``freq_khz`` integer kHz, ``duration_s`` multiples of 100 ms in the action range);
    ``ValueError`` naming what is out of range."""
    freq = np.asarray(freq_khz)
    dur = np.asarray(duration_s, np.float64)
    j = np.rint(dur / DURATION_UNIT_S).astype(np.int32) - 1
    if np.any(j >= N_DURATION) or np.any(j < 0):
        bad = sorted({float(d) for d in np.atleast_1d(dur[(j >= N_DURATION) | (j < 0)])})
        raise ConfigError(f"durations {bad} s are outside the env's duration action range "
                          f"{DURATION_UNIT_S}..{DURATION_ACTION_MAX_S:.1f} s (the firmware allows up to "
                          f"{DURATION_MAX_UNITS * DURATION_UNIT_S:.1f} s)")
    k = freq.astype(np.int32) - FREQ_MIN_KHZ
    if np.any(k < 0) or np.any(k >= N_FREQ):
        raise ConfigError(f"frequencies {np.atleast_1d(freq).tolist()} kHz outside "
                          f"{FREQ_MIN_KHZ}..{FREQ_MAX_KHZ}")
    return np.stack([k, j], axis=-1).astype(np.int32)


def decode_action(action_mode: str, action, fixed_duration_s, modes_freq_khz, modes_duration_s):
    """``(freq_khz float32, duration_s float32, invalid bool)`` of one env action (JAX).

    ``action_mode`` is static (a key of ``ACTION_NVEC``); ``fixed_duration_s`` is the
    frequency-only action's duration; ``modes_*`` (4,) the settings of the ``modes`` action
    in ``Mode`` order. Out-of-range indices are clipped and flagged ``invalid``.
    """
    a = jnp.asarray(action, jnp.int32)
    if action_mode == "modes":
        a = a.reshape(())
        i = jnp.clip(a, 0, N_MODES - 1)
        return (jnp.asarray(modes_freq_khz)[i], jnp.asarray(modes_duration_s)[i],
                (a < 0) | (a >= N_MODES))
    if action_mode == "frequency":
        k, j, invalid = a.reshape(()), None, (a < 0) | (a >= N_FREQ)
    elif action_mode == "duration":
        k, j = a[0], a[1]
        invalid = (k < 0) | (k >= N_FREQ) | (j < 0) | (j >= N_DURATION)
    elif action_mode == "duration_flat":
        a = a.reshape(())
        invalid = (a < 0) | (a >= N_FREQ * N_DURATION)
        a = jnp.clip(a, 0, N_FREQ * N_DURATION - 1)
        k, j = a // N_DURATION, a % N_DURATION
    else:
        raise ConfigError(f"action_mode {action_mode!r} is not one of {list(ACTION_NVEC)}")
    freq = (jnp.clip(k, 0, N_FREQ - 1) + FREQ_MIN_KHZ).astype(jnp.float32)
    if j is None:
        dur = jnp.asarray(fixed_duration_s, jnp.float32)
    else:
        dur = (jnp.clip(j, 0, N_DURATION - 1) + 1).astype(jnp.float32) * DURATION_UNIT_S
    return freq, dur, jnp.any(invalid)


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

    def mode_arrays(self) -> tuple[np.ndarray, np.ndarray]:
        """``(freq_khz float32[4], duration_s float32[4])`` indexed by ``Mode`` (STRAIGHT,
        LEFT, RIGHT, SEARCH): the settings of the ``modes`` action."""
        settings = [self[m] for m in Mode]
        return (np.array([s.freq_khz for s in settings], np.float32),
                np.array([s.duration_s for s in settings], np.float32))

    def class_actions(self) -> np.ndarray:
        """int32 (4, 2): the ``duration``-mode env action ``(k, j)`` of each CNN class."""
        freq, dur = self.as_arrays()
        return encode_setting(freq, dur)

    def scaled(self, factor: float) -> "ActuationTable":
        """Same frequencies, durations x ``factor``, rounded to 100 ms (half up, min 100 ms)."""
        check_scale(factor, "scale factor")
        out = {}
        for mode in Mode:
            s = self[mode]
            n = max(1, math.floor(s.duration_units * factor + 0.5))
            if n > DURATION_MAX_UNITS:
                raise ValueError(f"{mode.key}: {s.duration_s} s x {factor} = {n / 10} s exceeds "
                                 f"the maximum {DURATION_MAX_UNITS / 10} s")
            out[mode.key] = ModeSetting.from_units(s.freq_khz, n)
        return ActuationTable(**out)

    def resonance_scaled(self, scale: float) -> "ActuationTable":
        """The table for a robot whose every resonance is x ``scale``: each frequency x
        ``scale``, rounded half up to a commandable kHz (clipped to 1..100); durations kept.
        Every drive then sits at the same place on its mode's response, to the 1 kHz grid."""
        check_scale(scale, "resonance scale")
        out = {}
        for mode in Mode:
            s = self[mode]
            out[mode.key] = ModeSetting(int(scaled_freq_khz(s.freq_khz, scale)), s.duration_s)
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
