# Copyright 2026 The DCT SIL testbench authors
# SPDX-License-Identifier: Apache-2.0
"""Whether a recording holds every lockstep message the loop used: the recorder's step ledger.

The recorder is not part of the lockstep barrier. Its readers keep the contract's KEEP_LAST history, so
when its process falls far enough behind -- a flood on a lockstep topic with the loop's process short of
CPU -- DDS drops the oldest unread sample of a reader before the recorder takes it. The nodes in the
barrier get such a message again (the plant re-sends a state whose answers do not all come); the
recorder does not, and a recording without one of the loop's states looks like any other. Measured: a
flood of ~15,000 messages a second on ``/dct/plant/state`` alone cost one recording of ``wltc_class3b``
one of its 30,000 states (``python -m dct_scenarios.bench.flood_bench --topics /dct/plant/state``).

So the runner keeps, per lockstep topic, a :class:`StepLedger` over the run's control steps (stamp
``k * period``): the plant notes the message it used at each step -- ``/clock`` and its state
as it publishes them, the pedals and the command as it takes them -- and the recorder sets the step's bit
when it records a message of that step with those very bytes. When the run has ended the runner compares
the ledgers with what the loop did (:func:`expected_steps`): the plant published ``/clock`` and its state at
every step up to its last, and in lockstep mode took pedals and a command stamped with every step it
advanced from. A step missing from a ledger is a message lost to the recording: the run fails (exit 1),
the recording is kept as ``NAME.partial`` with a metadata record :data:`LOSSES_METADATA` naming the
topics, counts and simulated-time ranges, and every reader of the file reports it as not intact
(:class:`~dct_scenarios.recording.integrity.Integrity`).

By the bytes, not by the stamp alone: a stray message stamped with a step of the run -- a flood's copy of a
past step, or even one stamped with the very step the loop is at -- fills no bit unless it is the message
the plant used (then the recording holds what the loop used). A first design went by stamps and the order
of arrival and gave false alarms under a flood: the recorder's readers of the state and of ``/clock`` run
ahead of each other by several steps, and a state the plant sent again came after a stray copy of a later
step. Plain Python, no rclpy.
"""

from __future__ import annotations

import math
import struct
import zlib
from array import array

from dct_msgs_py import topics

LOSSES_METADATA = 'dct_recorder_losses'
RANGES_SHOWN = 20                # simulated-time ranges written per topic (the count is always whole)
HELD_STEPS = 4096                # messages held by reference per topic before older ones are reduced to a CRC

_STAMP = {1: struct.Struct('<iI'), 0: struct.Struct('>iI')}
_NS_PER_S = 1_000_000_000


class StepLedger:
    """One lockstep topic over the control steps ``1 .. last_step``: the message the loop used at each step
    (:meth:`note`) and whether a message with those bytes was recorded (:meth:`mark`).

    :meth:`mark` takes a serialized message whose first field is a ``builtin_interfaces/Time`` (a header
    stamp, a ``/clock`` value), :meth:`note` the same with the stamp the plant read or wrote; a stamp off
    the step grid, beyond the run or unreadable is no step and is ignored.

    A noted message is held (a reference to its bytes, no copy) until the recorder records it, and then
    compared byte for byte -- in one process the recorder mostly gets the very object the plant used, so
    the comparison is an identity test. The recorder is normally a step or two behind; a message still
    unrecorded when :data:`HELD_STEPS` newer ones are held is reduced to its CRC-32, so that a recorder far
    behind, or one that lost messages, costs bounded memory (about ``HELD_STEPS`` messages plus
    ``last_step * 4.25`` bytes).
    A message recorded before the plant has taken it -- pedals and command reach the recorder and the
    plant in either order -- waits in a small pending list until the plant notes its step; that is only
    kept for steps the plant has published a state for (``published``: the state's ledger), since the
    loop answers no other, so strays stamped ahead of the loop cost no memory.
    """

    __slots__ = ('period_ns', 'last_step', 'published', 'newest', '_held', '_crc', '_noted', '_recorded',
                 '_pending')

    def __init__(self, period_ns: int, last_step: int, published: StepLedger | None = None):
        if period_ns <= 0 or last_step < 0:
            raise ValueError(f'StepLedger: period_ns {period_ns!r} and last_step {last_step!r} must be positive')
        self.period_ns = period_ns
        self.last_step = last_step
        self.published = published
        self.newest = 0                  # the newest step noted
        self._held = {}                  # step: the bytes the loop used, not recorded yet (oldest first)
        self._crc = array('I', bytes(4 * (last_step + 1)))   # CRC-32 of a message no longer held
        self._noted = bytearray(last_step // 8 + 1)
        self._recorded = bytearray(last_step // 8 + 1)
        self._pending = {}               # step: [messages recorded before the step was noted]

    def _step(self, data):
        if len(data) < 12 or data[0] != 0:
            return None
        unpack = _STAMP.get(data[1])
        if unpack is None:
            return None
        sec, nanosec = unpack.unpack_from(data, 4)
        step, off_grid = divmod(sec * _NS_PER_S + nanosec, self.period_ns)
        return step if not off_grid and 0 < step <= self.last_step else None

    def note(self, ns: int, data) -> None:
        """The plant used ``data``, stamped ``ns``, as this topic's message of that step."""
        step, off_grid = divmod(ns, self.period_ns)
        if off_grid or not 0 < step <= self.last_step:
            return
        self._noted[step >> 3] |= 1 << (step & 7)
        if step > self.newest:
            self.newest = step
        if self._pending:
            recorded = data in self._pending.get(step, ())
            for waiting in [k for k in self._pending if k <= step]:
                del self._pending[waiting]
            if recorded:
                self._recorded[step >> 3] |= 1 << (step & 7)
                return
        held = self._held
        held[step] = data
        if len(held) > HELD_STEPS:
            oldest = next(iter(held))
            self._crc[oldest] = zlib.crc32(held.pop(oldest))

    def mark(self, data) -> None:
        """The recorder recorded ``data`` on this topic."""
        step = self._step(data)
        if step is None:
            return
        used = self._held.get(step)
        if used is not None:
            if used is data or used == data:
                del self._held[step]
                self._recorded[step >> 3] |= 1 << (step & 7)
            return
        bit = 1 << (step & 7)
        if self._noted[step >> 3] & bit:
            if not self._recorded[step >> 3] & bit and zlib.crc32(data) == self._crc[step]:
                self._recorded[step >> 3] |= bit
        elif self.published is not None and step <= self.published.newest:
            self._pending.setdefault(step, []).append(data)

    def has(self, step: int) -> bool:
        return 0 < step <= self.last_step and bool(self._recorded[step >> 3] & (1 << (step & 7)))

    def missing(self, first: int, last: int) -> list:
        """``[(from_step, to_step)]``: the runs of steps in ``first .. last`` (inclusive) not recorded."""
        runs, start, step, bits = [], None, first, self._recorded
        while step <= last:
            if not step & 7 and step + 7 <= last and bits[step >> 3] == 0xFF:
                seen, width = True, 8                  # eight steps seen at once: the usual case
            else:
                seen, width = self.has(step), 1
            if seen and start is not None:
                runs.append((start, step - 1))
                start = None
            elif not seen and start is None:
                start = step
            step += width
        if start is not None:
            runs.append((start, last))
        return runs


def lockstep_ledgers(period_ns: int, last_step: int) -> dict:
    """``{topic: StepLedger}`` of the lockstep topics; the answers' ledgers keep pending messages only for
    steps of the state's."""
    state = StepLedger(period_ns, last_step)
    return {topic: state if topic == topics.PLANT_STATE else
            StepLedger(period_ns, last_step, state if topic in (topics.PEDALS, topics.TCU_COMMAND) else None)
            for topic in topics.LOCKSTEP_TOPICS}


def noting(ledgers: dict):
    """``observer(topic, ns, data)`` for the plant node: notes each lockstep message it uses in its ledger."""
    notes = {topic: ledger.note for topic, ledger in ledgers.items()}

    def note(topic, ns, data):
        notes[topic](ns, data)
    return note


def expected_steps(last_published_step: int, waits_for_pedals: bool, waits_for_command: bool) -> dict:
    """``{topic: (first, last)}``: the steps of which the loop's own message must be in the recording.
    ``/clock`` and the state: every step the plant published (1 .. its last); pedals and command, in
    lockstep mode, every step the plant advanced from (1 .. its last but one)."""
    wanted = {topics.CLOCK: (1, last_published_step), topics.PLANT_STATE: (1, last_published_step)}
    if waits_for_pedals:
        wanted[topics.PEDALS] = (1, last_published_step - 1)
    if waits_for_command:
        wanted[topics.TCU_COMMAND] = (1, last_published_step - 1)
    return {topic: span for topic, span in wanted.items() if span[1] >= span[0]}


def losses(ledgers: dict, wanted: dict) -> dict:
    """``{topic: [(from_step, to_step)]}`` of the wanted steps missing from each topic's ledger (only the
    topics that miss some)."""
    found = {}
    for topic, (first, last) in wanted.items():
        runs = ledgers[topic].missing(first, last)
        if runs:
            found[topic] = runs
    return found


def losses_metadata(found: dict, period_ns: int) -> dict:
    """The :data:`LOSSES_METADATA` record's key-values: per topic the number of steps missing and their
    simulated-time ranges in seconds (``from-to``, space separated; the first :data:`RANGES_SHOWN`)."""
    record = {}
    for topic, runs in found.items():
        record[f'{topic}.missing_steps'] = str(_count(runs))
        record[f'{topic}.sim_time_ranges_s'] = ' '.join(
            f'{_seconds(a, period_ns):.9g}-{_seconds(b, period_ns):.9g}' for a, b in runs[:RANGES_SHOWN])
    return record


def describe(found: dict, period_ns: int) -> str:
    """One line: what the recording lost, topic by topic."""
    parts = []
    for topic, runs in found.items():
        first = ', '.join(f't = {_seconds(a, period_ns):.3f} s' if a == b else
                          f't = {_seconds(a, period_ns):.3f}..{_seconds(b, period_ns):.3f} s' for a, b in runs[:3])
        parts.append(f'{topic} {_count(runs)} ({first}{", ..." if len(runs) > 3 else ""})')
    return 'the recorder lost messages the loop used: ' + '; '.join(parts)


def _count(runs) -> int:
    return sum(b - a + 1 for a, b in runs)


def _seconds(step: int, period_ns: int) -> float:
    return step * period_ns / _NS_PER_S


def read_losses_metadata(metadata: dict) -> tuple:
    """``(line, [[from_s, to_s]])`` of a :data:`LOSSES_METADATA` record read back from a file (its values
    untrusted: what does not read back is left out of the ranges, never raised)."""
    counts, ranges = [], []
    for key, value in sorted(metadata.items()):
        topic, _dot, field = str(key).rpartition('.')
        if field == 'missing_steps':
            counts.append(f'{topic[:80]} {str(value)[:20]}')
        elif field == 'sim_time_ranges_s':
            for text in str(value).split()[:RANGES_SHOWN]:
                low, _dash, high = text.partition('-')
                try:
                    span = [float(low), float(high)]
                except ValueError:
                    continue
                if all(math.isfinite(v) for v in span):
                    ranges.append(span)
    line = ('the recorder lost messages the run used (' + ', '.join(counts) + '): the recording is incomplete'
            if counts else 'the recorder lost messages the run used: the recording is incomplete')
    return line, ranges
