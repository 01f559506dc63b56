# Copyright 2026 The DCT SIL testbench authors
# SPDX-License-Identifier: Apache-2.0
"""The TCU against sensor faults a production TCU detects (issue 12): a frozen or late sensor frame (its
alive counter, the frame's own sample time) and a failed output or wheel speed sensor (three-way vote with
a locked gear's shaft speed, the failed one replaced)."""

from __future__ import annotations

import dataclasses

import pytest

from dct_tcu.logic import Fault, Tcu

from .closed_loop import make_plant
from .test_protection import P, cruising, run


def test_a_frozen_frame_is_stale_after_the_timeout_and_recovers():
    tcu, plant = cruising(2)
    t0 = plant.time_s + 0.2
    frozen = {}
    log = []

    def freeze(t, inputs):
        if t0 <= t < t0 + 0.3:
            held = frozen.setdefault('inputs', inputs)
            return dataclasses.replace(held, time_s=inputs.time_s, pedals_time_s=None)
        return inputs

    run(tcu, plant, 1.5, corrupt=freeze, log=log)
    stale = [s.time_s for _state, _i, _o, s in log if 'INPUT_STALE' in s.faults]
    assert stale and stale[0] - t0 == pytest.approx(P.stale_timeout_s + 0.01, abs=0.011)
    first = next(k for k, (_s, _i, _o, status) in enumerate(log) if status.time_s == stale[0])
    assert log[first][2].clutch1_pressure_pa == log[first][2].clutch2_pressure_pa == 0.0     # safe state
    assert log[-1][3].faults == () and log[-1][3].state == 'drive'


def test_a_late_frame_whose_sample_time_goes_back_is_stale():
    tcu, plant = cruising(2)
    t0 = plant.time_s + 0.2
    history = []
    log = []

    def delay(t, inputs):
        history.append(inputs)
        if t >= t0 and len(history) > 3:
            return dataclasses.replace(history[-4], time_s=inputs.time_s, pedals_time_s=None)
        return inputs

    run(tcu, plant, 0.5, corrupt=delay, log=log)
    stale = next(s for _state, _i, _o, s in log if 'INPUT_STALE' in s.faults)
    assert stale.time_s == pytest.approx(t0, abs=0.011)


@pytest.mark.parametrize('sensor, fault, substitute', [
    ('output_speed_radps', Fault.OUTPUT_SPEED, 'wheel_speed_radps'),
    ('wheel_speed_radps', Fault.WHEEL_SPEED, 'output_speed_radps'),
])
def test_a_dead_speed_sensor_is_found_by_the_locked_gear_and_replaced(sensor, fault, substitute):
    tcu, plant = cruising(3)
    t0 = plant.time_s + 0.2
    log = []

    def dead(t, inputs):
        if t >= t0:
            setattr(inputs, sensor, 0.0)
        return inputs

    run(tcu, plant, 3.0, throttle=0.3, corrupt=dead, log=log)
    found = next(s for _state, _i, _o, s in log if fault.name in s.faults)
    # the debounce, plus the steps without a locked gear to vote with (a lug downshift may start meanwhile)
    assert P.plausibility_time_s - 0.011 <= found.time_s - t0 <= P.plausibility_time_s + 0.1
    final = log[-1][3]
    assert final.limp_home == 'none' and final.state in ('drive', 'shift') and final.gear >= 3
    assert set(final.faults) == {fault.name}


def _brake_downshift(dead_wheel: bool):
    """3rd at 45 km/h, throttle released, brake 0.4: the 3->2 (and 2->1) brake downshifts; with
    ``dead_wheel`` the wheel speed reads 0 from the start of the first shift's fill (the matrix's
    ``wheel_speed_zero`` on ``brake_32``). Returns the log."""
    tcu, plant = Tcu(), make_plant(speed_mps=45.0 / 3.6, odd_gear=3, clutch1_locked=True)
    run(tcu, plant, 1.5, throttle=0.15)
    started = []

    def dead(t, inputs):
        if dead_wheel and (started or tcu.status().shift_phase not in ('none', 'preselect')):
            started.append(t)
            inputs.wheel_speed_radps = 0.0
        return inputs

    log = []
    run(tcu, plant, 2.5, throttle=0.0, brake=0.4, corrupt=dead, log=log)
    assert started or not dead_wheel
    return log


def test_a_dead_wheel_sensor_during_a_brake_downshift_is_not_used_as_the_shift_reference():
    """The shift control follows the on-coming shaft against the wheel speed (gear x final drive x wheels).
    A wheel speed that disagrees with the output speed and the bus vehicle speed is not used while the
    debounce decides, nor after WHEEL_SPEED: the vehicle speed stands in. Before, the reference of 0 made
    the on-coming clutch of the 3->2 slam shut (about 630 N m) and the driveline rang (0.11 g of powertrain
    acceleration with the throttle released in the matrix)."""
    healthy, faulty = _brake_downshift(False), _brake_downshift(True)
    assert 'WHEEL_SPEED' in faulty[-1][3].faults and faulty[-1][3].limp_home == 'none'
    assert healthy[-1][3].faults == ()

    def peak_clutch2(log):
        return max(abs(state.clutch2_torque_nm) for state, *_ in log)

    def worst_mean_force(log, sign):
        force = [sign * state.tractive_force_n for state, *_ in log]
        return max(sum(force[k:k + 10]) / 10 for k in range(len(force) - 9))   # 0.1 s means

    assert peak_clutch2(faulty) <= 1.1 * peak_clutch2(healthy)
    for sign in (1.0, -1.0):               # acceleration and deceleration of the powertrain
        assert worst_mean_force(faulty, sign) <= 1.1 * worst_mean_force(healthy, sign) + 50.0
    assert faulty[-1][3].gear == healthy[-1][3].gear


def test_a_stuck_output_sensor_through_a_brake_downshift_is_the_output_sensor_s_fault_not_a_half_s():
    """The matrix's ``output_speed_stuck`` on ``brake_32``: the output speed frozen at its value of the
    start while the car brakes through the 3->2. The on-coming shaft misses gear x the stuck output speed
    at the end of the shift but matches the wheels: that is the output sensor's fault (OUTPUT_SPEED, the
    wheels stand in), not a ratio fault of the even half. Before, EVEN_SHAFT_RATIO came first and the TCU
    limped home on the odd half."""
    tcu, plant = Tcu(), make_plant(speed_mps=45.0 / 3.6, odd_gear=3, clutch1_locked=True)
    run(tcu, plant, 1.0, throttle=0.15)
    stuck = []

    def frozen(t, inputs):
        if not stuck:
            stuck.append(inputs.output_speed_radps)
        inputs.output_speed_radps = stuck[0]
        return inputs

    log = []
    run(tcu, plant, 3.0, throttle=0.0, brake=0.4, corrupt=frozen, log=log)
    final = log[-1][3]
    assert any(r.from_gear == 3 and r.to_gear == 2 for r in tcu.shift_records)   # the shift was made
    assert 'OUTPUT_SPEED' in final.faults and final.limp_home == 'none'
    assert not {'ODD_SHAFT_RATIO', 'EVEN_SHAFT_RATIO'} & set(final.faults)


def test_an_offset_output_sensor_from_standstill_is_voted_out_before_any_shaft_ratio_fault():
    """The matrix's ``output_speed_offset`` on ``wltc_stretch``: the output speed reads 15 rad/s high from
    standstill on, and the car launches. At low speed a shaft misses gear x output but agrees with gear x
    wheels within the band the output/wheel vote allows (3 rad/s + 10 %), not within the bare 10 %: the
    vote names the output sensor and no half is failed. Before, a launch held on the brake and then at 0.3
    throttle set both halves' ratio faults after OUTPUT_SPEED (limp-home neutral: the car stopped)."""
    tcu, plant = Tcu(), make_plant()

    def offset(t, inputs):
        if t >= 0.5:
            inputs.output_speed_radps += 15.0
        return inputs

    run(tcu, plant, 2.0, throttle=0.0, brake=1.0, corrupt=offset)          # held on the brake
    for k in range(5):                                                       # the throttle in 0.5 s to 0.3
        run(tcu, plant, 0.1, throttle=0.06 * (k + 1), corrupt=offset)
    log = []
    run(tcu, plant, 5.0, throttle=0.3, corrupt=offset, log=log)
    final = log[-1][3]
    assert plant.state().vehicle_speed_mps > 5.0                  # it launched and drove off
    assert set(final.faults) == {'OUTPUT_SPEED'} and final.limp_home == 'none'


def test_an_offset_output_sensor_at_standstill_is_voted_out_after_the_debounce():
    """The matrix's ``output_speed_offset`` on ``wltc_stretch``: the car stands, held on the brake, and the
    output speed reads 15 rad/s from 0.5 s while the wheels read 0. The meshed gear's shaft stands too and
    votes with the wheels within the output/wheel band, so OUTPUT_SPEED is set once the debounce has run.
    Before, the vote compared the wheels with the shaft within 10 % of the shaft's own creep (about
    1e-6 rad/s) and stayed undecided for 1.5 s."""
    tcu, plant = Tcu(), make_plant()
    log = []

    def offset(t, inputs):
        if t >= 0.5:
            inputs.output_speed_radps += 15.0
        return inputs

    run(tcu, plant, 2.0, throttle=0.0, brake=1.0, corrupt=offset, log=log)
    found = next(s.time_s for _state, _i, _o, s in log if 'OUTPUT_SPEED' in s.faults)
    assert found - 0.5 <= P.plausibility_time_s + 0.02
    assert set(log[-1][3].faults) == {'OUTPUT_SPEED'} and log[-1][3].limp_home == 'none'
