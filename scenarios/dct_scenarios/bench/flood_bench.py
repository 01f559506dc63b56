# Copyright 2026 The DCT SIL testbench authors
# SPDX-License-Identifier: Apache-2.0
"""The cost of a flood on a closed-loop run, and the proof that it changed nothing the run did.

    python -m dct_scenarios.bench.flood_bench [--scenario wltc_class3b] [--end-time 300]
        [--rate 20000] [--duration 10] [--repeats 1] [--topics T1,T2,...]

Runs the scenario (end time capped at ``--end-time``) closed loop with its recording, without and with
a flood (:mod:`.flood`, a process of its own, ``--rate`` malformed or mis-stamped messages per second on
each of ``/dct/plant/state``, ``/dct/driver/pedals`` and ``/dct/tcu/command`` -- or only on the
``--topics`` given -- for ``--duration`` s of wall time from the loop's first ``/clock``), alternating
``--repeats`` times, and prints:

* the wall time of each run, the medians side by side and their ratio (the flood's cost);
* the flood rate held per topic and the messages sent, by kind;
* the refusals the plant and the TCU counted, per input and reason (their last ``/diagnostics``
  heartbeat in the recording);
* whether the run's own state, pedals and command messages (:func:`.flood.own_messages`) are byte for
  byte those of the run without the flood, and whether /clock is.

Exit 0 when every flooded run is identical, 1 otherwise. The machine's load changes the figures: say so
when you quote them.
"""

from __future__ import annotations

import argparse
import contextlib
import json
import math
import os
import select
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from dct_msgs_py import conversions as conv
from dct_msgs_py import rows, topics

from ..loop.runner import RunError
from .flood import FLOOD_NODE, FLOOD_PEER_NODE, FLOOD_TOPICS, READY_LINE, VIA_PUBLISH, VIAS, own_messages
from .rtps_injection import DATAGRAM_BYTES

READY_TIMEOUT_S = 60.0

LOCKSTEP_COMPARED = (topics.CLOCK, *FLOOD_TOPICS)


def recorded(path) -> dict:
    """{topic: [message bytes in file order]} of a recording (CRC-checked read)."""
    from mcap.reader import make_reader

    out = {}
    with open(path, 'rb') as stream:
        for _schema, channel, message in make_reader(stream, validate_crcs=True).iter_messages(log_time_order=False):
            out.setdefault(channel.topic, []).append(message.data)
    return out


def own_lockstep(path) -> dict:
    """{topic: the run's own messages} of the lockstep topics. ``/clock`` has no flood: all of it, each tick
    once -- a state the plant sent again (an answer lost to the flood) comes with its ``/clock`` again, the
    same bytes, as the state and its answers do (:func:`.flood.own_messages` keeps the first per stamp)."""
    messages = recorded(path)
    out = {topics.CLOCK: list(dict.fromkeys(messages.get(topics.CLOCK, [])))}
    for topic in FLOOD_TOPICS:
        out[topic] = own_messages(messages.get(topic, []))
    return out, {topic: len(data) for topic, data in messages.items()}


def refusal_counts(path) -> dict:
    """{'dct_plant' / 'dct_tcu': {key: count}} of the refused_* keys in each node's last heartbeat."""
    messages = recorded(path).get(topics.DIAGNOSTICS, [])
    last = {}
    for data in messages:
        array = conv.deserialize(data, 'diagnostic_msgs/msg/DiagnosticArray')
        for status in array.status:
            if status.name in (rows.DIAG_PLANT, rows.DIAG_TCU):
                last[status.name] = {k: int(v) for k, v in conv.status_values(status).items()
                                     if k.startswith('refused_') and v != '0'}
    return last


def start_flood(rate: float, duration_s: float, end_time_s: float, env=None, flood_topics=FLOOD_TOPICS,
                via=VIA_PUBLISH, context=None):
    """``(process, probe node or None)``: the flood process, returned once it listens for the loop's /clock
    (a loop started before that could end before the process has even imported rclpy).

    With ``context`` (the loop's, initialised), also once the two processes have discovered each other, both
    ways -- discovery takes a while and is not symmetric (a second or more on a loaded machine): a probe node
    of ``context`` must show in the flood's graph, and the flood's node and its reader of the state in the
    context's. The plant then waits for that reader to match before its first step, and the flood starts
    when the loop's /clock publisher has matched it. The probe node is returned with the process, to be
    destroyed only once the run has ended: destroying the context's only node before the run's nodes
    existed made the flood's process lose the loop's participant from its graph (4 of 5 runs of
    :func:`run_once` on paper_wot: "no /clock", the flood's graph showing only its own nodes all along)."""
    probe = None
    command = [sys.executable, '-m', 'dct_scenarios.bench.flood', '--rate', repr(rate), '--duration',
               repr(duration_s), '--end-time', repr(end_time_s), '--topics', ','.join(flood_topics), '--via', via]
    if context is not None:
        import rclpy

        probe = rclpy.create_node(FLOOD_PEER_NODE, context=context, start_parameter_services=False,
                                  enable_rosout=False)
        command += ['--peer', FLOOD_PEER_NODE]
    try:
        process = subprocess.Popen(command, env=env, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
        deadline = time.monotonic() + READY_TIMEOUT_S
        while time.monotonic() < deadline:
            if not select.select([process.stdout], [], [], 0.5)[0]:
                continue
            line = process.stdout.readline()
            if not line or line.strip() == READY_LINE:
                break                             # ready, or the process ended (its result says why)
        while probe is not None and time.monotonic() < deadline and process.poll() is None:
            # the flood's node, and its reader of the state, which the plant will then wait for
            if FLOOD_NODE in {name for name, _ns in probe.get_node_names_and_namespaces()} and \
                    probe.count_subscribers(topics.PLANT_STATE) >= 1:
                break
            time.sleep(0.02)
    except BaseException:
        if probe is not None:
            probe.destroy_node()
        raise
    return process, probe


def udp_receive_buffer_errors():
    """The machine's count of UDP datagrams dropped for a full socket receive buffer (Linux
    ``/proc/net/snmp``, ``Udp: RcvbufErrors``), or None where it cannot be read."""
    try:
        lines = [line.split() for line in Path('/proc/net/snmp').read_text().splitlines() if line.startswith('Udp:')]
        return int(lines[1][lines[0].index('RcvbufErrors')])
    except (OSError, IndexError, ValueError):
        return None


def flood_result(process, timeout_s: float = 60.0) -> dict:
    try:
        out, err = process.communicate(timeout=timeout_s)
    except subprocess.TimeoutExpired:
        process.kill()
        out, err = process.communicate()
    lines = [line for line in out.splitlines() if line.startswith('{')]
    if not lines:
        return {'error': f'flood process exit {process.returncode}: {err.strip()[-500:]}', 'sent_per_topic': 0}
    return json.loads(lines[-1])


def run_once(scenario: str, end_time_s: float, output: Path, context_factory, flood=None):
    """One recorded run; ``flood`` (rate, duration, env[, topics[, via]]): with a flood process. (wall s, flood
    figures)."""
    from ..loop.runner import run_scenario

    context = context_factory()
    if flood:
        rate, duration_s, env, *chosen = flood
        process, probe = start_flood(rate, duration_s, end_time_s, env, *chosen, context=context)
    else:
        process, probe = None, None
    try:
        started = time.monotonic()
        summary = run_scenario(scenario, output, context=context, plant_overrides={'end_time_s': end_time_s},
                               log_level=None)
        wall = time.monotonic() - started
    finally:
        if probe is not None:
            probe.destroy_node()
        context.try_shutdown()
        if process is not None and process.poll() is None:
            result = flood_result(process)
        else:
            result = flood_result(process) if process is not None else None
    return summary, wall, result


def localhost_context():
    import rclpy
    from rclpy.context import Context

    context = Context()
    rclpy.init(context=context)
    return context


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(prog='python -m dct_scenarios.bench.flood_bench',
                                     description=__doc__.split('\n\n')[0])
    parser.add_argument('--scenario', default='wltc_class3b')
    parser.add_argument('--end-time', type=float, default=300.0, help='simulated seconds of the run (cap)')
    parser.add_argument('--rate', type=float, default=20000.0, help='flood messages per second per topic')
    parser.add_argument('--duration', type=float, default=10.0, help='wall seconds of flood')
    parser.add_argument('--repeats', type=int, default=1)
    parser.add_argument('--topics', default=','.join(FLOOD_TOPICS),
                        help='comma-separated topics to flood (default: all three)')
    parser.add_argument('--keep', type=Path, metavar='DIR',
                        help='keep the recordings (quiet_N.mcap, flood_N.mcap) in DIR, a new or empty folder; '
                             'by default they go to a temporary folder removed at the end')
    parser.add_argument('--via', choices=VIAS, default=VIA_PUBLISH,
                        help="the flood sends through rclpy's publish() (default) or as RTPS datagrams, many "
                             'messages to one (rtps: for rates publish() cannot reach on this machine)')
    args = parser.parse_args(argv)
    flood_topics = tuple(t for t in args.topics.split(',') if t)
    if not flood_topics or any(t not in FLOOD_TOPICS for t in flood_topics):
        print(f'{parser.prog}: --topics: {args.topics[:200]!r}: each must be one of {", ".join(FLOOD_TOPICS)}',
              file=sys.stderr)
        return 2
    for name, value in (('--end-time', args.end_time), ('--rate', args.rate), ('--duration', args.duration)):
        if not (math.isfinite(value) and value > 0):
            print(f'{parser.prog}: {name}: {value!r} is not a positive number', file=sys.stderr)
            return 2
    if args.repeats < 1:
        print(f'{parser.prog}: --repeats: {args.repeats!r} is not a positive whole number', file=sys.stderr)
        return 2
    if args.keep is not None:
        try:
            args.keep.mkdir(parents=True, exist_ok=True)
            crowded = any(args.keep.iterdir())
        except OSError as error:
            print(f'{parser.prog}: --keep: {str(args.keep)[:200]!r}: {error.strerror or error}', file=sys.stderr)
            return 2
        if crowded:
            print(f'{parser.prog}: --keep: {str(args.keep)[:200]!r} is not empty', file=sys.stderr)
            return 2
    os.environ['ROS_AUTOMATIC_DISCOVERY_RANGE'] = 'LOCALHOST'      # the flood is another process
    env = dict(os.environ)
    walls = {'quiet': [], 'flood': []}
    identical = True
    with contextlib.nullcontext(args.keep) if args.keep is not None else \
            tempfile.TemporaryDirectory(prefix='dct_flood_bench_') as folder:
        for repeat in range(args.repeats):
            quiet_path = Path(folder) / f'quiet_{repeat}.mcap'
            summary, wall, _none = run_once(args.scenario, args.end_time, quiet_path, localhost_context)
            walls['quiet'].append(wall)
            print(f'run {repeat + 1} without flood: {summary.steps} steps in {wall:.2f} s '
                  f'({summary.real_time_factor:.1f}x real time)', flush=True)
            flood_path = Path(folder) / f'flood_{repeat}.mcap'
            dropped_before = udp_receive_buffer_errors()
            try:
                summary, wall, result = run_once(args.scenario, args.end_time, flood_path, localhost_context,
                                                 (args.rate, args.duration, env, flood_topics, args.via))
            except RunError as error:            # e.g. the recorder lost one of the loop's own messages
                print(f'run {repeat + 1} with flood:    FAILED: {error}', flush=True)
                identical = False
                continue
            dropped_after = udp_receive_buffer_errors()
            walls['flood'].append(wall)
            print(f'run {repeat + 1} with flood:    {summary.steps} steps in {wall:.2f} s '
                  f'({summary.real_time_factor:.1f}x real time)', flush=True)
            if 'error' in result:
                print(f'  flood: {result["error"]}')
                identical = False
                continue
            print(f'  flood held {result["rate_per_topic_held"]:.0f} msg/s per topic (target {args.rate:.0f}) '
                  f'for {result["wall_s"]:.2f} s: {result["sent_per_topic"]} per topic, '
                  f'{len(flood_topics) * result["sent_per_topic"]} in all, via {result["via"]}, '
                  f'{result["cpu_us_per_message"]:.1f} us of the sender\'s CPU each; '
                  f'kinds {result["kinds"][flood_topics[0]]}')
            if wall < result['wall_s']:
                print(f'  note: the run ended before the flood did ({wall:.2f} s < {result["wall_s"]:.2f} s): '
                      'give a longer --end-time for a flood over the whole run')
            quiet, _counts = own_lockstep(quiet_path)
            flooded, counts = own_lockstep(flood_path)
            same = {topic: quiet[topic] == flooded[topic] for topic in LOCKSTEP_COMPARED}
            identical = identical and all(same.values())
            print('  recorded per topic: ' + ', '.join(f'{t} {n}' for t, n in sorted(counts.items())))
            print('  flood messages the recorder took, per second of flood: ' + ', '.join(
                f'{t} {(counts[t] - len(flooded[t])) / result["wall_s"]:.0f}' for t in flood_topics))
            if dropped_before is not None and dropped_after is not None:
                print(f'  UDP datagrams the kernel dropped for full receive buffers during the run: '
                      f'{dropped_after - dropped_before} (each up to {DATAGRAM_BYTES} bytes of flood via rtps)')
            print('  own messages identical to the run without flood: '
                  + ', '.join(f'{t} {"yes" if ok else "NO"} ({len(flooded[t])})' for t, ok in same.items()))
            for node, values in refusal_counts(flood_path).items():
                print(f'  {node} refused: ' + (', '.join(f'{k} {v}' for k, v in values.items()) or 'none'))
    if walls['flood']:
        quiet_median, flood_median = statistics.median(walls['quiet']), statistics.median(walls['flood'])
        print(f'wall time, median of {len(walls["flood"])}: without flood {quiet_median:.2f} s, with flood '
              f'{flood_median:.2f} s, ratio {flood_median / quiet_median:.2f}')
    print('every flooded run identical: ' + ('yes' if identical else 'NO'))
    return 0 if identical else 1


if __name__ == '__main__':
    sys.exit(main())
