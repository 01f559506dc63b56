# Copyright 2026 The DCT SIL testbench authors
# SPDX-License-Identifier: Apache-2.0
"""A flood of malformed and mis-stamped messages on every lockstep input: ``/dct/plant/state``,
``/dct/driver/pedals`` and ``/dct/tcu/command``, at a set rate per topic, from a process of its own.

    python -m dct_scenarios.bench.flood --rate 20000 --duration 10 --end-time 12

(LOCALHOST discovery, the caller's ROS_DOMAIN_ID). It waits for the loop's first ``/clock``, floods
for ``--duration`` s of wall time and prints one JSON line: messages sent per topic and kind, the
rate held, the wall time.

What it sends, in turn (:data:`KINDS`), none of them the message a node of the loop waits for:

* ``future`` -- a well-formed message stamped on the step grid after the run's end (``--end-time``),
  so no node ever reaches that step;
* ``off_grid`` -- well-formed, stamped anywhere in ``[0, 2 * end]`` but never on the step grid;
* ``stale`` -- well-formed, stamped on the grid 1..100 steps before the newest ``/clock`` the flood
  has seen (the loop is at that step or later: a late duplicate of a real step);
* ``zero`` -- well-formed, stamped 0;
* ``garbage`` -- stamped like ``future`` or ``stale``, values NaN, 1e12, -1e30;
* ``truncated`` -- a mis-stamped well-formed message cut short after its stamp;
* ``noise`` -- random bytes that are not CDR (first byte 0x07) or too short for a stamp.

A message stamped exactly with the step a node waits for cannot be told from the real one by its stamp
(that takes authentication, e.g. SROS2); the flood never sends one, by the rules above. Every
well-formed flood message carries ``header.frame_id`` :data:`FLOOD_FRAME_ID` (the loop's own messages
have an empty one; no node looks at it), so a recording can tell the run's own messages from the flood's
(:func:`own_messages`).
"""

from __future__ import annotations

import argparse
import json
import math
import os
import random
import struct
import sys
import time

from dct_msgs_py import cdr
from dct_msgs_py import conversions as conv
from dct_msgs_py import rows, topics

FLOOD_FRAME_ID = 'flood'
FLOOD_NODE = 'dct_flood'
FLOOD_LISTENER_NODE = 'dct_flood_listener'   # its never-spun reader of the state
FLOOD_PEER_NODE = 'dct_flood_peer'     # the loop's probe the flood waits to discover (flood_bench)
KINDS = ('future', 'off_grid', 'stale', 'zero', 'garbage', 'truncated', 'noise')
FLOOD_TOPICS = (topics.PLANT_STATE, topics.PEDALS, topics.TCU_COMMAND)
PERIOD_NS = 10_000_000
BATCH = 100                     # messages per topic between two looks at the clock
# How the messages are sent: through rclpy's publish(), or as RTPS datagrams in the publishers' name
# (:mod:`.rtps_injection`), many messages to a datagram, which costs the sender a fraction of the CPU.
VIA_PUBLISH, VIA_RTPS = 'publish', 'rtps'
VIAS = (VIA_PUBLISH, VIA_RTPS)
_STAMP = struct.Struct('<iI')


READY_LINE = 'flood ready'    # on stdout once the flood process listens for /clock (start_flood waits for it)


def _templates():
    """One well-formed flood message per topic (frame id 'flood'), and one with absurd values."""
    state = cdr.JointStateWriter(rows.PLANT_STATE_ROWS, FLOOD_FRAME_ID)
    n = len(rows.PLANT_STATE_ROWS)
    command = cdr.JointStateWriter(rows.TCU_COMMAND_ROWS, FLOOD_FRAME_ID)
    m = len(rows.TCU_COMMAND_ROWS)
    joy = cdr.JoyWriter(len(rows.PEDAL_AXES), len(rows.PEDAL_BUTTONS), FLOOD_FRAME_ID)
    buttons = (0, 0, 0, 1, 0, 0, 0)
    good = {topics.PLANT_STATE: state.encode(0, [0.5] * n, [100.0] * n, [10.0] * n),
            topics.PEDALS: joy.encode(0, (1.0, 0.0, 0.0), buttons),
            topics.TCU_COMMAND: command.encode(0, (0.0, 0.0, 1.0, 2.0, 0.0), [0.0] * m, (1.5e6, 1.5e6, 0, 0, 0))}
    bad = {topics.PLANT_STATE: state.encode(0, [math.nan] * n, [1e12] * n, [-1e30] * n),
           topics.PEDALS: joy.encode(0, (math.nan, 1e12, -1e30), (7, 7, 7, 7, 7, 7, 7)),
           topics.TCU_COMMAND: command.encode(0, (1e12, math.nan, 7.0, 9.0, -1.0), [0.0] * m,
                                              (1e12, -1e30, 0, 0, math.nan))}
    return good, bad


class FloodMessages:
    """The flood's messages, kind after kind, for one topic; ``clock_ns`` is the newest /clock seen."""

    def __init__(self, topic: str, end_ns: int, seed: int = 0, period_ns: int = PERIOD_NS):
        good, bad = _templates()
        self.good, self.bad = bytearray(good[topic]), bytearray(bad[topic])
        self.end_ns = end_ns
        self.period_ns = period_ns
        self.random = random.Random(seed)
        self.counts = dict.fromkeys(KINDS, 0)
        self._kind = 0

    def _future(self) -> int:
        return self.end_ns + self.period_ns * self.random.randint(1, 10 ** 6)

    def _stale(self, clock_ns: int) -> int:
        steps = clock_ns // self.period_ns - self.random.randint(1, 100)
        return steps * self.period_ns if steps >= 1 else self._future()

    def _stamped(self, template: bytearray, ns: int) -> bytes:
        _STAMP.pack_into(template, 4, *divmod(ns, cdr.NS_PER_S))
        return bytes(template)

    def next(self, clock_ns: int) -> bytes:
        kind = KINDS[self._kind]
        self._kind = (self._kind + 1) % len(KINDS)
        self.counts[kind] += 1
        r = self.random
        if kind == 'future':
            return self._stamped(self.good, self._future())
        if kind == 'off_grid':
            ns = r.randrange(0, 2 * self.end_ns)
            return self._stamped(self.good, ns + 1 if ns % self.period_ns == 0 else ns)
        if kind == 'stale':
            return self._stamped(self.good, self._stale(clock_ns))
        if kind == 'zero':
            return self._stamped(self.good, 0)
        if kind == 'garbage':
            return self._stamped(self.bad, self._future() if r.random() < 0.5 else self._stale(clock_ns))
        if kind == 'truncated':
            data = self._stamped(self.good, self._future())
            return data[:r.randrange(12, len(data))]
        length = r.randrange(0, 64)
        if length >= 12:
            return b'\x07' + r.randbytes(length - 1)
        return r.randbytes(length)


def own_messages(messages):
    """The run's own messages among ``(stamp, data)`` recorded on a lockstep topic: those that carry a
    readable header whose frame id is empty (the flood's have 'flood' or none at all), in recorded
    order, the first one per stamp (a re-sent first state and its second answer are the same bytes)."""
    seen = set()
    out = []
    for data in messages:
        try:
            if cdr.frame_id(data):
                continue
            ns = cdr.stamp_ns(data)
        except ValueError:
            continue
        if ns not in seen:
            seen.add(ns)
            out.append(bytes(data))
    return out


def _publishing(publisher):
    def send(batch):
        for data in batch:
            publisher.publish(data)
    return send


def _injectors(node, flood_topics):
    """One :class:`~.rtps_injection.RtpsInjector` per flooded topic, in the name of this node's publisher of
    it, to the participants (other than this one) of the topic's readers and of the /clock publishers (the
    loop's, whose readers discovery may not have shown yet)."""
    from .rtps_injection import RtpsInjector, participant_ports, reader_participants, writer_gid

    ports = participant_ports(node.context.get_domain_id())
    injectors = []
    for topic in flood_topics:
        writer = writer_gid(node, topic)
        loop = reader_participants(node, topic, writer) | {
            bytes(info.endpoint_gid)[:12] for info in node.get_publishers_info_by_topic(topics.CLOCK)}
        injectors.append(RtpsInjector(writer, sorted(loop - {writer[:12]}), ports))
    return injectors


def flood(rate_per_topic: float, duration_s: float, end_ns: int, *, seed: int = 0, start_timeout_s: float = 60.0,
          context=None, flood_topics=FLOOD_TOPICS, ready=None, peer: str | None = None, via: str = VIA_PUBLISH) -> dict:
    """Send the flood (blocking) once the loop's first /clock is seen; the figures of what was sent.
    ``ready()`` is called once the node listens for /clock, its publishers exist and, with ``peer`` (a node
    name), once this process has discovered that node: discovery is not symmetric, and a loop whose process
    this one has not discovered yet could run to its end before the flood hears its first /clock. ``via``:
    one of :data:`VIAS`."""
    import rclpy
    from rclpy.qos import QoSProfile, ReliabilityPolicy

    from dct_msgs_py import qos

    own = context is None
    if own:
        from rclpy.context import Context
        os.environ.setdefault('ROS_AUTOMATIC_DISCOVERY_RANGE', 'LOCALHOST')
        context = Context()
        rclpy.init(context=context)
    node = rclpy.create_node(FLOOD_NODE, context=context, start_parameter_services=False, enable_rosout=False)
    listener = None
    try:
        clock = [0]

        def on_clock(data):
            ns = cdr.stamp_ns(data)
            if ns > clock[0]:
                clock[0] = ns

        from rosgraph_msgs.msg import Clock
        newest = QoSProfile(depth=1, reliability=ReliabilityPolicy.BEST_EFFORT)
        clock_sub = node.create_subscription(Clock, topics.CLOCK, on_clock, newest, raw=True)
        publishers = [node.create_publisher(topics.message_type(topic), topic, qos.qos_for(topic))
                      for topic in flood_topics]
        floods = [FloodMessages(topic, end_ns, seed + i) for i, topic in enumerate(flood_topics)]
        # A reader of the loop's state, on a node that is never spun (it only has to exist): the plant waits
        # for every state reader the graph shows before its first step, so a loop started once this reader
        # is in its graph (flood_bench.start_flood) waits until it is matched to this process.
        listener = rclpy.create_node(FLOOD_LISTENER_NODE, context=context, start_parameter_services=False,
                                     enable_rosout=False)
        listener.create_subscription(topics.message_type(topics.PLANT_STATE), topics.PLANT_STATE, lambda _data: None,
                                     newest, raw=True)
        from rclpy.executors import SingleThreadedExecutor
        executor = SingleThreadedExecutor(context=context)
        executor.add_node(node)
        deadline = time.monotonic() + start_timeout_s
        while peer is not None and peer not in {name for name, _ns in node.get_node_names_and_namespaces()}:
            if time.monotonic() > deadline:
                return {'error': f'node {peer!r} not discovered within {start_timeout_s} s', 'sent': 0}
            time.sleep(0.02)
        if ready is not None:
            ready()
        # Started by the loop's /clock: its first tick, or its publisher matched to this process (a loaded
        # machine may not run this process while the ticks come).
        while clock[0] == 0 and clock_sub.get_publisher_count() == 0 and time.monotonic() < deadline:
            executor.spin_once(timeout_sec=0.05)
        if clock[0] == 0 and clock_sub.get_publisher_count() == 0:
            return {'error': f'no /clock within {start_timeout_s} s ({node.count_publishers(topics.CLOCK)} /clock '
                             f'publishers in this process\'s graph, nodes {sorted(n for n, _ns in node.get_node_names_and_namespaces())})',
                    'sent': 0}
        if via == VIA_RTPS:
            injectors = _injectors(node, flood_topics)
            senders = [injector.send for injector in injectors]
        else:
            injectors = []
            senders = [_publishing(publisher) for publisher in publishers]
        start = time.monotonic()
        cpu_start = time.process_time()
        sent = 0
        interval = BATCH / rate_per_topic
        next_batch = start
        while True:
            now = time.monotonic()
            if now - start >= duration_s:
                break
            if now < next_batch:
                executor.spin_once(timeout_sec=min(next_batch - now, 0.005))
                continue
            executor.spin_once(timeout_sec=0.0)
            ns = clock[0]
            for send, messages in zip(senders, floods):
                send([messages.next(ns) for _ in range(BATCH)])
            sent += BATCH
            next_batch += interval
            if next_batch < now - 1.0:           # far behind: do not try to catch up a burst
                next_batch = now
        wall = time.monotonic() - start
        cpu = time.process_time() - cpu_start
        executor.shutdown()
        for injector in injectors:
            injector.close()
        return {'rate_per_topic_target': rate_per_topic, 'sent_per_topic': sent, 'wall_s': wall,
                'rate_per_topic_held': sent / wall if wall > 0 else 0.0, 'via': via,
                'cpu_us_per_message': 1e6 * cpu / (sent * len(flood_topics)) if sent else None,
                'topics': list(flood_topics),
                'kinds': {topic: messages.counts for topic, messages in zip(flood_topics, floods)},
                'last_clock_s': clock[0] / 1e9}
    finally:
        node.destroy_node()
        if listener is not None:
            listener.destroy_node()
        if own:
            context.try_shutdown()


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(prog='python -m dct_scenarios.bench.flood', description=__doc__.split('\n\n')[0])
    parser.add_argument('--rate', type=float, default=20000.0, help='messages per second per topic')
    parser.add_argument('--duration', type=float, default=10.0, help='wall seconds of flood')
    parser.add_argument('--end-time', type=float, required=True, help="the run's end time (s, simulated)")
    parser.add_argument('--seed', type=int, default=0)
    parser.add_argument('--topics', default=','.join(FLOOD_TOPICS), help='comma-separated topics to flood')
    parser.add_argument('--peer', help='say ready only once a node of this name is discovered')
    parser.add_argument('--via', choices=VIAS, default=VIA_PUBLISH,
                        help="send through rclpy's publish() or as RTPS datagrams, many messages to one")
    args = parser.parse_args(argv)
    chosen = tuple(t for t in args.topics.split(',') if t)
    unknown = [t for t in chosen if t not in FLOOD_TOPICS]
    if unknown or not chosen:
        print(f'{parser.prog}: --topics: {args.topics!r}: each must be one of {", ".join(FLOOD_TOPICS)}', file=sys.stderr)
        return 2
    for name, value in (('--rate', args.rate), ('--duration', args.duration), ('--end-time', args.end_time)):
        if not (math.isfinite(value) and value > 0):
            print(f'{parser.prog}: {name}: {value!r} is not a positive number', file=sys.stderr)
            return 2
    result = flood(args.rate, args.duration, conv.seconds_to_ns(args.end_time), seed=args.seed, flood_topics=chosen,
                   peer=args.peer, ready=lambda: print(READY_LINE, flush=True), via=args.via)
    print(json.dumps(result), flush=True)
    return 0 if 'error' not in result else 1


if __name__ == '__main__':
    sys.exit(main())
