# Copyright 2026 The DCT SIL testbench authors
# SPDX-License-Identifier: Apache-2.0
"""The wire codecs (dct_msgs_py.cdr and the bytes functions of conversions) against rclpy and Fast DDS."""

import math
import time

import pytest

from dct_msgs_py import cdr
from dct_msgs_py import conversions as conv
from dct_msgs_py import qos, rows, topics
from dct_msgs_py.conversions import Pedals, TcuCommand
from dct_plant.state_message import joint_state_to_plant_state


def _plant_state(speed=12.5):
    from dct_plant.model.plant import DctPlant

    plant = DctPlant()
    plant.advance(0.01)
    state = plant.state()
    state.vehicle_speed_mps = speed
    return state


def _serialize(msg):
    from rclpy.serialization import serialize_message

    return serialize_message(msg)


def test_the_bytes_are_what_an_ordinary_publisher_puts_on_the_wire(ros_context):
    from rclpy.executors import SingleThreadedExecutor
    from rosgraph_msgs.msg import Clock
    from sensor_msgs.msg import JointState, Joy

    import rclpy

    node = rclpy.create_node('wire_check', context=ros_context)
    received = {}
    ns = 123 * 1_000_000_000 + 450_000_000
    state, command = _plant_state(), TcuCommand(8e5, 1.25e5, 3, -1, 40.0)
    pedals = Pedals(throttle=0.3, brake=0.0, grade_rad=0.02, selector='D', paddle_up=True)
    cases = {
        topics.PLANT_STATE: (JointState, conv.plant_state_to_joint_state(state, ns),
                             conv.STATE_WRITER.encode(ns, *conv.plant_state_arrays(state))),
        topics.TCU_COMMAND: (JointState, conv.tcu_command_to_joint_state(command, ns),
                             conv.tcu_command_bytes(command, ns)),
        topics.PEDALS: (Joy, conv.pedals_to_joy(pedals, ns), conv.pedals_bytes(pedals, ns)),
        topics.CLOCK: (Clock, conv.clock_message(ns), cdr.clock_bytes(ns)),
    }
    publishers = {}
    for topic, (msg_type, _msg, _bytes) in cases.items():
        node.create_subscription(msg_type, topic, lambda data, t=topic: received.setdefault(t, data),
                                 qos.qos_for(topic), raw=True)
        publishers[topic] = node.create_publisher(msg_type, topic, qos.qos_for(topic))
    executor = SingleThreadedExecutor(context=ros_context)
    executor.add_node(node)
    deadline = time.monotonic() + 5.0
    while any(p.get_subscription_count() == 0 for p in publishers.values()) and time.monotonic() < deadline:
        executor.spin_once(timeout_sec=0.01)
    for topic, (_type, msg, _bytes) in cases.items():
        publishers[topic].publish(msg)                       # an ordinary message object
    while len(received) < len(cases) and time.monotonic() < deadline:
        executor.spin_once(timeout_sec=0.01)
    executor.shutdown()
    node.destroy_node()
    assert set(received) == set(cases)
    for topic, (_type, _msg, ours) in cases.items():
        assert received[topic] == ours, topic


def test_the_bytes_deserialize_to_the_contract_messages():
    from rclpy.serialization import deserialize_message
    from sensor_msgs.msg import JointState, Joy

    ns = 7 * 1_000_000_000 + 10_000_000
    state = _plant_state(speed=33.25)
    decoded = deserialize_message(conv.STATE_WRITER.encode(ns, *conv.plant_state_arrays(state)), JointState)
    assert joint_state_to_plant_state(decoded) == state
    assert conv.stamp_to_ns(decoded.header.stamp) == ns
    command = TcuCommand(1.0e6, 0.0, 5, 6, 12.5)
    assert conv.joint_state_to_tcu_command(deserialize_message(conv.tcu_command_bytes(command, ns),
                                                               JointState)) == command
    pedals = Pedals(throttle=0.75, brake=0.25, grade_rad=0.0, selector='M', paddle_down=True)
    assert conv.joy_to_pedals(deserialize_message(conv.pedals_bytes(pedals, ns), Joy)) == pedals


def test_command_reader_reads_any_row_order_and_names_the_bad_row():
    from sensor_msgs.msg import JointState

    read = conv.TcuCommandReader()
    ns = 20_000_000
    command = TcuCommand(5e5, 2e5, 1, 2, 0.0)
    assert read(conv.tcu_command_bytes(command, ns)) == (ns, command)
    names = list(rows.TCU_COMMAND_ROWS)[::-1]           # reversed rows, velocity left empty
    msg = conv.tcu_command_to_joint_state(command, ns)
    reordered = JointState(name=names, position=list(msg.position)[::-1], velocity=[],
                           effort=list(msg.effort)[::-1])
    reordered.header.stamp.nanosec = ns
    assert read(_serialize(reordered)) == (ns, command)
    reordered.name = names[1:]
    reordered.position, reordered.effort = list(reordered.position)[1:], list(reordered.effort)[1:]
    with pytest.raises(ValueError, match=f"missing row '{names[0]}'"):
        read(_serialize(reordered))
    bad = conv.tcu_command_to_joint_state(TcuCommand(math.nan, 0.0, 1, 2, 0.0), ns)
    with pytest.raises(ValueError, match=r"row 'clutch1' effort \(clutch1_pressure_pa\): expected a finite"):
        read(_serialize(bad))
    half_gear = conv.tcu_command_to_joint_state(TcuCommand(0.0, 0.0, 1, 2, 0.0), ns)
    half_gear.position[2] = 1.5
    with pytest.raises(ValueError, match='expected a whole number'):
        read(_serialize(half_gear))


def test_joint_state_fields_refuse_what_they_cannot_read():
    from sensor_msgs.msg import JointState

    read = cdr.JointStateFields([('b', rows.EFFORT)])
    good = JointState(name=['a', 'b'], position=[1.0, 2.0], velocity=[3.0, 4.0], effort=[5.0, 6.0])
    assert read(_serialize(good)) == (6.0,)
    twice = JointState(name=['b', 'b'], position=[1.0, 2.0], velocity=[3.0, 4.0], effort=[5.0, 6.0])
    with pytest.raises(ValueError, match='appears twice'):
        read(_serialize(twice))
    short = JointState(name=['a', 'b'], position=[1.0, 2.0], velocity=[3.0], effort=[5.0, 6.0])
    with pytest.raises(ValueError, match='slot 1 has 1 values for 2 names'):
        read(_serialize(short))
    with pytest.raises(ValueError, match='cannot be read'):
        read(_serialize(good)[:30])
    with pytest.raises(ValueError, match='not CDR'):
        read(b'\x07\x07\x00\x00' + bytes(40))
    assert read(_serialize(good)) == (6.0,)              # and a good message again afterwards


def test_pedals_from_bytes_round_trip_and_errors():
    from sensor_msgs.msg import Joy

    ns = 30_000_000
    pedals = Pedals(throttle=0.5, brake=0.0, grade_rad=-0.03125, selector='R')
    assert conv.pedals_from_bytes(conv.pedals_bytes(pedals, ns)) == (ns, pedals)
    two_selectors = Joy(axes=[0.0, 0.0, 0.0], buttons=[0, 0, 1, 1, 0, 0, 0])
    with pytest.raises(ValueError, match='must have exactly one 1'):
        conv.pedals_from_bytes(_serialize(two_selectors))
    with pytest.raises(ValueError, match='expected 3 axes'):
        conv.pedals_from_bytes(_serialize(Joy(axes=[0.0], buttons=[0, 0, 0, 1, 0, 0, 0])))
    with pytest.raises(ValueError, match='truncated'):
        conv.pedals_from_bytes(conv.pedals_bytes(pedals, ns)[:20])


def test_tcu_state_decoder_reads_bytes_as_it_reads_messages():
    from dct_tcu.state_inputs import StateDecoder

    ns = 40_000_000
    state = _plant_state(speed=8.0)
    msg = conv.plant_state_to_joint_state(state, ns)
    decoder = StateDecoder()
    from_bytes = decoder.decode_bytes(conv.STATE_WRITER.encode(ns, *conv.plant_state_arrays(state)))
    from_msg = StateDecoder().decode(msg)
    assert from_bytes.ok and from_bytes.values == from_msg.values
    msg.velocity[msg.name.index(rows.StateRow.ENGINE)] = math.nan
    bad = decoder.decode_bytes(_serialize(msg))
    assert not bad.ok and bad.problems == StateDecoder().decode(msg).problems
    assert "row 'engine' velocity (engine_speed_radps)" in bad.problems[0]
    unreadable = decoder.decode_bytes(b'\x00\x01\x00\x00' + bytes(6))
    assert not unreadable.ok and all(math.isnan(v) for v in unreadable.values)
    assert unreadable.problems[0].startswith('plant state: sensor_msgs/msg/JointState: cannot deserialize')


def test_the_fast_paths_give_the_bytes_and_values_of_the_general_ones():
    """The hot-path codecs (a Joy layout read by one unpack once seen, values packed without arrays)
    against the general code they shortcut."""
    from dct_msgs_py import cdr as wire

    for k, pedals in enumerate([conv.Pedals(0.1, 0.0, -0.03, 'D'), conv.Pedals(1.0, 0.7, 0.2, 'M', True, False),
                                conv.Pedals(0, 0, 0, 'N')]):
        ns = (k + 1) * 10_000_000
        data = conv.pedals_bytes(pedals, ns)
        assert data == conv._PEDALS_WRITER.encode(ns, *conv.pedals_arrays(pedals))   # float32 as array('f')
        assert wire.read_joy(data) == wire._read_joy_fields(data)                     # learnt, then by one unpack
        assert wire.read_joy(data) == wire._read_joy_fields(data)
    other = conv.pedals_to_joy(conv.Pedals(0.5, 0.0, 0.0, 'D'), 20_000_000)
    other.header.frame_id = 'x'                     # a frame id of another length: another layout
    from rclpy.serialization import serialize_message

    data = serialize_message(other)
    assert wire.read_joy(data) == wire._read_joy_fields(data)
    for command in (conv.TcuCommand(3.0e5, 1.25e4, 1, 2, 15.5), conv.TcuCommand(0.0, 0.0, 0, -1, 0.0)):
        assert conv.tcu_command_bytes(command, 30_000_000) == conv._COMMAND_WRITER.encode(
            30_000_000, *conv.tcu_command_arrays(command))
    with pytest.raises(ValueError, match='selector'):
        conv.pedals_bytes(conv.Pedals(selector='X'), 10)


def test_the_plant_nodes_flat_state_gives_the_rows_of_the_state_object():
    """The plant node publishes DctPlant.state_values() through state_arrays, not a PlantState: the same
    values in every slot of every row as the object's own encoding, over a drive that locks, shifts and
    brakes; a layout path the names lack is refused."""
    from dct_plant.model.plant import STATE_VALUE_NAMES, DctPlant, PlantInputs, PlantState
    from dct_plant.state_message import state_arrays

    plant = DctPlant()
    for k in range(400):
        plant.set_inputs(PlantInputs(throttle=0.4 if k < 250 else 0.0, brake=0.0 if k < 250 else 0.6,
                                     clutch1_pressure_pa=min(k * 4000.0, 6.0e5), odd_gear_target=1,
                                     even_gear_target=2))
        plant.advance(0.01)
        values = plant.state_values()
        assert state_arrays(values) == conv.plant_state_arrays(plant.state())
        assert conv.plant_state_arrays(PlantState.from_values(values)) == state_arrays(values)
    assert plant.state().clutch1_state == 2                         # the drive did lock the clutch
    with pytest.raises(RuntimeError, match='energy.stored_j'):
        conv.state_arrays_reader(tuple(n for n in STATE_VALUE_NAMES if n != 'energy.stored_j'))
