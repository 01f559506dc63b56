# Copyright 2026 The DCT SIL testbench authors
# SPDX-License-Identifier: Apache-2.0
"""What one published message costs its publisher, by the number of readers it is matched with.

    python -m dct_scenarios.bench.publish_cost [--readers 0,1,3] [--seconds 3] [--json]

The flood of issue 11 is bounded by this: rclpy's ``publish()`` hands the serialized message to the
middleware, which sends it to every matched reader before it returns. For each reader count, a process of
its own holds that many raw readers of ``/dct/plant/state`` (the lockstep QoS, never taken from: they only
have to be matched), and this process publishes one serialized flood state message (:mod:`.flood`) on
that topic as fast as it can for ``--seconds`` of wall time. Printed per count: messages per second and
this process's CPU time per message. LOCALHOST discovery, the caller's ``ROS_DOMAIN_ID``.
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import time

from dct_msgs_py import topics

MATCH_TIMEOUT_S = 30.0
BATCH = 100

_READERS = '''
import sys, time
import rclpy
from rclpy.context import Context
from rclpy.executors import SingleThreadedExecutor
from sensor_msgs.msg import JointState
from dct_msgs_py import qos, topics
context = Context()
rclpy.init(context=context)
node = rclpy.create_node('dct_publish_cost_readers', context=context, start_parameter_services=False,
                         enable_rosout=False)
readers = [node.create_subscription(JointState, topics.PLANT_STATE, lambda _data: None, qos.PLANT_STATE_QOS,
                                    raw=True) for _ in range(int(sys.argv[1]))]
print('ready', flush=True)
sys.stdin.readline()                      # until the publisher is done: stdin closes
context.try_shutdown()
'''


def state_publisher(context, node_name: str, readers: int):
    """``(node, publisher, matched)``: a publisher of the state with the lockstep QoS on a new node of
    ``context``, once it has matched ``readers`` readers (or :data:`MATCH_TIMEOUT_S` has passed)."""
    import rclpy
    from sensor_msgs.msg import JointState

    from dct_msgs_py import qos

    node = rclpy.create_node(node_name, context=context, start_parameter_services=False, enable_rosout=False)
    publisher = node.create_publisher(JointState, topics.PLANT_STATE, qos.PLANT_STATE_QOS)
    deadline = time.monotonic() + MATCH_TIMEOUT_S
    while publisher.get_subscription_count() < readers and time.monotonic() < deadline:
        time.sleep(0.05)
    return node, publisher, publisher.get_subscription_count()


def reader_counts(parser, text: str, minimum: int):
    """The comma-separated reader counts of ``--readers``, or None after printing why they are not."""
    try:
        counts = [int(part) for part in text.split(',')]
    except ValueError:
        counts = []
    if not counts or any(n < minimum for n in counts):
        print(f'{parser.prog}: --readers: {text[:200]!r} is not a comma-separated list of whole numbers '
              f'>= {minimum}', file=sys.stderr)
        return None
    return counts


def measure(readers: int, seconds: float) -> dict:
    """One reader count: ``{'readers', 'matched', 'messages', 'wall_s', 'rate_per_s', 'cpu_us_per_message'}``."""
    import rclpy
    from rclpy.context import Context
    from sensor_msgs.msg import JointState

    from dct_msgs_py import qos

    from .flood import _templates

    message = _templates()[0][topics.PLANT_STATE]
    process = None
    if readers:
        process = subprocess.Popen([sys.executable, '-c', _READERS, str(readers)], stdin=subprocess.PIPE,
                                   stdout=subprocess.PIPE, text=True)
        process.stdout.readline()
    context = Context()
    rclpy.init(context=context)
    try:
        node, publisher, matched = state_publisher(context, 'dct_publish_cost', readers)
        publish = publisher.publish
        sent = 0
        started, cpu = time.perf_counter(), time.process_time()
        while time.perf_counter() - started < seconds:
            for _ in range(BATCH):
                publish(message)
            sent += BATCH
        wall, cpu = time.perf_counter() - started, time.process_time() - cpu
        node.destroy_node()
    finally:
        context.try_shutdown()
        if process is not None:
            process.stdin.close()
            process.wait(timeout=30)
    return {'readers': readers, 'matched': matched, 'messages': sent, 'wall_s': wall, 'rate_per_s': sent / wall,
            'cpu_us_per_message': 1e6 * cpu / sent}


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(prog='python -m dct_scenarios.bench.publish_cost',
                                     description=__doc__.split('\n\n')[0])
    parser.add_argument('--readers', default='0,1,3', help='comma-separated reader counts (default 0,1,3)')
    parser.add_argument('--seconds', type=float, default=3.0, help='wall seconds of publishing per count')
    parser.add_argument('--json', action='store_true', help='print the results as JSON')
    args = parser.parse_args(argv)
    counts = reader_counts(parser, args.readers, 0)
    if counts is None:
        return 2
    if not (0.0 < args.seconds < 3600.0):
        print(f'{parser.prog}: --seconds: {args.seconds!r} is not a number of seconds in (0, 3600)', file=sys.stderr)
        return 2
    os.environ['ROS_AUTOMATIC_DISCOVERY_RANGE'] = 'LOCALHOST'     # the readers are another process
    results = [measure(n, args.seconds) for n in counts]
    if args.json:
        print(json.dumps(results, indent=2))
    else:
        for r in results:
            print(f'{r["readers"]} reader(s) ({r["matched"]} matched): {r["rate_per_s"]:,.0f} messages/s, '
                  f'{r["cpu_us_per_message"]:.1f} us of CPU per message')
    return 0 if all(r['matched'] == r['readers'] for r in results) else 1


if __name__ == '__main__':
    sys.exit(main())
