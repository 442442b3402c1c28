"""Emulator of FAVbot's integer command protocol (paper Sec. V), sent over Bluetooth.

=========  ===============================================================
command    effect
=========  ===============================================================
1..100     actuate at that frequency (kHz); it becomes the current frequency
101        switch to autonomous mode (requires a complete table)
103..106   register the current frequency to STRAIGHT, LEFT, RIGHT, SEARCH
203..206   the NEXT integer n sets STRAIGHT/LEFT/RIGHT/SEARCH's duration to
           n x 100 ms, n in 1..255 (see ``actuation.DURATION_MAX_UNITS``)
=========  ===============================================================

Anything else (0, negatives, 102, 107..202, 207+, a 20x with no value after it, a
duration value out of range, non-integers) raises ``FirmwareError``.

Emulation choices where the paper is silent, all enforced:

* ``feed`` is transactional: if any command fails, the emulator state is exactly what it
  was before the call. A 20x command and its value must come in the same ``feed``.
* Registration commands neither start nor stop vibration.
* 101 needs every mode's frequency and duration registered (the autonomous loop would
  otherwise actuate an undefined setting). After 101 the characterisation commands 1..100
  are refused; registrations (103..106, 203..206) are still accepted, as the paper says the
  registered information can be modified wirelessly.

Timing: the protocol carries no time. A bare frequency command drives the piezo until the
next command arrives; ``actuation_schedule(hold_s)`` turns the characterisation actuations
into ``(freq_khz, duration_s)`` steps a simulator can replay, holding each for ``hold_s``
(default ``DEFAULT_HOLD_S`` = 1 s; the paper's characterisation videos are 200 frames at
30 fps = 6.67 s per frequency), or ``None`` for "until the next command, unknown".

Usage::

    >>> fw = Firmware()
    >>> from favbot_rl.actuation import load_table
    >>> fw.feed(commands_for_table(load_table("set1")))
    >>> fw.table() == load_table("set1")
    True
    >>> fw.feed([9, 20])
    >>> fw.actuation_schedule()[-2:]
    [Actuation(freq_khz=9, duration_s=1.0), Actuation(freq_khz=20, duration_s=1.0)]
"""

from __future__ import annotations

import dataclasses
import numbers
import re
from pathlib import Path
from typing import Iterable, NamedTuple, Sequence

from favbot_rl.actuation import (
    DURATION_MAX_UNITS,
    FREQ_MAX_KHZ,
    FREQ_MIN_KHZ,
    ActuationTable,
    Mode,
    ModeSetting,
    check_duration_units,
)

CMD_AUTONOMOUS = 101
CMD_REGISTER_FREQ = 103     # + Mode: 103 STRAIGHT, 104 LEFT, 105 RIGHT, 106 SEARCH
CMD_REGISTER_DURATION = 203  # + Mode: 203 STRAIGHT, 204 LEFT, 205 RIGHT, 206 SEARCH
DEFAULT_HOLD_S = 1.0        #: default replay time of one bare frequency command (s)

VALID_COMMANDS = (f"valid commands: {FREQ_MIN_KHZ}-{FREQ_MAX_KHZ} (actuate at kHz), "
                  f"{CMD_AUTONOMOUS} (autonomous mode), 103-106 (register the current "
                  f"frequency to STRAIGHT/LEFT/RIGHT/SEARCH), 203-206 followed by n in "
                  f"1..{DURATION_MAX_UNITS} (that mode's duration = n x 100 ms)")


class FirmwareError(ValueError):
    """An invalid command; the message names it, where it was, and the valid commands."""


class Actuation(NamedTuple):
    """One characterisation actuation for replay: drive ``freq_khz`` for ``duration_s``."""

    freq_khz: int
    duration_s: float | None   # None: until the next command (the protocol has no time)


#: Events, in order:  ("actuate", freq_khz) | ("register_freq", Mode, freq_khz)
#:                    | ("register_duration", Mode, n_units) | ("autonomous",)
Event = tuple


@dataclasses.dataclass(frozen=True)
class FirmwareState:
    """Immutable snapshot of the emulated robot."""

    freq_khz: int | None = None                              # current frequency, None before any
    mode_freq: tuple[int | None, ...] = (None,) * len(Mode)   # per Mode, registered kHz
    mode_units: tuple[int | None, ...] = (None,) * len(Mode)  # per Mode, duration n (x 100 ms)
    autonomous: bool = False                                 # 101 received
    events: tuple[Event, ...] = ()                           # everything that happened

    def unset(self) -> list[str]:
        """Names of the registrations still missing, e.g. ``"LEFT frequency (104)"``."""
        out = [f"{m.name} frequency ({CMD_REGISTER_FREQ + m})"
               for m in Mode if self.mode_freq[m] is None]
        return out + [f"{m.name} duration ({CMD_REGISTER_DURATION + m} n)"
                      for m in Mode if self.mode_units[m] is None]


def _is_int(value: object) -> bool:
    return isinstance(value, numbers.Integral) and not isinstance(value, bool)


def _replace_at(values: tuple, index: int, value: object) -> tuple:
    return values[:index] + (value,) + values[index + 1:]


def run_commands(state: FirmwareState, commands: Sequence[int],
                 where: Sequence[str] | None = None) -> FirmwareState:
    """Pure: the state after ``commands``; ``where[i]`` names command i in errors."""
    where = where or [f"index {i}" for i in range(len(commands))]
    i = 0
    while i < len(commands):
        cmd = commands[i]

        def fail(problem: str) -> FirmwareError:
            return FirmwareError(f"command {cmd!r} at {where[i]}: {problem}; {VALID_COMMANDS}")

        if not _is_int(cmd):
            raise fail("not an integer")
        cmd = int(cmd)
        events = state.events
        if FREQ_MIN_KHZ <= cmd <= FREQ_MAX_KHZ:
            if state.autonomous:
                raise fail("frequency commands are refused in autonomous mode (after 101)")
            state = dataclasses.replace(state, freq_khz=cmd, events=events + (("actuate", cmd),))
        elif cmd == CMD_AUTONOMOUS:
            if state.unset():
                raise fail(f"cannot enter autonomous mode, unset: {', '.join(state.unset())}")
            state = dataclasses.replace(state, autonomous=True, events=events + (("autonomous",),))
        elif CMD_REGISTER_FREQ <= cmd < CMD_REGISTER_FREQ + len(Mode):
            mode = Mode(cmd - CMD_REGISTER_FREQ)
            if state.freq_khz is None:
                raise fail(f"no current frequency to register to {mode.name}; send 1-100 first")
            state = dataclasses.replace(
                state, mode_freq=_replace_at(state.mode_freq, mode, state.freq_khz),
                events=events + (("register_freq", mode, state.freq_khz),))
        elif CMD_REGISTER_DURATION <= cmd < CMD_REGISTER_DURATION + len(Mode):
            mode = Mode(cmd - CMD_REGISTER_DURATION)
            if i + 1 >= len(commands):
                raise fail(f"the {mode.name} duration value n is missing at the end of the "
                           f"commands")
            n = commands[i + 1]
            if not _is_int(n) or not 1 <= int(n) <= DURATION_MAX_UNITS:
                raise fail(f"its {mode.name} duration value {n!r} at {where[i + 1]} is not an "
                           f"integer in 1..{DURATION_MAX_UNITS}")
            n = check_duration_units(n)
            state = dataclasses.replace(
                state, mode_units=_replace_at(state.mode_units, mode, n),
                events=events + (("register_duration", mode, n),))
            i += 1
        else:
            raise fail("unknown command")
        i += 1
    return state


_LINE = re.compile(r"[+-]?\d+")


def _parse_lines(path_or_text: str | Path) -> tuple[list[int], list[str]]:
    """Integers of a command log and their ``"line N"`` labels."""
    if isinstance(path_or_text, Path) or ("\n" not in path_or_text
                                          and Path(path_or_text).is_file()):
        name = str(path_or_text)
        text = Path(path_or_text).read_text(encoding="utf-8")
    else:
        name, text = "<text>", path_or_text
    commands, where = [], []
    for lineno, raw in enumerate(text.splitlines(), start=1):
        line = raw.split("#", 1)[0].strip()
        if not line:
            continue
        if not _LINE.fullmatch(line):
            raise FirmwareError(f"{name} line {lineno}: {raw.strip()!r} is not one integer "
                                f"(one command per line; blank lines and # comments allowed)")
        commands.append(int(line))
        where.append(f"{name} line {lineno}")
    return commands, where


def parse_command_log(path_or_text: str | Path) -> list[int]:
    """Integers of a command log: one per line, blank lines and ``#`` comments allowed.

    A ``Path``, or a one-line string naming an existing file, is read; any other string is
    the log text itself. Only the syntax is checked here; ``Firmware.feed_log`` also checks
    the commands and names the offending line.
    """
    return _parse_lines(path_or_text)[0]


class Firmware:
    """Stateful wrapper over ``run_commands``; the state is an immutable ``FirmwareState``."""

    def __init__(self, state: FirmwareState | None = None) -> None:
        self.state = state or FirmwareState()

    def reset(self) -> None:
        """Back to power-on: nothing registered, characterisation mode."""
        self.state = FirmwareState()

    def feed(self, commands: Iterable[int] | int) -> None:
        """Apply ``commands`` in order; on error raise and leave the state unchanged."""
        commands = [commands] if _is_int(commands) else list(commands)
        self.state = run_commands(self.state, commands)

    def feed_log(self, path_or_text: str | Path) -> None:
        """Like ``feed`` on a command log; errors name the log line."""
        commands, where = _parse_lines(path_or_text)
        self.state = run_commands(self.state, commands, where)

    @property
    def freq_khz(self) -> int | None:
        return self.state.freq_khz

    @property
    def autonomous(self) -> bool:
        return self.state.autonomous

    @property
    def events(self) -> list[Event]:
        return list(self.state.events)

    def table(self) -> ActuationTable:
        """The registered table; ``FirmwareError`` naming the unset modes if incomplete."""
        if self.state.unset():
            unset = ", ".join(self.state.unset())
            raise FirmwareError(f"actuation table incomplete, unset: {unset}")
        return ActuationTable(**{m.key: ModeSetting.from_units(self.state.mode_freq[m],
                                                               self.state.mode_units[m])
                                 for m in Mode})

    def actuation_schedule(self, hold_s: float | None = DEFAULT_HOLD_S) -> list[Actuation]:
        """The characterisation actuations (commands 1..100, in order) for replay.

        Each bare frequency command drives until the next command; the protocol carries no
        time, so each is held ``hold_s`` seconds (``None``: leave the duration unknown).
        Consecutive repeats of a frequency stay separate entries (each is one command).
        """
        if hold_s is not None and not (isinstance(hold_s, numbers.Real) and hold_s > 0):
            raise ValueError(f"hold_s {hold_s!r} must be a number of seconds > 0, or None")
        hold = None if hold_s is None else float(hold_s)
        return [Actuation(e[1], hold) for e in self.state.events if e[0] == "actuate"]


def commands_for_table(table: ActuationTable, autonomous: bool = False) -> list[int]:
    """Commands that register ``table`` (then 101 if ``autonomous``).

    Each distinct frequency is actuated once (briefly driving the robot, as on the real
    one), followed by the registrations of every mode that uses it; durations follow.
    """
    commands: list[int] = []
    for freq in dict.fromkeys(table[m].freq_khz for m in Mode):   # first-use order
        commands.append(freq)
        commands += [CMD_REGISTER_FREQ + m for m in Mode if table[m].freq_khz == freq]
    for m in Mode:
        commands += [CMD_REGISTER_DURATION + m, table[m].duration_units]
    return commands + ([CMD_AUTONOMOUS] if autonomous else [])
