# Copyright 2026 The DCT SIL testbench authors
# SPDX-License-Identifier: Apache-2.0
"""The recorder's step ledger: which control steps of the lockstep topics a recording holds."""

import struct

import pytest

from dct_msgs_py import cdr, topics
from dct_scenarios.recording import completeness
from dct_scenarios.recording.completeness import StepLedger

PERIOD = 10_000_000


def _stamped(ns, little=True):
    sec, nanosec = divmod(ns, 1_000_000_000)
    head = b'\x00\x01\x00\x00' if little else b'\x00\x00\x00\x00'
    return head + struct.pack('<iI' if little else '>iI', sec, nanosec) + b'\x00' * 8


def test_a_ledger_marks_the_steps_of_stamps_on_the_grid_within_the_run():
    ledger = StepLedger(PERIOD, 100)
    for k in (1, 2, 3, 50, 100):
        ledger.mark(_stamped(k * PERIOD))
    ledger.mark(cdr.clock_bytes(7 * PERIOD))                        # a /clock message: the same first field
    ledger.mark(_stamped(60 * PERIOD, little=False))                # big-endian CDR
    for ignored in (_stamped(101 * PERIOD), _stamped(4 * PERIOD + 1), _stamped(0), b'\x07\x87\xbd\xc1' * 4,
                    _stamped(5 * PERIOD)[:11], b'', _stamped(-3 * PERIOD)):
        ledger.mark(ignored)                                        # beyond the end, off the grid, no stamp
    seen = [k for k in range(0, 102) if ledger.has(k)]
    assert seen == [1, 2, 3, 7, 50, 60, 100]


def test_the_lockstep_ledgers_count_messages_in_their_topics_order_and_not_ahead_of_the_clock():
    ledgers = completeness.lockstep_ledgers(PERIOD, 100)
    clock, state, pedals = (ledgers[t] for t in (topics.CLOCK, topics.PLANT_STATE, topics.PEDALS))
    for k in range(1, 41):
        clock.mark(cdr.clock_bytes(k * PERIOD))
        if k != 20:                                  # the recorder lost state(0.20 s)
            state.mark(_stamped(k * PERIOD))
        pedals.mark(_stamped((k + 3) * PERIOD))      # a stray one stamped ahead of the loop
        pedals.mark(_stamped(k * PERIOD))
        state.mark(_stamped(max(k - 5, 1) * PERIOD))  # a stray "stale" one: behind the loop
    assert state.missing(1, 40) == [(20, 20)]         # the stale copy of 0.20 s did not hide the loss
    assert pedals.missing(1, 40) == [] and not pedals.has(43) and pedals.newest == 40
    # a topic's messages may lag behind /clock (a reader held up by a flood): late is not refused
    for k in range(41, 61):
        clock.mark(cdr.clock_bytes(k * PERIOD))
    for k in range(41, 61):
        state.mark(_stamped(k * PERIOD))
    assert state.missing(41, 60) == []
    # the first state may come before the first /clock (the executor's order at its start)
    fresh = completeness.lockstep_ledgers(PERIOD, 10)
    fresh[topics.PLANT_STATE].mark(_stamped(PERIOD))
    fresh[topics.PLANT_STATE].mark(_stamped(2 * PERIOD))
    assert fresh[topics.PLANT_STATE].missing(1, 2) == [(2, 2)]


def test_missing_gives_the_runs_of_steps_not_seen():
    ledger = StepLedger(PERIOD, 1000)
    present = set(range(1, 1001)) - {1, 2, 17, 40, 41, 42, 999, 1000} - set(range(100, 300))
    for k in present:
        ledger.mark(_stamped(k * PERIOD))
    assert ledger.missing(1, 1000) == [(1, 2), (17, 17), (40, 42), (100, 299), (999, 1000)]
    assert ledger.missing(3, 16) == [] and ledger.missing(5, 4) == []
    every = StepLedger(PERIOD, 180_001)
    for k in range(1, 180_002):
        every.mark(_stamped(k * PERIOD))
    assert every.missing(1, 180_001) == []


def test_expected_steps_follow_what_the_loop_did():
    wanted = completeness.expected_steps(500, True, True)
    assert wanted == {topics.CLOCK: (1, 500), topics.PLANT_STATE: (1, 500), topics.PEDALS: (1, 499),
                      topics.TCU_COMMAND: (1, 499)}
    free = completeness.expected_steps(500, False, False)
    assert set(free) == {topics.CLOCK, topics.PLANT_STATE}


def test_the_losses_record_reads_back_and_a_hostile_one_never_raises():
    ledgers = {topic: StepLedger(PERIOD, 100) for topic in (topics.CLOCK, topics.PLANT_STATE)}
    for k in range(1, 101):
        ledgers[topics.CLOCK].mark(_stamped(k * PERIOD))
        if k not in (30, 31, 77):
            ledgers[topics.PLANT_STATE].mark(_stamped(k * PERIOD))
    found = completeness.losses(ledgers, {topics.CLOCK: (1, 100), topics.PLANT_STATE: (1, 100)})
    assert found == {topics.PLANT_STATE: [(30, 31), (77, 77)]}
    record = completeness.losses_metadata(found, PERIOD)
    assert record == {'/dct/plant/state.missing_steps': '3', '/dct/plant/state.sim_time_ranges_s': '0.3-0.31 0.77-0.77'}
    line, ranges = completeness.read_losses_metadata(record)
    assert ranges == [[0.3, 0.31], [0.77, 0.77]] and '/dct/plant/state 3' in line
    assert 't = 0.300..0.310 s' in completeness.describe(found, PERIOD)
    line, ranges = completeness.read_losses_metadata({'x.sim_time_ranges_s': 'nan-1 a-b 1e999-2 -', 'y' * 10_000: 'z'})
    assert ranges == [] and len(line) < 200


def test_a_ledger_refuses_a_period_that_is_not_positive():
    with pytest.raises(ValueError, match='period_ns'):
        StepLedger(0, 10)
