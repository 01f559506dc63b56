# Copyright 2026 The DCT SIL testbench authors
# SPDX-License-Identifier: Apache-2.0
"""QoS profiles of the testbench's topics, all explicit (no ``depth=10`` defaults).

Lockstep topics (``/dct/plant/state``, ``/dct/driver/pedals``, ``/dct/tcu/command``) use
:data:`LOCKSTEP_QOS`: RELIABLE, VOLATILE, KEEP_LAST with :data:`LOCKSTEP_DEPTH` = 1000.

* RELIABLE: the data barrier waits for every answer; a lost sample would stall the loop.
* VOLATILE: a late joiner must not be handed old steps (it would answer stale stamps); the
  plant waits for its peers to match before it publishes the first step (see the plant node).
* KEEP_LAST, not KEEP_ALL: a full KEEP_ALL history makes ``publish()`` block until the reader
  drains it, which deadlocks when writer and reader share one single-threaded executor.
  KEEP_LAST never blocks; it only drops a sample a reader has not taken after ``depth`` newer
  ones. The barrier guarantees at most one sample per topic in flight for the nodes in the loop
  (the plant publishes step k+1 only after both answers to step k), so any depth >= 1 is
  lossless for them; 1000 (10 s of simulated time at a 10 ms period) is the slack for observers
  that are not in the barrier -- the recorder, a plotter -- which may fall behind for a while
  without losing a sample. Memory grows with the samples actually queued, not with the depth.

``/clock`` (:data:`CLOCK_QOS`, for its publisher and for recorders) is the same profile: a
RELIABLE writer also serves the BEST_EFFORT, depth-1 reader that rclpy's ``use_sim_time``
time source creates, while a recorder subscribing RELIABLE sees every tick. A node that needs only
the newest tick (the TCU seats' end of a gap) reads it with :data:`CLOCK_NEWEST_QOS`, that reader.

A recorder (:func:`recorder_qos_for`) reads the lockstep topics and ``/clock`` with the same profile but a
history of :data:`RECORDER_DEPTH` = 5000: it is not in the barrier, so nothing re-sends what it misses, and
a flood on a lockstep topic can hold its process up for longer than 1000 samples take to arrive (15,000
stray states a second fill 1000 in 67 ms). 5000 is as deep as Fast DDS keeps a reader's history with its
default resource limits (``max_samples`` 5000: a reader of depth 100,000 not taken from kept the last
5000 of 50,000 samples, measured); the memory is that of the samples actually queued. What the recorder
still misses, the runner finds (``dct_scenarios.recording.completeness``).

``/diagnostics`` and ``/dct/tcu/status`` (:data:`DIAGNOSTICS_QOS`, :data:`STATUS_QOS`): RELIABLE,
VOLATILE, KEEP_LAST 100 -- low rate, but events come in bursts (a rejected input, a watchdog
trip and a heartbeat in one step) and none should be dropped.
"""

from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy

LOCKSTEP_DEPTH = 1000
RECORDER_DEPTH = 5000
DIAGNOSTICS_DEPTH = 100


def _reliable_volatile(depth):
    return QoSProfile(
        history=HistoryPolicy.KEEP_LAST,
        depth=depth,
        reliability=ReliabilityPolicy.RELIABLE,
        durability=DurabilityPolicy.VOLATILE,
    )


LOCKSTEP_QOS = _reliable_volatile(LOCKSTEP_DEPTH)
CLOCK_QOS = _reliable_volatile(LOCKSTEP_DEPTH)
CLOCK_NEWEST_QOS = QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=1, reliability=ReliabilityPolicy.BEST_EFFORT,
                              durability=DurabilityPolicy.VOLATILE)
DIAGNOSTICS_QOS = _reliable_volatile(DIAGNOSTICS_DEPTH)
STATUS_QOS = _reliable_volatile(DIAGNOSTICS_DEPTH)

PLANT_STATE_QOS = LOCKSTEP_QOS
PEDALS_QOS = LOCKSTEP_QOS
TCU_COMMAND_QOS = LOCKSTEP_QOS


def qos_for(topic):
    """The profile of one of the testbench's topics (see :mod:`dct_msgs_py.topics`)."""
    from . import topics

    table = {
        topics.CLOCK: CLOCK_QOS,
        topics.PLANT_STATE: PLANT_STATE_QOS,
        topics.PEDALS: PEDALS_QOS,
        topics.TCU_COMMAND: TCU_COMMAND_QOS,
        topics.TCU_STATUS: STATUS_QOS,
        topics.DIAGNOSTICS: DIAGNOSTICS_QOS,
        topics.FAULTS: STATUS_QOS,
        topics.FAULT_TCU_STATE: PLANT_STATE_QOS,
        topics.FAULT_TCU_PEDALS: PEDALS_QOS,
        topics.FAULT_TCU_COMMAND: TCU_COMMAND_QOS,
    }
    try:
        return table[topic]
    except KeyError:
        raise KeyError(f'{topic!r} is not a topic of the testbench; known: {sorted(table)}') from None


def recorder_qos_for(topic):
    """The profile a recorder reads ``topic`` with: :func:`qos_for`, with a history of :data:`RECORDER_DEPTH`
    where that is :data:`LOCKSTEP_DEPTH` (the lockstep topics, ``/clock``, the fault layer's lockstep topics)."""
    profile = qos_for(topic)
    if profile.depth != LOCKSTEP_DEPTH:
        return profile
    return QoSProfile(history=profile.history, depth=RECORDER_DEPTH, reliability=profile.reliability,
                      durability=profile.durability)
