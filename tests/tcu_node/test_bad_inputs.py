# Copyright 2026 The DCT SIL testbench authors
# SPDX-License-Identifier: Apache-2.0
"""Bad plant states and pedals: a fault, a safe command (both clutches open), a diagnostic -- and the
lockstep goes on: every state is answered, the plant reaches its end time.

The relay of the rig hands the TCU a corrupted, old or repeated state at 3.0 s, when the car drives in 1st
with clutch 1 locked (launch done, before the 1->2 upshift).
"""

import math

import pytest

from dct_msgs_py import conversions as conv
from dct_msgs_py import rows
from dct_msgs_py.conversions import Pedals

from .rig import PERIOD_NS, StaleAndFuture, copy_state, wot

AT_NS = 3_000_000_000
END_S = 4.0


def _corrupt_at(change):
    def hook(msg, ns):
        if ns != AT_NS:
            return None
        bad = copy_state(msg)
        change(bad)
        return [bad]
    return hook


def _set(row, slot, value):
    def change(msg):
        getattr(msg, slot)[list(msg.name).index(row)] = value
    return change


def _drop_row(row):
    def change(msg):
        i = list(msg.name).index(row)
        for name in ('name', 'position', 'velocity', 'effort'):
            values = list(getattr(msg, name))
            del values[i]
            setattr(msg, name, values)
    return change


def _errors(driver, name=rows.DIAG_TCU_STATE):
    """The distinct ERROR statuses ``name`` on /diagnostics (an event, repeated by a heartbeat meanwhile)."""
    distinct = {}
    for _ns, s in driver.statuses(name, level=2, topic='diagnostics'):
        distinct.setdefault(s.message, s)
    return list(distinct.values())


def _assert_lockstep_went_on(rig):
    driver = rig.driver
    assert rig.plant.steps == round(END_S * 100)
    stamps = driver.command_stamps()
    for k in range(1, rig.plant.steps + 1):            # every state answered (some more than once)
        assert PERIOD_NS * k in stamps


@pytest.mark.parametrize('change, row_text, kind', [
    (_set('engine', 'velocity', math.nan), "row 'engine' velocity (engine_speed_radps): expected a finite number, "
                                           "got nan", 'state_not_finite'),
    (_set('output_shaft', 'velocity', math.inf), "row 'output_shaft' velocity (output_speed_radps): expected a "
                                                 "finite number, got inf", 'state_not_finite'),
    (_drop_row('hollow_shaft'), "missing row 'hollow_shaft'", 'state_missing_row'),
], ids=['nan', 'inf', 'missing_row'])
def test_unreadable_state_opens_both_clutches_sets_a_fault_and_the_node_keeps_answering(
        rig_factory, change, row_text, kind):
    rig = rig_factory(plant=[('end_time_s', END_S)], hook=_corrupt_at(change)).run()
    driver = rig.driver
    before, = driver.command_at(AT_NS - PERIOD_NS)
    assert before.clutch1_pressure_pa > 1e5 and (before.odd_gear_target, before.even_gear_target) == (1, 2)
    command, = driver.command_at(AT_NS)
    assert command.clutch1_pressure_pa == 0.0 and command.clutch2_pressure_pa == 0.0
    assert command.torque_reduction_nm == 0.0
    assert (command.odd_gear_target, command.even_gear_target) == (1, 2)       # the sleeves stay
    errors = _errors(driver)
    assert len(errors) == 1 and row_text in errors[0].message and 'both clutches open' in errors[0].message
    # The core's fault and the safe state in the TCU status of that step.
    values = dict(driver.status_values())[AT_NS]
    assert values['fault'] == 'INPUT_INVALID' and values['state'] == 'safe' and values['input_fault'] == kind
    assert values['limp_home'] == 'neutral'
    faults = [s for _ns, s in driver.statuses(rows.DIAG_TCU_FAULTS, level=2, topic='diagnostics')]
    assert faults and 'INPUT_INVALID' in faults[0].message
    # The core holds the safe state until its inputs have been good for protection.recovery_time_s (0.5 s)...
    held = [c for ns in range(AT_NS, AT_NS + 40 * PERIOD_NS, PERIOD_NS) for c in driver.command_at(ns)]
    assert all(c.clutch1_pressure_pa == 0.0 and c.clutch2_pressure_pa == 0.0 for c in held)
    # ... and drives again afterwards; the status and /diagnostics return to OK.
    assert driver.command_at(round(END_S * 1e9))[0].clutch1_pressure_pa > 0.0
    assert driver.status_values()[-1][1]['fault'] == 'none'
    assert conv.status_level(driver.statuses(rows.DIAG_TCU_STATE, topic='diagnostics')[-1][1]) == 0
    _assert_lockstep_went_on(rig)
    assert rig.tcu.states_rejected == 1


def test_stale_and_future_states_are_refused_not_answered_and_change_nothing(rig_factory):
    old_ns = AT_NS - 50 * PERIOD_NS            # a state from 0.5 s ago and one from the future
    rig = rig_factory(plant=[('end_time_s', END_S)], hook=StaleAndFuture(AT_NS, old_ns))
    rig.run()
    driver, tcu = rig.driver, rig.tcu
    counts = tcu.pairing.admission['state'].counts
    assert (counts['stale'], counts['future']) == (1, 1) and sum(counts.values()) == 2
    original, = driver.command_at(old_ns)                           # not answered again
    assert original.clutch1_pressure_pa > 0.0
    assert not _errors(driver)                                      # nothing the TCU takes was wrong
    # The core never saw them: no input fault, the drive goes on in this and the next step.
    assert not [f for _t, f, _d in tcu.tcu.faults.history]
    now, = driver.command_at(AT_NS)
    nxt, = driver.command_at(AT_NS + PERIOD_NS)
    assert now.clutch1_pressure_pa > 0.0 and nxt.clutch1_pressure_pa > 0.0
    _assert_lockstep_went_on(rig)
    assert all(v['input_fault'] == 'none' for _ns, v in driver.status_values())
    values = conv.status_values(tcu.diagnostics.summary(tcu.summary_values()))
    assert values['refused_state_stale'] == '1' and values['refused_state_future'] == '1'


def test_a_resent_first_state_gets_the_same_answer_again(rig_factory):
    rigs = []

    def hook(msg, ns):
        if ns == PERIOD_NS:
            return [msg, msg]               # twice before it is answered: one answer
        if ns == 2 * PERIOD_NS:
            return [rigs[0].relay.forwarded[PERIOD_NS], msg]     # again after it was answered: the same answer
        if ns == AT_NS:
            return [msg, rigs[0].relay.forwarded[AT_NS - PERIOD_NS]]   # later on, an old state is stale
        return None

    rig = rig_factory(plant=[('end_time_s', END_S)], hook=hook)
    rigs.append(rig)
    rig.run()
    first, second = rig.driver.command_at(PERIOD_NS)
    assert first == second
    assert rig.tcu.pairing.resent_answered == 1
    counts = rig.tcu.pairing.admission['state'].counts
    assert counts['duplicate'] == 1 and counts['stale'] == 1
    assert len(rig.driver.command_at(AT_NS - PERIOD_NS)) == 1
    assert not _errors(rig.driver)
    _assert_lockstep_went_on(rig)


def test_rejected_pedals_keep_the_last_valid_pedals_and_are_reported(rig_factory):
    def pedals(t):
        if round(t * 100) == 300:
            joy = conv.pedals_to_joy(Pedals(throttle=1.0, selector='D'), 0)
            joy.axes[0] = math.nan
            return joy
        return wot(t)

    rig = rig_factory(plant=[('end_time_s', END_S)], pedals=pedals).run()
    driver = rig.driver
    errors = _errors(driver, rows.DIAG_TCU_PEDALS)
    assert len(errors) == 1 and 'throttle' in errors[0].message and 'nan' in errors[0].message
    command, = driver.command_at(AT_NS)
    assert command.clutch1_pressure_pa > 0.0                      # driven on the last valid pedals
    assert rig.tcu.pairing.pedals_rejected == 1 and driver.status_values()[-1][1]['fault'] == 'none'
    assert conv.status_level(driver.statuses(rows.DIAG_TCU_PEDALS, topic='diagnostics')[-1][1]) == 0
    _assert_lockstep_went_on(rig)
