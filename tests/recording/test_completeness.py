# Copyright 2026 The DCT SIL testbench authors
# SPDX-License-Identifier: Apache-2.0
"""The recorder's step ledger: which control steps of the lockstep topics a recording holds."""

import struct

import pytest

from dct_msgs_py import cdr, topics
from dct_scenarios.recording import completeness
from dct_scenarios.recording.completeness import StepLedger

PERIOD = 10_000_000


def _stamped(ns, little=True, body=b'\x00' * 8):
    sec, nanosec = divmod(ns, 1_000_000_000)
    head = b'\x00\x01\x00\x00' if little else b'\x00\x00\x00\x00'
    return head + struct.pack('<iI' if little else '>iI', sec, nanosec) + body


def _stamp(data):
    return cdr.stamp_ns(data)


def _note(ledger, data):
    """The plant's side: it knows the stamp of what it used (no readable stamp: nothing it would use)."""
    try:
        ledger.note(_stamp(data), data)
    except ValueError:
        pass


def _used_and_recorded(ledger, data):
    _note(ledger, data)
    ledger.mark(data)


def test_a_ledger_counts_the_steps_of_stamps_on_the_grid_within_the_run():
    ledger = StepLedger(PERIOD, 100)
    for k in (1, 2, 3, 50, 100):
        _used_and_recorded(ledger, _stamped(k * PERIOD))
    _used_and_recorded(ledger, cdr.clock_bytes(7 * PERIOD))           # a /clock message: the same first field
    _used_and_recorded(ledger, _stamped(60 * PERIOD, little=False))   # big-endian CDR
    for ignored in (_stamped(101 * PERIOD), _stamped(4 * PERIOD + 1), _stamped(0), b'\x07\x87\xbd\xc1' * 4,
                    _stamped(5 * PERIOD)[:11], b'', _stamped(-3 * PERIOD)):
        _used_and_recorded(ledger, ignored)                           # beyond the end, off the grid, no stamp
    seen = [k for k in range(0, 102) if ledger.has(k)]
    assert seen == [1, 2, 3, 7, 50, 60, 100]


def test_only_the_bytes_the_plant_used_count_not_a_stray_with_the_same_stamp():
    ledger = StepLedger(PERIOD, 10)
    own, stray = _stamped(3 * PERIOD, body=b'own.....'), _stamped(3 * PERIOD, body=b'stray...')
    _note(ledger, own)
    ledger.mark(stray)                      # a stray copy of step 3 (a flood's "stale" kind): not the message
    assert not ledger.has(3) and ledger.missing(1, 3) == [(1, 3)]
    ledger.mark(own)
    assert ledger.has(3)
    ledger.mark(_stamped(4 * PERIOD))       # a step the plant never used: nothing to count
    assert not ledger.has(4)


def test_the_answers_may_be_recorded_before_the_plant_takes_them():
    ledgers = completeness.lockstep_ledgers(PERIOD, 100)
    state, pedals, command = (ledgers[t] for t in (topics.PLANT_STATE, topics.PEDALS, topics.TCU_COMMAND))
    for k in range(1, 41):
        _note(state, _stamped(k * PERIOD, body=b'state...'))
        own = _stamped(k * PERIOD, body=b'pedals..')
        pedals.mark(_stamped(k * PERIOD, body=b'stray...'))        # a stray of the very step, first
        pedals.mark(_stamped((k + 3) * PERIOD, body=b'pedals..'))  # one ahead of the loop: kept nowhere
        if k % 2:
            pedals.mark(own)                  # the recorder first, then the plant
            _note(pedals, own)
        else:
            _note(pedals, own)                  # the plant first
            pedals.mark(own)
        if k != 20:                           # the recorder lost the command of 0.20 s
            command.mark(_stamped(k * PERIOD, body=b'command.'))
        _note(command, _stamped(k * PERIOD, body=b'command.'))
    assert pedals.missing(1, 40) == [] and command.missing(1, 40) == [(20, 20)]
    assert not pedals._pending and not command._pending       # resolved as the plant took each step


def test_the_order_of_the_recorder_readers_does_not_matter():
    """Under a flood the recorder's reader of the state ran six steps ahead of its reader of /clock, and a
    state the plant sent again came after a stray of a later step: the first design, by stamps and order,
    called all of those lost (2 of 5 runs of flood_bench --via rtps, 2026-12-22)."""
    ledgers = completeness.lockstep_ledgers(PERIOD, 100)
    clock, state = ledgers[topics.CLOCK], ledgers[topics.PLANT_STATE]
    for k in range(1, 61):
        _note(clock, cdr.clock_bytes(k * PERIOD))
        _note(state, _stamped(k * PERIOD, body=b'state...'))
    state.mark(_stamped(8 * PERIOD, body=b'stray...'))                # a stale stray of step 8 ...
    for k in range(1, 61):
        state.mark(_stamped(k * PERIOD, body=b'state...'))            # ... then the states, 7 re-sent among them
    for k in range(1, 61):
        clock.mark(cdr.clock_bytes(k * PERIOD))                      # /clock recorded well after
    assert state.missing(1, 60) == [] and clock.missing(1, 60) == []


def test_missing_gives_the_runs_of_steps_not_seen():
    ledger = StepLedger(PERIOD, 1000)
    present = set(range(1, 1001)) - {1, 2, 17, 40, 41, 42, 999, 1000} - set(range(100, 300))
    for k in range(1, 1001):
        _note(ledger, _stamped(k * PERIOD))
    for k in present:
        ledger.mark(_stamped(k * PERIOD))
    assert ledger.missing(1, 1000) == [(1, 2), (17, 17), (40, 42), (100, 299), (999, 1000)]
    assert ledger.missing(3, 16) == [] and ledger.missing(5, 4) == []
    every = StepLedger(PERIOD, 180_001)
    for k in range(1, 180_002):
        _used_and_recorded(every, _stamped(k * PERIOD))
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
        _used_and_recorded(ledgers[topics.CLOCK], _stamped(k * PERIOD))
        _note(ledgers[topics.PLANT_STATE], _stamped(k * PERIOD))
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


def test_a_recorder_far_behind_is_checked_by_crc_with_bounded_memory(monkeypatch):
    """Messages the recorder has not taken are held by reference only up to HELD_STEPS; older ones are
    checked by their CRC-32, and a stray of such a step still counts for nothing."""
    monkeypatch.setattr(completeness, 'HELD_STEPS', 4)
    ledger = StepLedger(PERIOD, 100)
    for k in range(1, 31):
        _note(ledger, _stamped(k * PERIOD, body=b'state...'))
    assert len(ledger._held) == 4                                      # steps 27..30; 1..26 by CRC
    for k in range(1, 31):
        ledger.mark(_stamped(k * PERIOD, body=b'stray...'))
    assert ledger.missing(1, 30) == [(1, 30)]
    for k in list(range(1, 13)) + list(range(14, 31)):               # the recorder lost step 13
        ledger.mark(_stamped(k * PERIOD, body=b'state...'))
    assert ledger.missing(1, 30) == [(13, 13)] and not ledger._held
