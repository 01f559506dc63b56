# Copyright 2026 The DCT SIL testbench authors
# SPDX-License-Identifier: Apache-2.0
"""RTPS injection, the flood's way of sending more messages a second than rclpy's ``publish()`` can
(:mod:`dct_scenarios.bench.rtps_injection`): a reliable reader of the lockstep QoS in another process
takes every message, in the order sent and byte for byte (a length that is not a multiple of 4 arrives
with the zero bytes that align its submessage), and a datagram lost on the way does not hold back the
ones after it."""

from __future__ import annotations

import json
import select
import subprocess
import sys
import time

import harness
from dct_msgs_py import qos, topics
from dct_scenarios.bench.rtps_injection import RtpsInjector, participant_ports, reader_participants, writer_gid

READER_NODE = 'dct_rtps_injection_reader'
READY = 'reader ready'

# Takes the state with the lockstep QoS until it has ``expected`` messages or 20 s have passed; prints them.
READER = f'''
import json, sys, time
import rclpy
from rclpy.context import Context
from rclpy.experimental import EventsExecutor
from sensor_msgs.msg import JointState
from dct_msgs_py import qos, topics
expected = int(sys.argv[1])
context = Context()
rclpy.init(context=context)
node = rclpy.create_node({READER_NODE!r}, context=context)
taken = []
reader = node.create_subscription(JointState, topics.PLANT_STATE, lambda data: taken.append(bytes(data).hex()),
                                  qos.PLANT_STATE_QOS, raw=True)
executor = EventsExecutor(context=context)
executor.add_node(node)
deadline = time.monotonic() + 30.0
while reader.get_publisher_count() < 1 and time.monotonic() < deadline:
    executor.spin_once(timeout_sec=0.05)
print({READY!r}, flush=True)
deadline = time.monotonic() + 20.0
while len(taken) < expected and time.monotonic() < deadline:
    executor.spin_once(timeout_sec=0.05)
print(json.dumps(taken), flush=True)
'''


def _payloads(first_byte, count, length):
    """``count`` distinct CDR-looking payloads of lengths ``length``, ``length + 1``, ...: aligned or not."""
    return [b'\x00\x01\x00\x00' + bytes([first_byte + k]) * (length + k) for k in range(count)]


def _aligned(payload):
    return payload + b'\x00' * (-len(payload) % 4)


def test_every_message_arrives_in_order_and_a_lost_datagram_holds_nothing_back():
    import rclpy
    from sensor_msgs.msg import JointState

    before, lost, after = _payloads(0, 30, 100), _payloads(50, 5, 300), _payloads(100, 30, 1000)
    expected = before + after
    context = harness.init_localhost_context()
    reader = subprocess.Popen([sys.executable, '-c', READER, str(len(expected))], env=harness.multiprocess_env(),
                              stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        node = rclpy.create_node('dct_rtps_injection_writer', context=context)
        publisher = node.create_publisher(JointState, topics.PLANT_STATE, qos.PLANT_STATE_QOS)
        deadline = time.monotonic() + 30.0
        while publisher.get_subscription_count() < 1 and time.monotonic() < deadline:
            time.sleep(0.05)
        assert select.select([reader.stdout], [], [], 30.0)[0] and reader.stdout.readline().strip() == READY
        writer = writer_gid(node, topics.PLANT_STATE)
        destinations = reader_participants(node, topics.PLANT_STATE, writer)
        assert len(destinations) == 1                 # the reader's process, not this one
        injector = RtpsInjector(writer, destinations, participant_ports(harness.domain_id()), datagram_bytes=4000)
        try:
            injector.send(before)
            ports, injector.ports = injector.ports, []          # the next datagram goes nowhere: lost
            injector.send(lost)
            injector.ports = ports
            injector.send(after)
            assert injector.datagrams > 3          # several to a datagram, and more than one datagram
        finally:
            injector.close()
        out, err = reader.communicate(timeout=60)
    finally:
        if reader.poll() is None:
            reader.kill()
            reader.communicate()
        context.try_shutdown()
    taken = [bytes.fromhex(data) for data in json.loads(out.splitlines()[-1])]
    assert taken == [_aligned(payload) for payload in expected], err[-2000:]
