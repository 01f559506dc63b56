# Copyright 2026 The DCT SIL testbench authors
# SPDX-License-Identifier: Apache-2.0
"""The message contract (dct_msgs_py): row layout, round trips, and refusal of malformed messages."""

import dataclasses
import math
import struct
from array import array

import pytest

from dct_msgs_py import conversions as conv
from dct_msgs_py import qos, rows, topics
from dct_msgs_py.conversions import Pedals, TcuCommand
from dct_plant.state_message import joint_state_to_plant_state, plant_inputs


# ----------------------------------------------------------------------------- fixtures
def _drive(seconds_per_sample=0.5, samples=10):
    """PlantStates from a real DctPlant: launch in 1st with 2nd pre-selected, then a 1->2 shift."""
    from dct_plant.model.plant import DctPlant, InitialConditions, PlantInputs

    plant = DctPlant(initial=InitialConditions(odd_gear=1))
    states = []
    steps_per_sample = round(seconds_per_sample / 0.05)
    for sample in range(samples):
        for step in range(steps_per_sample):
            t = plant.time_s
            shifting = t > 3.0
            p1 = min(1.0, t / 1.0) * 6e5 if not shifting else max(0.0, 6e5 * (1.0 - (t - 3.0) / 0.3))
            p2 = 0.0 if not shifting else min(8e5, 8e5 * (t - 3.0) / 0.3)
            plant.set_inputs(PlantInputs(throttle=0.6, brake=0.0, clutch1_pressure_pa=p1, clutch2_pressure_pa=p2,
                                         odd_gear_target=1, even_gear_target=2, torque_reduction_nm=20.0 * shifting,
                                         grade_rad=0.02))
            plant.advance(0.05)
        state = plant.state()
        # state().energy is the plant's live ledger: freeze this sample's figures.
        states.append(dataclasses.replace(state, energy=dataclasses.replace(state.energy)))
    return states


@pytest.fixture(scope='module')
def driven_states():
    return _drive()


def _wire(msg):
    """Through CDR and back, as a subscriber would get it."""
    from rclpy.serialization import deserialize_message, serialize_message

    return deserialize_message(serialize_message(msg), type(msg))


# ----------------------------------------------------------------------------- layout
def test_layout_carries_every_plant_state_field_and_the_energy_ledger():
    from dct_plant.model.energy_ledger import EnergyLedger
    from dct_plant.model.plant import STATE_FIELDS

    assert conv.carried_state_fields() == set(STATE_FIELDS) | {'energy'}
    assert list(rows.ENERGY_FIELDS) == [f.name for f in dataclasses.fields(EnergyLedger)]
    assert len(set(rows.PLANT_STATE_ROWS)) == len(rows.PLANT_STATE_ROWS)
    paths = [p for _row, *slots in rows.PLANT_STATE_LAYOUT for p in slots if p is not None]
    assert len(paths) == len(set(paths)), 'a field is carried twice'


def test_sleeve_rows_follow_the_gear_selector_order():
    from dct_plant.model.gear_selector import SLEEVE_GEARS

    assert tuple(name.lower() for name in SLEEVE_GEARS) == rows.SLEEVES


def test_topic_table_and_types_import():
    assert topics.PLANT_STATE == '/dct/plant/state'
    assert topics.TCU_COMMAND == '/dct/tcu/command'
    assert topics.PEDALS == '/dct/driver/pedals'
    assert topics.CLOCK == '/clock' and topics.DIAGNOSTICS == '/diagnostics'
    for topic in topics.TOPIC_TYPES:
        cls = topics.message_type(topic)
        assert cls.__name__ == topics.TOPIC_TYPES[topic].rsplit('/', 1)[1]
    with pytest.raises(KeyError, match='/nope'):
        topics.message_type('/nope')


def test_qos_profiles_are_explicit_reliable_volatile_keep_last():
    from rclpy.qos import DurabilityPolicy, HistoryPolicy, ReliabilityPolicy

    for topic in topics.TOPIC_TYPES:
        profile = qos.qos_for(topic)
        assert profile.reliability == ReliabilityPolicy.RELIABLE
        assert profile.durability == DurabilityPolicy.VOLATILE
        assert profile.history == HistoryPolicy.KEEP_LAST
    for topic in topics.LOCKSTEP_TOPICS:
        assert qos.qos_for(topic).depth == qos.LOCKSTEP_DEPTH >= 100
    assert qos.DIAGNOSTICS_QOS.depth == qos.DIAGNOSTICS_DEPTH


def test_a_recorder_reads_the_lockstep_topics_with_a_deeper_history_and_the_rest_as_the_contract():
    for topic in (*topics.TOPIC_TYPES, *topics.FAULT_TOPIC_TYPES):
        contract, recorder = qos.qos_for(topic), qos.recorder_qos_for(topic)
        deeper = topic in topics.LOCKSTEP_TOPICS or contract.depth == qos.LOCKSTEP_DEPTH
        assert recorder.depth == (qos.RECORDER_DEPTH if deeper else contract.depth), topic
        assert (recorder.reliability, recorder.durability, recorder.history) == \
            (contract.reliability, contract.durability, contract.history), topic
    assert qos.RECORDER_DEPTH > qos.LOCKSTEP_DEPTH


# ------------------------------------------------------------------------- plant state
def test_plant_state_round_trip_is_exact(driven_states):
    states = driven_states
    # The drive visits more than one clutch state, both shafts and non-zero energies.
    assert {s.clutch1_state for s in states} >= {1, 2}
    assert any(s.vehicle_speed_mps > 1.0 for s in states)
    assert states[-1].energy.clutch1_loss_j > 0.0
    for k, state in enumerate(states):
        stamp_ns = 10_000_000 * (k + 1)
        msg = conv.plant_state_to_joint_state(state, stamp_ns)
        assert list(msg.name) == list(rows.PLANT_STATE_ROWS)
        assert len(msg.position) == len(msg.velocity) == len(msg.effort) == len(msg.name)
        assert conv.stamp_to_ns(msg.header.stamp) == stamp_ns
        for decoded in (joint_state_to_plant_state(msg), joint_state_to_plant_state(_wire(msg))):
            assert decoded == state
            assert decoded.energy == state.energy
            for field in dataclasses.fields(state):
                assert type(getattr(decoded, field.name)) is type(getattr(state, field.name)), field.name


def test_plant_state_values_sit_in_the_documented_rows(driven_states):
    state = driven_states[-1]
    msg = conv.plant_state_to_joint_state(state, 1)
    row = {name: i for i, name in enumerate(msg.name)}
    assert msg.velocity[row['engine']] == state.engine_speed_radps
    assert msg.effort[row['engine']] == state.engine_torque_nm
    assert msg.position[row['clutch1']] == state.clutch1_state
    assert msg.velocity[row['clutch1']] == state.clutch1_slip_radps
    assert msg.effort[row['clutch1_pressure']] == state.clutch1_pressure_pa
    assert msg.position[row['vehicle']] == state.distance_m
    assert msg.velocity[row['vehicle']] == state.vehicle_speed_mps
    assert msg.effort[row['vehicle']] == state.tractive_force_n
    assert msg.position[row['syn24']] == state.sleeve_positions[1]
    assert msg.position[row['syn24_phase']] == state.sleeve_phases[1]
    assert msg.position[row['energy_clutch1_loss']] == state.energy.clutch1_loss_j
    assert msg.position[row['time']] == state.time_s


def test_plant_state_rows_in_any_order_decode(driven_states):
    state = driven_states[3]
    msg = conv.plant_state_to_joint_state(state, 5)
    order = list(reversed(range(len(msg.name))))
    shuffled = type(msg)()
    shuffled.name = [msg.name[i] for i in order] + ['extra_row']
    for slot in ('position', 'velocity', 'effort'):
        setattr(shuffled, slot, array('d', [getattr(msg, slot)[i] for i in order] + [1.0]))
    assert joint_state_to_plant_state(shuffled) == state


def test_encoder_reuses_a_message(driven_states):
    msg = conv.plant_state_to_joint_state(driven_states[0], 1)
    names = msg.name
    again = conv.plant_state_to_joint_state(driven_states[1], 2, msg)
    assert again is msg and msg.name is names
    assert joint_state_to_plant_state(msg) == driven_states[1]


def test_plant_state_missing_row_nan_and_bad_length_are_named(driven_states):
    msg = conv.plant_state_to_joint_state(driven_states[2], 1)
    i = list(msg.name).index('clutch2')

    missing = _wire(msg)
    missing.name = [n for n in msg.name if n != 'clutch2']
    for slot in ('position', 'velocity', 'effort'):
        values = list(getattr(msg, slot))
        del values[i]
        setattr(missing, slot, array('d', values))
    with pytest.raises(ValueError, match="missing row 'clutch2'"):
        joint_state_to_plant_state(missing)

    nan = _wire(msg)
    nan.velocity[list(nan.name).index('engine')] = float('nan')
    with pytest.raises(ValueError, match=r"row 'engine' velocity \(engine_speed_radps\).*nan"):
        joint_state_to_plant_state(nan)

    inf = _wire(msg)
    inf.effort[list(inf.name).index('vehicle')] = float('-inf')
    with pytest.raises(ValueError, match=r"row 'vehicle' effort.*-inf"):
        joint_state_to_plant_state(inf)

    short = _wire(msg)
    short.effort = array('d', list(msg.effort)[:-1])
    with pytest.raises(ValueError, match=r'effort has %d values for %d names' % (len(msg.name) - 1, len(msg.name))):
        joint_state_to_plant_state(short)

    code = _wire(msg)
    code.position[i] = 1.5
    with pytest.raises(ValueError, match=r"row 'clutch2' position \(clutch2_state\).*1\.5"):
        joint_state_to_plant_state(code)

    flag = _wire(msg)
    flag.position[list(flag.name).index('wheels')] = 2.0
    with pytest.raises(ValueError, match=r"row 'wheels' position \(wheels_held\): expected 0 or 1, got 2\.0"):
        joint_state_to_plant_state(flag)

    twice = _wire(msg)
    twice.name = list(msg.name)
    twice.name[0] = 'engine'
    with pytest.raises(ValueError, match="row 'engine' appears twice"):
        joint_state_to_plant_state(twice)


def test_plant_state_with_wrong_sleeve_count_is_refused(driven_states):
    bad = dataclasses.replace(driven_states[0], sleeve_positions=(0.0, 0.0, 0.0))
    with pytest.raises(ValueError, match='sleeves'):
        conv.plant_state_to_joint_state(bad, 1)


# ------------------------------------------------------------------------- TCU command
def test_tcu_command_round_trip():
    for command in (TcuCommand(), TcuCommand(812345.678, 1.5e6, 3, -1, 57.25), TcuCommand(0.0, 3e5, 5, 6, 0.0)):
        msg = conv.tcu_command_to_joint_state(command, 1_230_000_000)
        assert list(msg.name) == ['clutch1', 'clutch2', 'odd_gear_target', 'even_gear_target', 'torque_reduction']
        assert conv.stamp_to_ns(msg.header.stamp) == 1_230_000_000
        assert msg.effort[0] == command.clutch1_pressure_pa
        assert msg.position[3] == command.even_gear_target
        for decoded in (conv.joint_state_to_tcu_command(msg), conv.joint_state_to_tcu_command(_wire(msg))):
            assert decoded == command
            assert type(decoded.odd_gear_target) is int and type(decoded.even_gear_target) is int


def test_tcu_command_velocity_may_be_empty_and_rows_reordered():
    from sensor_msgs.msg import JointState

    msg = JointState(name=['torque_reduction', 'even_gear_target', 'clutch2', 'odd_gear_target', 'clutch1'],
                     position=[0.0, 4.0, 0.0, 3.0, 0.0], effort=[10.0, 0.0, 2e5, 0.0, 1e5])
    assert conv.joint_state_to_tcu_command(msg) == TcuCommand(1e5, 2e5, 3, 4, 10.0)


@pytest.mark.parametrize('mutate, message', [
    (lambda m: setattr(m, 'name', m.name[:4]), "missing row 'torque_reduction'"),
    (lambda m: m.effort.__setitem__(0, math.nan), r"row 'clutch1' effort \(clutch1_pressure_pa\).*nan"),
    (lambda m: m.effort.__setitem__(1, math.inf), r"row 'clutch2' effort \(clutch2_pressure_pa\).*inf"),
    (lambda m: m.position.__setitem__(2, 2.5), r"row 'odd_gear_target' position.*2\.5"),
    (lambda m: setattr(m, 'position', array('d', [0.0, 0.0, 1.0])), 'position has 3 values for 5 names'),
    (lambda m: setattr(m, 'velocity', array('d', [0.0])), r'velocity has 1 values for 5 names; expected 5 \(or 0\)'),
])
def test_tcu_command_malformed_is_refused_naming_the_row(mutate, message):
    msg = _wire(conv.tcu_command_to_joint_state(TcuCommand(1e5, 0.0, 1, 2, 0.0), 1))
    mutate(msg)
    with pytest.raises(ValueError, match=message):
        conv.joint_state_to_tcu_command(msg)


# ------------------------------------------------------------------------------- pedals
def _f32(value):
    return struct.unpack('f', struct.pack('f', value))[0]


def test_pedals_round_trip():
    cases = [Pedals(), Pedals(0.25, 0.0, -0.03125, 'D', False, False), Pedals(1.0, 0.5, 0.0, 'M', True, False),
             Pedals(0.0, 1.0, 0.0, 'R', False, True), Pedals(0.0, 0.0, 0.0, 'P')]
    for pedals in cases:
        msg = conv.pedals_to_joy(pedals, 42)
        assert len(msg.axes) == 3 and len(msg.buttons) == 7
        assert conv.stamp_to_ns(msg.header.stamp) == 42
        assert conv.joy_to_pedals(msg) == pedals
        assert conv.joy_to_pedals(_wire(msg)) == pedals
    # Joy axes are float32: a value that is not a float32 comes back rounded to one.
    assert conv.joy_to_pedals(conv.pedals_to_joy(Pedals(throttle=0.3), 1)).throttle == _f32(0.3)


def test_pedals_layout():
    msg = conv.pedals_to_joy(Pedals(0.5, 0.25, 0.125, 'D', True, False), 1)
    assert list(msg.axes) == [0.5, 0.25, 0.125]
    assert list(msg.buttons) == [0, 0, 0, 1, 0, 1, 0]
    with pytest.raises(ValueError, match="selector 'X'"):
        conv.pedals_to_joy(Pedals(selector='X'), 1)


@pytest.mark.parametrize('axes, buttons, message', [
    ([0.5, 0.0], [0, 0, 1, 0, 0, 0, 0], 'expected 3 axes'),
    ([0.5, 0.0, 0.0, 0.0], [0, 0, 1, 0, 0, 0, 0], 'expected 3 axes'),
    ([math.nan, 0.0, 0.0], [0, 0, 1, 0, 0, 0, 0], r'axes\[0\] \(throttle\).*nan'),
    ([0.0, math.inf, 0.0], [0, 0, 1, 0, 0, 0, 0], r'axes\[1\] \(brake\).*inf'),
    ([0.0, 0.0, math.nan], [0, 0, 1, 0, 0, 0, 0], r'axes\[2\] \(grade_rad\).*nan'),
    ([0.0, 0.0, 0.0], [0, 0, 1, 0, 0, 0], 'expected 7 buttons'),
    ([0.0, 0.0, 0.0], [0, 0, 0, 0, 0, 0, 0], r'selector P R N D M.*\[0, 0, 0, 0, 0\]'),
    ([0.0, 0.0, 0.0], [1, 0, 0, 1, 0, 0, 0], r'selector.*\[1, 0, 0, 1, 0\]'),
    ([0.0, 0.0, 0.0], [0, 0, 1, 0, 0, 2, 0], r'buttons\[5\] \(paddle_up\).*2'),
])
def test_pedals_malformed_are_refused_naming_the_axis_or_button(axes, buttons, message):
    from sensor_msgs.msg import Joy

    with pytest.raises(ValueError, match=message):
        conv.joy_to_pedals(Joy(axes=axes, buttons=buttons))


# ------------------------------------------------------------------------------- merging
def test_plant_inputs_merges_pedals_and_command():
    from dct_plant.model.plant import PlantInputs

    inputs = plant_inputs(Pedals(0.5, 0.25, 0.01, 'D'), TcuCommand(1e5, 2e5, 3, 4, 15.0))
    assert inputs == PlantInputs(throttle=0.5, brake=0.25, clutch1_pressure_pa=1e5, clutch2_pressure_pa=2e5,
                                 odd_gear_target=3, even_gear_target=4, torque_reduction_nm=15.0, grade_rad=0.01)
    assert conv.PEDAL_INPUT_FIELDS | conv.COMMAND_INPUT_FIELDS == {f.name for f in dataclasses.fields(PlantInputs)}


def test_merged_inputs_drive_the_core():
    from dct_plant.model.plant import DctPlant, InputError

    plant = DctPlant()
    plant.set_inputs(plant_inputs(Pedals(0.3, 0.0, 0.0, 'D'), TcuCommand(0.0, 0.0, 1, 2, 0.0)))
    with pytest.raises(InputError, match='throttle'):
        plant.set_inputs(plant_inputs(Pedals(1.5), TcuCommand()))
    assert plant.inputs.throttle == 0.3


# --------------------------------------------------------------------------- time, status
def test_stamps_are_integer_nanoseconds():
    from builtin_interfaces.msg import Time

    stamp = Time()
    for ns in (1, 10_000_000, 999_999_999, 1_000_000_000, 123_456_789_012):
        conv.set_stamp(stamp, ns)
        assert conv.stamp_to_ns(stamp) == ns and 0 <= stamp.nanosec < 1_000_000_000
    assert conv.seconds_to_ns(0.01) == 10_000_000
    assert conv.stamp_to_ns(conv.clock_message(30_000_000).clock) == 30_000_000


def test_diagnostic_status_helpers():
    status = conv.diagnostic_status('dct_plant: pedals', 2, 'rejected', {'rejected': 3}, hardware_id='dct_plant')
    assert conv.status_level(status) == 2 and status.level == b'\x02'
    assert conv.status_values(status) == {'rejected': '3'}
