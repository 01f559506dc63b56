# Copyright 2026 The DCT SIL testbench authors
# SPDX-License-Identifier: Apache-2.0
"""The clutch-to-clutch shift state machine on a simple stand-in driveline: every phase, its order for each
kind of shift, the crossover rules, every timeout and abort path, lock-up detection and the shift record."""

from __future__ import annotations

import dataclasses

import pytest

from dct_tcu.logic.gears import clutch_of
from dct_tcu.logic.pressure_profiles import ShiftProfile, slip_trajectory
from dct_tcu.logic.shift_control import LockDetector

from .standin import CAL, MODEL, RATIOS, make_shift, phases_in_order, run_shift

S = CAL.main.shift
DONE = 'done'


@pytest.mark.parametrize('from_gear, to_gear, output, torque, kind, order', [
    (1, 2, 28.9, 285.0, 'power_on_upshift', ['fill', 'torque', 'inertia', 'complete', DONE]),
    (5, 6, 120.0, 250.0, 'power_on_upshift', ['fill', 'torque', 'inertia', 'complete', DONE]),
    (2, 3, 50.0, -20.0, 'power_off_upshift', ['fill', 'torque', 'inertia', 'complete', DONE]),
    (3, 2, 40.0, -30.0, 'power_off_downshift', ['fill', 'torque', 'inertia', 'complete', DONE]),
    (2, 1, 15.0, -25.0, 'power_off_downshift', ['fill', 'torque', 'inertia', 'complete', DONE]),
    (3, 2, 40.0, 250.0, 'power_on_downshift', ['fill', 'inertia', 'torque', 'complete', DONE]),   # speed first
    (4, 3, 60.0, 200.0, 'power_on_downshift', ['fill', 'inertia', 'torque', 'complete', DONE]),
])
def test_phase_order_for_each_kind_of_shift(from_gear, to_gear, output, torque, kind, order):
    toy, shift = make_shift(from_gear, to_gear, output, torque)
    assert shift.kind == kind
    log = run_shift(toy, shift)
    assert phases_in_order(log) == order
    record = shift.record
    assert record.result == 'completed' and record.ratio_ok is True and record.timed_out == []
    assert toy.locked_to == clutch_of(to_gear)                       # the new gear carries the drive
    assert 0.15 <= record.duration_s <= 1.0
    assert sum(record.phase_durations.values()) == pytest.approx(record.end_s - record.start_s)
    assert record.lockup_s is not None and record.start_s < record.lockup_s < record.end_s
    assert record.peak_slip_radps > 10.0
    energy = record.clutch1_energy_j + record.clutch2_energy_j
    assert energy > 0.0


def test_preselect_waits_for_the_synchronizer_then_lets_the_mesh_settle():
    toy, shift = make_shift(1, 2, 28.9, 285.0)
    toy.meshed = False
    log = run_shift(toy, shift, on_step=lambda i, t, sig: setattr(t, 'meshed', i >= 9))   # seen from step 10
    phases = [p for p, _, _ in log]
    assert phases[:10] == ['preselect'] * 10
    settle_steps = round(S.mesh_settle_s / 0.01)
    assert phases[10:10 + settle_steps] == ['preselect'] * settle_steps
    assert phases[10 + settle_steps] == 'fill'
    assert all(out.oncoming_pa == 0.0 for p, out, _ in log[:10])
    assert shift.record.result == 'completed'


def test_torque_phase_crossover_no_flare_and_no_tie_up():
    toy, shift = make_shift(1, 2, 28.9, 285.0)
    log = run_shift(toy, shift)
    torque_steps = [(out, sig) for p, out, sig in log if p == 'torque']
    assert len(torque_steps) >= 5
    for out, sig in torque_steps:
        slip_on = sig.engine_speed_radps - sig.oncoming_shaft_speed_radps
        oncoming = MODEL.torque_at(out.oncoming_pa, slip_on)
        offgoing_capacity = MODEL.torque_at(out.offgoing_pa, 0.0)
        # (b) before the on-coming reaches critical capacity the off-going holds the rest: no flare
        if oncoming < sig.demand_torque_nm:
            assert offgoing_capacity >= sig.demand_torque_nm - oncoming - 1e-6
    # (a) the off-going is released as the on-coming reaches its critical capacity: no tie-up
    last_out, last_sig = [(o, s) for p, o, s in log if p == 'inertia'][0]
    assert last_out.offgoing_pa == 0.0
    assert shift.record.peak_flare_radps < 5.0


def test_torque_reduction_only_in_the_inertia_phase_of_power_on_upshifts_and_ramped_out():
    toy, shift = make_shift(1, 2, 28.9, 285.0)
    log = run_shift(toy, shift)
    assert all(out.torque_reduction_nm == 0.0 for p, out, _ in log if p in ('fill', 'torque'))
    assert max(out.torque_reduction_nm for p, out, _ in log if p == 'inertia') > 0.25 * 285.0
    assert log[-1][1].torque_reduction_nm == 0.0
    for case in ((3, 2, 40.0, -30.0), (2, 3, 50.0, -20.0), (3, 2, 40.0, 250.0)):
        toy, shift = make_shift(*case)
        assert all(out.torque_reduction_nm == 0.0 for _, out, _ in run_shift(toy, shift))


def test_lift_off_during_an_upshift_carries_on_as_a_power_off_upshift():
    toy, shift = make_shift(1, 2, 28.9, 285.0)

    def lift(i, t, sig):
        if i == 8:
            t.torque = -20.0
    run_shift(toy, shift, on_step=lift)
    assert shift.record.result == 'completed' and shift.record.power_changed


# ---------------------------------------------------------------------------------- timeouts
def test_preselect_timeout_cancels_with_a_synchronizer_fault():
    toy, shift = make_shift(1, 2, 28.9, 285.0)
    toy.meshed = False
    log = run_shift(toy, shift)
    assert shift.record.result == 'cancelled' and shift.fault == 'sync'
    assert shift.record.timed_out == ['preselect']
    assert len(log) == pytest.approx(S.preselect_timeout_s / 0.01, abs=1)
    assert toy.locked_to == 1                     # never left the old gear


def test_fill_timeout_aborts_back_to_the_old_gear_with_a_pressure_fault():
    toy, shift = make_shift(1, 2, 28.9, 285.0)
    toy.pressure_gain[2] = 0.0                    # the on-coming clutch never fills
    log = run_shift(toy, shift)
    assert phases_in_order(log) == ['fill', 'abort', DONE]
    assert shift.record.result == 'aborted' and shift.fault == 'pressure' and shift.relocked
    assert shift.record.timed_out == ['fill']
    assert toy.locked_to == 1


def test_torque_phase_timeout_aborts_with_a_pressure_fault():
    toy, shift = make_shift(1, 2, 28.9, 285.0)

    def freeze(i, t, sig):
        if shift.phase == 'torque' and t.frozen[2] is None:
            t.frozen[2] = t.applied[2]            # on-coming pressure stuck at its fill level
    log = run_shift(toy, shift, on_step=freeze)
    assert 'torque' in phases_in_order(log) and shift.record.timed_out == ['torque']
    assert shift.record.result == 'aborted' and shift.fault == 'pressure'


def test_inertia_phase_timeout_forces_lock_up():
    toy, shift = make_shift(1, 2, 28.9, 285.0)

    def stall(i, t, sig):
        if shift.phase == 'inertia':
            t.torque = 2000.0                     # an engine the on-coming cannot pull down in time
    log = run_shift(toy, shift, on_step=stall, max_steps=300)
    assert 'inertia' in shift.record.timed_out
    assert phases_in_order(log)[-2:] == ['complete', DONE]
    assert shift.record.phase_durations['inertia'] == pytest.approx(S.inertia_timeout_s, abs=0.011)


def test_complete_phase_timeout_reports_a_clutch_that_does_not_hold():
    toy, shift = make_shift(1, 2, 28.9, 285.0)

    def slip(i, t, sig):
        if shift.phase == 'complete':
            t.frozen[2] = 1000.0                  # pressure sensor fine, but the engine keeps slipping
            t.locked_to = 0
            t.engine = t.shaft['even'] + 30.0
    run_shift(toy, shift, on_step=slip)
    assert shift.record.timed_out == ['complete'] and shift.fault == 'slip'
    assert shift.record.result == 'completed' and shift.record.ratio_ok is False


def test_abort_timeout_when_the_old_clutch_does_not_relock():
    toy, shift = make_shift(1, 2, 28.9, 285.0)
    toy.pressure_gain[2] = 0.0

    def flare(i, t, sig):
        if shift.phase == 'abort':
            t.locked_to = 0
            t.engine = t.shaft['odd'] + 50.0      # the old clutch cannot catch the engine
    run_shift(toy, shift, on_step=flare)
    assert shift.record.timed_out == ['fill', 'abort']
    assert shift.record.result == 'aborted' and not shift.relocked


def test_speed_phase_timeout_aborts_a_power_on_downshift():
    toy, shift = make_shift(3, 2, 40.0, 250.0)

    def hold(i, t, sig):
        if shift.phase == 'inertia':
            t.engine = t.shaft['odd'] + 5.0       # engine never rises to the new gear's speed
    run_shift(toy, shift, on_step=hold)
    assert 'inertia' in shift.record.timed_out and shift.record.result == 'aborted'


# ------------------------------------------------------------------------------ abort paths
def test_change_of_mind_during_preselect_cancels_at_once():
    toy, shift = make_shift(1, 2, 28.9, 285.0)
    toy.meshed = False
    log = run_shift(toy, shift, wanted=lambda i, t, s: 2 if i < 5 else 1)
    assert shift.record.result == 'cancelled' and len(log) == 6 and shift.fault == ''


def test_change_of_mind_during_fill_aborts_and_relocks_the_old_gear():
    toy, shift = make_shift(1, 2, 28.9, 285.0)
    log = run_shift(toy, shift, wanted=lambda i, t, s: 2 if i < 1 else 1)
    assert phases_in_order(log) == ['fill', 'abort', DONE]
    assert shift.record.result == 'aborted' and shift.relocked and toy.locked_to == 1


def test_change_of_mind_in_the_torque_phase_before_and_after_the_point_of_no_return():
    toy, shift = make_shift(1, 2, 28.9, 285.0)
    early = run_shift(toy, shift, wanted=lambda i, t, s: 1 if s.phase == 'torque' else 2)
    assert 'abort' in phases_in_order(early) and shift.record.result == 'aborted' and toy.locked_to == 1
    toy, shift = make_shift(1, 2, 28.9, 285.0)
    counts = ShiftProfile('optimal', CAL.shift_profiles.upshift['optimal']).torque_phase_counts
    started = {}

    def late(i, t, s):
        if s.phase == 'torque':
            started.setdefault('i', i)
            return 1 if i - started['i'] > S.point_of_no_return * counts + 1 else 2
        return 2 if s.phase != 'inertia' else 1
    log = run_shift(toy, shift, wanted=late)
    assert 'abort' not in phases_in_order(log) and shift.record.result == 'completed'


def test_lift_off_during_the_speed_phase_of_a_power_on_downshift_aborts():
    toy, shift = make_shift(3, 2, 40.0, 250.0)

    def lift(i, t, sig):
        if shift.phase == 'inertia' and i > 6:
            t.torque = -30.0
    log = run_shift(toy, shift, on_step=lift)
    assert phases_in_order(log)[-2:] == ['abort', DONE]
    assert shift.record.result == 'aborted' and 'lifted off' in shift.record.reason
    assert toy.locked_to == 1


def test_cancel_stops_at_once():
    toy, shift = make_shift(1, 2, 28.9, 285.0)
    run_shift(toy, shift, max_steps=8)
    shift.cancel(toy.signals(), 'neutral selected')
    assert shift.done and shift.record.result == 'aborted' and shift.record.reason == 'neutral selected'


# ------------------------------------------------------------------------ lock-up and checks
@pytest.mark.parametrize('wheels_agree_with_the_shaft', [False, True])
def test_ratio_check_after_the_shift(wheels_agree_with_the_shaft):
    """After lock-up the on-coming shaft must turn at 2nd gear x the output speed. An output speed 1.3 times
    the shaft's, with the wheels' reference agreeing with the output: the half's ratio fault. With the
    wheels agreeing with the shaft instead, the output sensor is the suspect and the TCU's output/wheel
    vote names it: no ratio fault here."""
    toy, shift = make_shift(1, 2, 28.9, 285.0)
    signals = toy.signals

    def wheels_as_output(*args, **kwargs):
        sig = signals(*args, **kwargs)
        return sig if wheels_agree_with_the_shaft else dataclasses.replace(
            sig, oncoming_reference_radps=RATIOS.shaft_speed(2, sig.output_speed_radps))
    toy.signals = wheels_as_output

    def wrong(i, t, sig):
        if shift.phase == 'complete':
            t.output = 28.9 * 1.3                 # the output speed disagrees with 2nd gear
    run_shift(toy, shift, on_step=wrong)
    if wheels_agree_with_the_shaft:
        assert shift.record.ratio_ok is True and shift.fault == ''
    else:
        assert shift.record.ratio_ok is False and shift.fault == 'ratio'


def test_lock_detector_counts_samples_and_crossings_inside_the_band():
    d = LockDetector(4.0, 3, 1.0, 10.0)
    assert [d.update(s) for s in (20.0, 3.0, 2.0)] == [False, False, False]
    assert d.update(1.0)
    d = LockDetector(4.0, 3, 1.0, 10.0)
    assert d.update(-6.0, reference_slip=2.0)          # crossed zero, reference agrees
    d = LockDetector(4.0, 3, 1.0, 10.0)
    assert not d.update(-6.0, reference_slip=40.0)     # sensor ringing only
    d = LockDetector(4.0, 3, 0.0, 10.0)
    assert not d.update(-30.0) and not d.update(30.0)


def test_slip_trajectory_starts_and_lands_without_a_step():
    assert slip_trajectory(0.0) == (1.0, 0.0)
    assert slip_trajectory(1.0) == (0.0, 0.0)
    values = [slip_trajectory(i / 1000)[0] for i in range(1001)]
    assert all(b <= a for a, b in zip(values, values[1:]))
    assert abs(slip_trajectory(0.999)[1]) < 0.02 and abs(slip_trajectory(0.001)[1]) < 0.02
    assert slip_trajectory(0.5, start_fraction=0.0)[1] == pytest.approx(slip_trajectory(0.01, start_fraction=0.0)[1])
