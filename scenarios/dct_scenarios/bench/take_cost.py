# Copyright 2026 The DCT SIL testbench authors
# SPDX-License-Identifier: Apache-2.0
"""What one message costs the process that takes it, by the number of its readers: the other side of
:mod:`.publish_cost`, and what bounds a flood once the sending is cheap.

    python -m dct_scenarios.bench.take_cost [--readers 1,3] [--rate 5000] [--seconds 3] [--json]

For each reader count, a process of its own holds that many raw readers of ``/dct/plant/state`` (the
lockstep QoS) on one ``EventsExecutor``, as the loop's process does, each with a callback that only
counts; this process sends it one serialized flood state message (:mod:`.flood`) ``--rate`` times a
second for ``--seconds`` as RTPS datagrams (:mod:`.rtps_injection`, so that the sending does not take the
CPU the taking needs). Printed per count: messages sent, messages taken (over all readers) and the
reader process's CPU time per message taken, from its first message to its last. A rate above what the
process can take shows as fewer taken than sent times readers. LOCALHOST discovery, the caller's
``ROS_DOMAIN_ID``.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import subprocess
import sys
import time

from dct_msgs_py import topics

from .publish_cost import MATCH_TIMEOUT_S, reader_counts, state_publisher

BATCH = 20                      # messages per send: one or two datagrams of the state
READER_NODE = 'dct_take_cost_readers'
READY = 'ready'

# Counts what its readers take, and its CPU time from the first message taken to the last, until stdin
# closes and then a second passes without a message (the queue drained). It spins as the runner does,
# without returning between messages; a timer of the node ends the spin.
_READERS = f'''
import json, sys, threading, time
import rclpy
from rclpy.clock import Clock, ClockType
from rclpy.context import Context
from rclpy.experimental import EventsExecutor
from rclpy.task import Future
from sensor_msgs.msg import JointState
from dct_msgs_py import qos, topics
context = Context()
rclpy.init(context=context)
node = rclpy.create_node({READER_NODE!r}, context=context, start_parameter_services=False, enable_rosout=False)
taken = [0]
cpu = [None, None]
def count(_data):
    if cpu[0] is None:
        cpu[0] = time.process_time()
    taken[0] += 1
    cpu[1] = time.process_time()
readers = [node.create_subscription(JointState, topics.PLANT_STATE, count, qos.PLANT_STATE_QOS, raw=True)
           for _ in range(int(sys.argv[1]))]
stdin_closed = threading.Event()
finished = Future()
seen = [-1, time.monotonic()]
def check():
    if taken[0] != seen[0]:
        seen[:] = [taken[0], time.monotonic()]
    elif stdin_closed.is_set() and time.monotonic() - seen[1] > 1.0 and not finished.done():
        finished.set_result(True)
node.create_timer(0.1, check, clock=Clock(clock_type=ClockType.STEADY_TIME))
executor = EventsExecutor(context=context)
executor.add_node(node)
deadline = time.monotonic() + {MATCH_TIMEOUT_S!r}
while any(reader.get_publisher_count() < 1 for reader in readers) and time.monotonic() < deadline:
    time.sleep(0.05)
print({READY!r}, flush=True)
threading.Thread(target=lambda: (sys.stdin.readline(), stdin_closed.set()), daemon=True).start()
while not finished.done():   # (without a timeout, the events executor ran the timer only once: rclpy 7.1)
    executor.spin_until_future_complete(finished, timeout_sec=1.0)
print(json.dumps({{'taken': taken[0], 'cpu_s': (cpu[1] - cpu[0]) if cpu[0] is not None else 0.0}}), flush=True)
context.try_shutdown()
'''


def measure(readers: int, rate: float, seconds: float) -> dict:
    """One reader count: ``{'readers', 'matched', 'sent', 'taken', 'cpu_us_per_take'}``."""
    import rclpy
    from rclpy.context import Context

    from .flood import _templates
    from .rtps_injection import RtpsInjector, participant_ports, reader_participants, writer_gid

    message = _templates()[0][topics.PLANT_STATE]
    process = subprocess.Popen([sys.executable, '-c', _READERS, str(readers)], stdin=subprocess.PIPE,
                               stdout=subprocess.PIPE, text=True)
    context = Context()
    rclpy.init(context=context)
    try:
        node, _publisher, matched = state_publisher(context, 'dct_take_cost', readers)
        process.stdout.readline()                     # its readers have matched this writer too
        writer = writer_gid(node, topics.PLANT_STATE)
        destinations = reader_participants(node, topics.PLANT_STATE, writer)
        injector = RtpsInjector(writer, destinations, participant_ports(context.get_domain_id()))
        batch = [message] * BATCH
        sent = 0
        started = time.monotonic()
        while (elapsed := time.monotonic() - started) < seconds:
            if sent + BATCH <= elapsed * rate:
                injector.send(batch)
                sent += BATCH
            else:
                time.sleep(0.0005)
        injector.close()
        node.destroy_node()
    finally:
        context.try_shutdown()
        process.stdin.close()
        out = process.stdout.read()
        process.wait(timeout=60)
    figures = json.loads(out.splitlines()[-1])
    taken = figures['taken']
    return {'readers': readers, 'matched': matched, 'sent': sent, 'taken': taken,
            'cpu_us_per_take': 1e6 * figures['cpu_s'] / taken if taken else None}


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(prog='python -m dct_scenarios.bench.take_cost',
                                     description=__doc__.split('\n\n')[0])
    parser.add_argument('--readers', default='1,3', help='comma-separated reader counts, each >= 1 (default 1,3)')
    parser.add_argument('--rate', type=float, default=5000.0, help='messages sent per second (default 5000)')
    parser.add_argument('--seconds', type=float, default=3.0, help='wall seconds of sending per count')
    parser.add_argument('--json', action='store_true', help='print the results as JSON')
    args = parser.parse_args(argv)
    counts = reader_counts(parser, args.readers, 1)
    if counts is None:
        return 2
    if not (math.isfinite(args.rate) and args.rate > 0):
        print(f'{parser.prog}: --rate: {args.rate!r} is not a positive number', file=sys.stderr)
        return 2
    if not (0.0 < args.seconds < 3600.0):
        print(f'{parser.prog}: --seconds: {args.seconds!r} is not a number of seconds in (0, 3600)', file=sys.stderr)
        return 2
    os.environ['ROS_AUTOMATIC_DISCOVERY_RANGE'] = 'LOCALHOST'     # the readers are another process
    results = [measure(n, args.rate, args.seconds) for n in counts]
    if args.json:
        print(json.dumps(results, indent=2))
    else:
        for r in results:
            cost = 'nothing taken' if r['cpu_us_per_take'] is None else \
                f'{r["cpu_us_per_take"]:.1f} us of the readers\' CPU per message taken'
            print(f'{r["readers"]} reader(s) ({r["matched"]} matched): {r["sent"]:,} sent, {r["taken"]:,} taken '
                  f'(of {r["sent"] * r["readers"]:,}), {cost}')
    return 0 if all(r['matched'] == r['readers'] for r in results) else 1


if __name__ == '__main__':
    sys.exit(main())
