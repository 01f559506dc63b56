# Copyright 2026 The DCT SIL testbench authors
# SPDX-License-Identifier: Apache-2.0
"""The in-process runner: closed loop with a stand-in TCU, complete and deterministic recordings."""

import time

import pytest

from rclpy.node import Node

from dct_msgs_py import conversions as conv
from dct_msgs_py import qos, topics
from dct_scenarios.loop import runner
from dct_scenarios.recording.recorder_node import ALL_TOPICS
from dct_scenarios.loop.runner import RunError, TcuUnavailableError, run_scenario
from dct_scenarios.scenario.loader import list_scenarios

from .recordings import by_topic_bytes, read_with_rosbags
from .standin_tcu import StandInTcu, command_for

PERIOD = 10_000_000
LOCKSTEP = (topics.CLOCK, topics.PLANT_STATE, topics.PEDALS, topics.TCU_COMMAND)


class WitnessTcu(StandInTcu):
    """The stand-in TCU that also keeps, from raw subscriptions of its own, every message on every topic."""

    seen = {}

    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        WitnessTcu.seen = {topic: [] for topic in ALL_TOPICS}
        for topic in ALL_TOPICS:
            self.create_subscription(topics.message_type(topic), topic, WitnessTcu.seen[topic].append,
                                     qos.qos_for(topic), raw=True)


def test_closed_loop_records_every_message_as_published(ros_context, short_drive, tmp_path):
    out = tmp_path / 'run.mcap'
    summary = run_scenario(short_drive, out, tcu_factory=WitnessTcu, context=ros_context)
    steps = summary.steps
    assert steps == 80 and summary.sim_time_s == pytest.approx(0.8) and not summary.interrupted
    assert summary.real_time_factor > 1.0 and summary.wall_time_s > 0
    assert summary.distance_m > 0.0 and summary.max_speed_mps > 0.0 and summary.final_gear == 1
    assert summary.tcu.endswith('WitnessTcu') and summary.tcu_profile == 'optimal'
    assert list(summary.messages) == list(ALL_TOPICS)                # contract order, every topic
    for topic in LOCKSTEP:
        assert summary.messages[topic] == steps, topic
    assert summary.messages[topics.TCU_STATUS] >= 1 and summary.messages[topics.DIAGNOSTICS] >= 2
    recorded = by_topic_bytes(out)
    for topic in ALL_TOPICS:                                           # nothing lost, identical bytes
        assert recorded[topic] == [bytes(b) for b in WitnessTcu.seen[topic]], topic
    messages, _connections = read_with_rosbags(out)
    stamps = {topic: [conv.stamp_to_ns(m.header.stamp) if topic != topics.CLOCK else conv.stamp_to_ns(m.clock)
                      for _l, _r, m in messages[topic]] for topic in LOCKSTEP}
    for topic in LOCKSTEP:
        assert stamps[topic] == [k * PERIOD for k in range(1, steps + 1)], topic
    speeds = [m.velocity[list(m.name).index('vehicle')] for _l, _r, m in messages[topics.PLANT_STATE]]
    assert max(speeds) == pytest.approx(summary.max_speed_mps)
    assert any('end time' in s.message for _l, _r, m in messages[topics.DIAGNOSTICS] for s in m.status)


def test_same_scenario_twice_records_identical_bytes(ros_context, short_drive, tmp_path):
    first = run_scenario(short_drive, tmp_path / 'a.mcap', tcu_factory=StandInTcu, context=ros_context)
    second = run_scenario(short_drive, tmp_path / 'b.mcap', tcu_factory=StandInTcu, context=ros_context)
    a, b = by_topic_bytes(tmp_path / 'a.mcap'), by_topic_bytes(tmp_path / 'b.mcap')
    for topic in (*LOCKSTEP, topics.TCU_STATUS, topics.DIAGNOSTICS):
        assert a[topic] == b[topic], topic
    assert (first.distance_m, first.max_speed_mps, first.steps) == (second.distance_m, second.max_speed_mps,
                                                                    second.steps)


@pytest.mark.parametrize('name', list_scenarios())
def test_every_shipped_scenario_starts_closed_loop(ros_context, name):
    # The stand-in is not a TCU: this checks the wiring and the initial conditions (the plant accepts
    # them, e.g. 3rd locked at 45 km/h), for one simulated second.
    summary = run_scenario(name, None, tcu_factory=StandInTcu, context=ros_context,
                           plant_overrides={'end_time_s': 0.3})
    assert summary.steps == 30 and summary.messages == {}
    if name in ('paper_downshift_32_brake', 'paper_downshift_32_tipin'):
        assert summary.max_speed_mps > 10.0


def test_profile_and_mode_reach_the_tcu_node(ros_context, short_drive):
    created = []

    def factory(**kwargs):
        node = StandInTcu(**kwargs)
        created.append((node.get_parameter('profile').value, node.get_parameter('mode').value))
        return node

    summary = run_scenario(short_drive, None, tcu_factory=factory, profile='high', mode='sport', context=ros_context,
                           plant_overrides={'end_time_s': 0.05})
    assert created == [('high', 'sport')] and (summary.tcu_profile, summary.tcu_mode) == ('high', 'sport')


def test_missing_tcu_node_is_reported_not_faked(monkeypatch, short_drive):
    monkeypatch.setattr(runner, 'DEFAULT_TCU', 'dct_tcu.no_such_module:TcuNode')
    with pytest.raises(TcuUnavailableError, match=r'no TCU node: .*cannot import dct_tcu\.no_such_module.*none is '
                                                  r'faked.*--tcu MODULE:CLASS'):
        run_scenario(short_drive, None)
    with pytest.raises(TcuUnavailableError, match="has no 'Missing'"):
        runner.load_factory('dct_scenarios.loop.runner:Missing')
    with pytest.raises(TcuUnavailableError, match='expected MODULE:NAME'):
        runner.load_factory('just_a_module')


def test_extra_tcu_parameters_reach_the_tcu_node_and_undeclared_ones_are_refused(ros_context, short_drive):
    created = []

    def factory(**kwargs):
        node = StandInTcu(**kwargs)
        created.append(node.get_parameter('mode').value)
        return node

    run_scenario(short_drive, None, tcu_factory=factory, tcu_parameters={'mode': 'sport'}, context=ros_context,
                 plant_overrides={'end_time_s': 0.05})
    assert created == ['sport']
    with pytest.raises(RunError, match=r"declares no parameter 'calibration_file': cannot apply calibration_file "
                                       r"'x\.yaml'"):
        run_scenario(short_drive, None, tcu_factory=StandInTcu, tcu_parameters={'calibration_file': 'x.yaml'},
                     context=ros_context, plant_overrides={'end_time_s': 0.05})


class TcuWithoutParameters(Node):
    def __init__(self, **kwargs):
        super().__init__('bare_tcu', **kwargs)


class SilentTcu(StandInTcu):
    def _on_state(self, data):
        pass


def test_a_tcu_without_the_profile_parameter_is_refused(ros_context, short_drive):
    with pytest.raises(RunError, match=r"declares no parameter 'profile' or 'mode': cannot apply profile 'optimal'"):
        run_scenario(short_drive, None, tcu_factory=TcuWithoutParameters, context=ros_context)


def test_a_stalled_lockstep_is_reported(ros_context, short_drive, tmp_path):
    out = tmp_path / 'stalled.mcap'
    with pytest.raises(RunError, match=r'lockstep stalled at t = 0\.010 s .*no command from the TCU node'):
        run_scenario(short_drive, out, tcu_factory=SilentTcu, context=ros_context, stall_timeout_s=0.5)
    # A failed run never takes the target's place: what it recorded is finished cleanly as stalled.mcap.partial
    # (an MCAP file; rosbags goes by the extension, so it is read here with the mcap reader).
    from mcap.reader import make_reader

    assert not out.exists()
    with open(out.with_name(out.name + '.partial'), 'rb') as stream:
        reader = make_reader(stream, validate_crcs=True)
        assert reader.get_summary() is not None
        counts = {}
        for _schema, channel, _message in reader.iter_messages():
            counts[channel.topic] = counts.get(channel.topic, 0) + 1
    assert counts.get(topics.PLANT_STATE, 0) >= 1 and counts.get(topics.TCU_COMMAND, 0) == 0


@pytest.mark.parametrize('topic, stamp_s', [(topics.PLANT_STATE, 0.30), (topics.TCU_COMMAND, 0.55)])
def test_a_message_the_recorder_loses_fails_the_run_and_marks_the_recording(ros_context, short_drive, tmp_path,
                                                                          topic, stamp_s):
    """What a flood can do to a recorder that falls behind: DDS drops one of the loop's own messages from
    its reader's history. The lockstep goes on; the run must not end as if the recording were whole."""
    import warnings

    from dct_msgs_py import cdr
    from dct_scenarios.recording.reader import DamagedRecordingWarning, read_recording

    lost_ns = round(stamp_s * 1e9)

    def drop_one(nodes):
        for subscription in nodes['recorder'].subscriptions:
            if subscription.topic_name == topic:
                record = subscription.callback
                subscription.callback = lambda data: None if cdr.stamp_ns(data) == lost_ns else record(data)

    out = tmp_path / 'lossy.mcap'
    out.write_bytes(b'an earlier recording')
    with pytest.raises(RunError, match=rf'recorder lost messages the loop used: {topic} 1 \(t = {stamp_s:.3f} s\).*'
                                       r'kept as .*lossy\.mcap\.partial \(marked incomplete\)'):
        run_scenario(short_drive, out, tcu_factory=StandInTcu, context=ros_context, observe=drop_one)
    assert out.read_bytes() == b'an earlier recording'              # the target untouched
    partial = out.with_name(out.name + '.partial')
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter('always')
        recording = read_recording(partial)
    assert not recording.integrity.ok and any(issubclass(w.category, DamagedRecordingWarning) for w in caught)
    assert recording.integrity.sim_time_ranges == [[stamp_s, stamp_s]]
    assert f'recorder lost messages the run used ({topic} 1)' in recording.integrity.summary()
    assert recording.integrity.as_dict()['ok'] is False


@pytest.mark.parametrize('how', ['SIGINT', 'KeyboardInterrupt'])
def test_ctrl_c_ends_the_run_with_a_finished_recording(ros_context, write_scenario, tmp_path, how):
    import os
    import signal

    from .conftest import SHORT_DRIVE

    def progress(sim_s, _end_s, _wall_s):
        if how == 'SIGINT':
            os.kill(os.getpid(), signal.SIGINT)      # Ctrl-C, at the first progress report
        else:
            raise KeyboardInterrupt

    long_drive = write_scenario(SHORT_DRIVE.replace('end_time_s: 0.8', 'end_time_s: 600.0'), 'long_drive')
    out = tmp_path / 'interrupted.mcap'
    summary = run_scenario(long_drive, out, tcu_factory=StandInTcu, context=ros_context, progress=progress)
    assert summary.interrupted and 0 < summary.steps < 60000
    assert not out.exists() and summary.output == out.with_name(out.name + '.partial')   # finished beside it
    renamed = out.with_name('renamed.mcap')                                             # rosbags: by extension
    summary.output.rename(renamed)
    messages, _connections = read_with_rosbags(renamed)
    assert len(messages[topics.PLANT_STATE]) == summary.messages[topics.PLANT_STATE] >= 1
    assert signal.getsignal(signal.SIGINT) is signal.default_int_handler    # the handler is given back


def test_drive_gear_of_a_state():
    from types import SimpleNamespace

    def state(c1, c2, t1=0.0, t2=0.0):
        return SimpleNamespace(clutch1_state=c1, clutch2_state=c2, odd_gear_engaged=3, even_gear_engaged=4,
                               clutch1_torque_nm=t1, clutch2_torque_nm=t2)

    assert runner.drive_gear(state(2, 0)) == 3 and runner.drive_gear(state(0, 2)) == 4
    assert runner.drive_gear(state(1, 1, 10.0, 50.0)) == 4 and runner.drive_gear(state(0, 1)) == 4
    assert runner.drive_gear(state(0, 0)) == 0


@pytest.mark.parametrize('tcu', ['stand-in', 'dct_tcu'])
def test_the_same_nodes_as_separate_processes_record_the_same_bytes(tcu, short_drive, tmp_path, ros_context,
                                                                    ros_multiprocess_env):
    # As `ros2 run` would start them (LOCALHOST discovery, the run's domain): recorder, scenario node,
    # the TCU (the stand-in, or the real dct_tcu node), then the plant, which waits for the three state
    # subscribers.
    import subprocess
    import sys
    import sysconfig
    from pathlib import Path

    import harness
    from dct_tcu.tcu_node import TcuNode

    from .conftest import STANDIN_TCU_FILE

    factory = StandInTcu if tcu == 'stand-in' else TcuNode
    run_scenario(short_drive, tmp_path / 'inprocess.mcap', tcu_factory=factory, context=ros_context)
    bin_dir = Path(sysconfig.get_path('scripts'))
    out = tmp_path / 'processes.mcap'
    scenario = runner.load_scenario(short_drive)
    plant_args = [f'{k}:={v}' for k, v in scenario.plant_parameters().items()] + ['wait_for_subscribers:=3']
    tcu_args = [a for k, v in scenario.tcu_parameters().items() for a in ('-p', f'{k}:={v}')]
    commands = {
        'recorder': [str(bin_dir / 'recorder_node'), '--ros-args', '-p', f'output:={out}'],
        'scenario': [str(bin_dir / 'scenario_node'), '--ros-args', '-p', f'scenario:={short_drive}'],
        'tcu': ([sys.executable, str(STANDIN_TCU_FILE)] if tcu == 'stand-in'
                else [str(bin_dir / 'tcu_node'), '--ros-args', *tcu_args]),
        'plant': [str(bin_dir / 'plant_node'), '--ros-args', *[a for p in plant_args for a in ('-p', p)]],
    }
    processes = {}
    try:
        for name, command in commands.items():
            processes[name] = subprocess.Popen(command, env=ros_multiprocess_env, stdout=subprocess.PIPE,
                                               stderr=subprocess.STDOUT, text=True)
        assert processes['plant'].wait(timeout=60) == 0, processes['plant'].stdout.read()
        assert processes['scenario'].wait(timeout=30) == 0, processes['scenario'].stdout.read()
        time.sleep(2.0)              # the last answers reach the recorder, with margin on a loaded machine
        for name in ('tcu', 'recorder'):
            assert harness.stop_process(processes[name], timeout=20) == 0, processes[name].stdout.read()
    finally:
        for process in processes.values():
            if process.poll() is None:
                process.kill()
                process.wait()
    inprocess, separate = by_topic_bytes(tmp_path / 'inprocess.mcap'), by_topic_bytes(out)
    for topic in (topics.PLANT_STATE, topics.PEDALS, topics.TCU_COMMAND):
        assert separate[topic] == inprocess[topic], topic
    assert len(separate[topics.PLANT_STATE]) == 80
    # /clock: the plant waits for state subscribers only, so a recorder whose /clock reader matched
    # late could miss the first ticks; what it has is the in-process sequence's tail.
    assert separate[topics.CLOCK] == inprocess[topics.CLOCK][len(inprocess[topics.CLOCK]) - len(separate[topics.CLOCK]):]


def test_a_log_level_for_the_run_does_not_outlive_it(short_drive):
    import rclpy.logging

    before = rclpy.logging.get_logger_level('')
    run_scenario(short_drive, None, tcu_factory=StandInTcu, log_level='error', plant_overrides={'end_time_s': 0.05})
    assert rclpy.logging.get_logger_level('') == before


def test_a_quiet_loop_stalls_after_the_timeout_a_flooded_one_after_six_times_as_long():
    """A dead peer leaves the loop quiet; a flood keeps the nodes refusing strays while their readers drop
    the loop's own messages with them, and the loop goes on when it stops (the plant re-sends)."""
    from dct_scenarios.loop.runner import FLOODED_STALL_FACTOR, StallWatch

    quiet = StallWatch(10.0, now=0.0, steps=5, refused=0)
    assert quiet.update(9.9, 5, 0) is None
    assert quiet.update(10.1, 5, 0) == 0                              # no step, nothing refused: stalled
    steady = StallWatch(10.0, now=0.0, steps=5, refused=0)
    for second in range(1, 100):
        assert steady.update(float(second), 5 + second, 0) is None    # stepping: never a stall
    flooded = StallWatch(10.0, now=0.0, steps=5, refused=0)
    refused = 0
    for tenth in range(1, 10 * 10 * FLOODED_STALL_FACTOR):
        refused += 2000
        assert flooded.update(tenth / 10, 5, refused) is None        # strays refused: not yet
    assert flooded.update(10.0 * FLOODED_STALL_FACTOR + 0.1, 5, refused + 2000) == refused + 2000
    after = StallWatch(10.0, now=0.0, steps=5, refused=0)
    assert after.update(8.0, 5, 500) is None                          # a flood, then quiet ...
    assert after.update(17.9, 5, 500) is None
    assert after.update(18.1, 5, 500) == 500                          # ... 10 s after its last stray
    assert after.stalled_for(18.1) == 18.1


class FloodedTcu(StandInTcu):
    """Lost on a flooded bus: for 2 s (wall) from the first state it sees it takes no state, and until its
    first answer the bus carries strays -- a command stamped 0 every 20 ms, which the plant refuses. Then it
    answers as ever (the plant re-sends its unanswered state once a second)."""

    SILENT_S = 2.0

    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        self._until = None
        self._stray = conv.tcu_command_bytes(command_for(0.0), 0)
        self.create_timer(0.02, self._flood)

    def _flood(self):
        if self.answered == 0:
            self.command_pub.publish(self._stray)

    def _on_state(self, data):
        if self._until is None:
            self._until = time.monotonic() + self.SILENT_S
        if time.monotonic() >= self._until:
            super()._on_state(data)


def test_a_flooded_lockstep_goes_on_when_the_flood_stops(ros_context, short_drive, tmp_path):
    """With a stall timeout of 1 s, 2-3 s without a step is a stall only when the loop is quiet: here its
    nodes refuse strays all along, the plant re-sends its unanswered state, and the run ends as ever."""
    summary = run_scenario(short_drive, tmp_path / 'flooded.mcap', tcu_factory=FloodedTcu, context=ros_context,
                           stall_timeout_s=1.0)
    assert summary.sim_time_s == pytest.approx(0.8) and summary.wall_time_s > FloodedTcu.SILENT_S
