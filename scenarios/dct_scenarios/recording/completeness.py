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

So the runner has the recorder keep, per lockstep topic, a :class:`StepLedger`: one bit per control step
(stamp ``k * period``) of the run, set when a message stamped with that step is recorded. When the run
has ended it compares them with what the loop did (:func:`expected_steps`): the plant published
``/clock`` and its state at every step up to its last, and in lockstep mode took pedals and a command
stamped with every step it advanced from. A step missing from a ledger is a message lost to the
recording: the run fails (exit 1), the recording is kept as ``NAME.partial`` with a metadata record
:data:`LOSSES_METADATA` naming the topics, counts and simulated-time ranges, and every reader of the
file reports it as not intact (:class:`~dct_scenarios.recording.integrity.Integrity`).

The state, pedals and command ledgers mark a message only in its topic's order of steps and not ahead
of the newest ``/clock`` recorded (:class:`StepLedger`), so a stray message stamped behind or ahead of
the loop cannot stand in for a lost one. What a stamp cannot tell: a stranger's message stamped with the
very step the loop is at, recorded before the loop's own, fills the bit (the flood never sends those
stamps; keeping strangers off the topics is a job for DDS security). Plain Python, no rclpy.
"""

from __future__ import annotations

import math
import struct

from dct_msgs_py import topics

LOSSES_METADATA = 'dct_recorder_losses'
RANGES_SHOWN = 20                # simulated-time ranges written per topic (the count is always whole)

_STAMP = {1: struct.Struct('<iI'), 0: struct.Struct('>iI')}
_NS_PER_S = 1_000_000_000


class StepLedger:
    """The control steps ``1 .. last_step`` of which a message was seen, one bit each.

    :meth:`mark` takes a serialized message whose first field is a ``builtin_interfaces/Time`` (a header
    stamp, a ``/clock`` value): a stamp on the step grid within the run marks its step; anything else
    (off the grid, beyond the end, no readable stamp) marks nothing. Memory: ``last_step / 8`` bytes.

    A ledger given the ``/clock`` topic's ledger as ``clock`` marks a step only when it is newer than the
    newest it marked and not beyond the step after the newest ``/clock`` recorded. The loop's own messages of
    a topic reach the recorder in the order of their steps (one reader's history is first in, first out,
    also when DDS drops its oldest samples), and none before the plant's ``/clock`` of the step before it.
    A stray message stamped behind the loop -- a flood's "stale" kind, stamped from the newest ``/clock``
    the flood saw, so after the loop's own message of that step and of the next were in the recorder's
    history -- is older than the newest mark by then, and one stamped ahead of the loop is beyond the
    clock: neither can fill the bit of a message the recorder lost. A re-sent message (the plant's state
    sent again, its answers) marks nothing new, or fills the bit of the one lost, which it is a copy of.
    The recorder's readers of the topics may lag behind its reader of ``/clock`` under a flood (seen): a
    message is not refused for coming late, only for coming out of its topic's order.
    """

    __slots__ = ('period_ns', 'last_step', 'newest', 'clock', '_bits')

    def __init__(self, period_ns: int, last_step: int, clock: StepLedger | None = None):
        if period_ns <= 0 or last_step < 0:
            raise ValueError(f'StepLedger: period_ns {period_ns!r} and last_step {last_step!r} must be positive')
        self.period_ns = period_ns
        self.last_step = last_step
        self.clock = clock
        self.newest = 0                  # the newest step marked
        self._bits = bytearray(last_step // 8 + 1)

    def mark(self, data) -> None:
        if len(data) < 12 or data[0] != 0:
            return
        unpack = _STAMP.get(data[1])
        if unpack is None:
            return
        sec, nanosec = unpack.unpack_from(data, 4)
        step, off_grid = divmod(sec * _NS_PER_S + nanosec, self.period_ns)
        if off_grid or not 0 < step <= self.last_step:
            return
        if self.clock is not None and not self.newest < step <= self.clock.newest + 1:
            return                       # behind this topic's newest, or ahead of the loop's clock: not the loop's
        self._bits[step >> 3] |= 1 << (step & 7)
        if step > self.newest:
            self.newest = step

    def has(self, step: int) -> bool:
        return 0 < step <= self.last_step and bool(self._bits[step >> 3] & (1 << (step & 7)))

    def missing(self, first: int, last: int) -> list:
        """``[(from_step, to_step)]``: the runs of steps in ``first .. last`` (inclusive) not seen."""
        runs, start, step, bits = [], None, first, self._bits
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
    """``{topic: StepLedger}`` of the lockstep topics: ``/clock``'s, and the others held to it."""
    clock = StepLedger(period_ns, last_step)
    return {topic: clock if topic == topics.CLOCK else StepLedger(period_ns, last_step, clock)
            for topic in topics.LOCKSTEP_TOPICS}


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
