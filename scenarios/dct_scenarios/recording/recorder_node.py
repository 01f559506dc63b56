# Copyright 2026 The DCT SIL testbench authors
# SPDX-License-Identifier: Apache-2.0
"""The recorder node ``dct_recorder``: every topic of the testbench to one MCAP file, as rosbag2 would.

Raw subscriptions (``raw=True``): the callback gets the CDR bytes as they were on the wire and hands
them, with the receive time, to :class:`dct_scenarios.recording.recorder.McapRecorder`, whose writer process
writes the file. Nothing is deserialized, and the lockstep never waits for the disk. A wall-clock timer
hands a partial batch over to the writer process every ``IDLE_SEND_PERIOD_S``, so that when messages stop
coming (a paused or finished lockstep, a quiet topic) they still reach the file soon.

Each subscription uses the contract's QoS for its topic with a deeper history for the lockstep topics
(:func:`dct_msgs_py.qos.recorder_qos_for`: RELIABLE, KEEP_LAST 5000): the recorder is not part of the
barrier and may fall behind by up to the depth without losing a message; beyond it (a flood on a
lockstep topic) DDS drops the oldest unread sample, and the runner's step ledgers (:mod:`.completeness`,
:meth:`RecorderNode.keep_step_ledgers`) find any of the loop's own messages lost that way. A topic's
channel is registered when its first message arrives, with the QoS profiles its publishers offer (read
from the graph, as rosbag2 does); a topic that saw no message is registered when
the file is closed, so every topic is in the file.

Log time is the receive time (system clock, ns, made strictly increasing so that it orders the
messages as they were received); publish time is the message's header stamp (simulated time) or, for
``/clock``, its clock value.

``main()`` (``ros2 run dct_scenarios recorder_node --ros-args -p output:=run.mcap``) records until
Ctrl-C or SIGTERM and then finishes the file; exit 0, or 1 when the file cannot be created.
"""

from __future__ import annotations

import sys
import time

from rclpy.clock import Clock, ClockType
from rclpy.node import Node

from dct_msgs_py import qos, topics

from dct_msgs_py.node_support import configure_or_destroy, declare_parameters, run_main
from .recorder import COMPRESSIONS, DEFAULT_CHUNK_SIZE, DEFAULT_FLUSH_PERIOD_S, McapRecorder, RecorderError
from .recorder import offered_qos_profiles_yaml

NODE_NAME = 'dct_recorder'
IDLE_SEND_PERIOD_S = 0.1
ALL_TOPICS = tuple(topics.TOPIC_TYPES)

PARAMETERS = {
    'output': ('dct_recording.mcap', dict(
        description='The MCAP file to write (created with its folders; an existing file is replaced).',
        read_only=True)),
    'topics': (list(ALL_TOPICS), dict(
        description='Topics to record; each must be a topic of the testbench (dct_msgs_py.topics).',
        read_only=True)),
    'compression': ('zstd', dict(
        description=f'Chunk compression: one of {", ".join(COMPRESSIONS)}.', read_only=True)),
    'chunk_size': (DEFAULT_CHUNK_SIZE, dict(
        description='Chunk size in bytes of uncompressed records.', read_only=True, int_range=(1024, 1 << 30))),
    'flush_period_s': (DEFAULT_FLUSH_PERIOD_S, dict(
        description='Wall-clock seconds after which the current chunk is written even if not full: at most '
                    'this much is lost when the process is killed.', read_only=True, float_range=(0.01, 3600.0))),
}


class RecorderConfigurationError(ValueError):
    """The node cannot start (unknown topic, bad compression, file not creatable)."""


class _Tap:
    """The callback of one topic: receive time, lazy channel registration, hand-over to the writer."""

    __slots__ = ('node', 'topic', 'type_name', 'channel', 'received', 'ledger')

    def __init__(self, node, topic, type_name):
        self.node, self.topic, self.type_name = node, topic, type_name
        self.channel = None
        self.received = 0
        self.ledger = None          # a completeness.StepLedger, when the runner checks this topic

    def __call__(self, data):
        if self.ledger is not None:
            self.ledger.mark(data)
        node = self.node
        now = time.time_ns()
        if now <= node.last_log_time_ns:
            now = node.last_log_time_ns + 1
        node.last_log_time_ns = now
        if self.channel is None:
            self.channel = node.register(self.topic)
        node.recorder.write(self.channel, data, now)
        self.received += 1


class RecorderNode(Node):
    """The ``dct_recorder`` node. ``**kwargs`` go to :class:`rclpy.node.Node`.

    :meth:`close` (also called by ``destroy_node``) finishes the file. :attr:`received` counts the
    messages per topic.
    """

    def __init__(self, **kwargs):
        super().__init__(NODE_NAME, **kwargs)
        self.recorder = None
        configure_or_destroy(self, self._configure)

    def _configure(self):
        declare_parameters(self, PARAMETERS)
        get = self.get_parameter
        wanted = list(get('topics').value or [])
        unknown = [t for t in wanted if t not in topics.TOPIC_TYPES and t not in topics.FAULT_TOPIC_TYPES]
        if unknown or len(set(wanted)) != len(wanted):
            raise RecorderConfigurationError(f'parameter topics: value {wanted!r} must be distinct topics of '
                                             f'{list(ALL_TOPICS)}')
        compression = get('compression').value
        if compression not in COMPRESSIONS:
            raise RecorderConfigurationError(f'parameter compression: value {compression!r} is not one of '
                                             f'{", ".join(COMPRESSIONS)}')
        self.output = get('output').value
        if not self.output:
            raise RecorderConfigurationError("parameter output: value '' is not a file name")
        try:
            self.recorder = McapRecorder(self.output, compression=compression, chunk_size=get('chunk_size').value,
                                         flush_period_s=get('flush_period_s').value)
        except RecorderError as error:
            raise RecorderConfigurationError(str(error)) from None
        self.last_log_time_ns = 0
        self._taps = {}
        for topic in wanted:
            tap = _Tap(self, topic, topics.type_name(topic))
            self._taps[topic] = tap
            self.create_subscription(topics.message_type(topic), topic, tap, qos.recorder_qos_for(topic), raw=True)
        self.create_timer(IDLE_SEND_PERIOD_S, self.recorder.send_pending, clock=Clock(clock_type=ClockType.STEADY_TIME))
        self.get_logger().info(f'recording {", ".join(wanted)} to {self.output} ({compression})')

    def keep_step_ledgers(self, ledgers: dict) -> None:
        """Mark each recorded message of ``ledgers``' topics in its :class:`~.completeness.StepLedger` (the
        runner's check that the recording holds every lockstep message the loop used)."""
        for topic, ledger in ledgers.items():
            self._taps[topic].ledger = ledger

    @property
    def received(self) -> dict:
        return {topic: tap.received for topic, tap in self._taps.items()}

    def register(self, topic) -> int:
        """Register the channel of ``topic`` with the QoS its publishers offer (the contract's if none, or
        when the graph can no longer be asked: the context already shut down by SIGINT before the close)."""
        offered = [info.qos_profile for info in self.get_publishers_info_by_topic(topic)] if self.context.ok() else []
        if not offered:
            offered = [qos.qos_for(topic)]
        return self.recorder.add_channel(topic, topics.type_name(topic), offered_qos_profiles_yaml(offered))

    def add_metadata(self, name, data) -> None:
        self.recorder.add_metadata(name, data)

    def close(self, commit: bool = True) -> None:
        """Register the topics that saw no message, then finish the file (idempotent); with ``commit`` it is
        renamed into place, else (a run that failed) it stays beside it as ``NAME.partial``."""
        if self.recorder is None or self.recorder.closed:
            return
        for topic, tap in self._taps.items():
            if tap.channel is None:
                tap.channel = self.register(topic)
        self.recorder.close(commit)
        where = self.output if commit else self.recorder.partial
        self.get_logger().info(f'recording finished: {where} ({sum(self.received.values())} messages)')

    def destroy_node(self):
        try:
            self.close()
        finally:
            super().destroy_node()


def main(args=None):
    """``ros2 run dct_scenarios recorder_node --ros-args -p output:=FILE.mcap``: records until Ctrl-C or
    SIGTERM, then finishes the file; 1 when it cannot start or the file cannot be finished."""
    return run_main(NODE_NAME, lambda context: RecorderNode(context=context), RecorderConfigurationError, args,
                    finish=RecorderNode.close)


if __name__ == '__main__':
    sys.exit(main())
