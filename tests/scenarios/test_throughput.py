# Copyright 2026 The DCT SIL testbench authors
# SPDX-License-Identifier: Apache-2.0
"""The throughput benchmark's parts: the messaging-limit lockstep is complete, the report says what it measured."""

import json
import subprocess
import sys

import pytest
from mcap.reader import make_reader

from dct_msgs_py import conversions as conv
from dct_msgs_py import topics
from dct_msgs_py.cdr import stamp_ns
from dct_scenarios.bench import throughput


def test_the_messaging_limit_is_a_complete_lockstep_with_the_real_message_sizes(tmp_path):
    out = tmp_path / 'limit.mcap'
    result = throughput.messaging_limit_run(150, out)
    assert result['sim_time_s'] == 1.5 and result['rtf'] > 0
    stamps, sizes = {}, {}
    with open(out, 'rb') as stream:
        for _schema, channel, message in make_reader(stream).iter_messages():
            stamps.setdefault(channel.topic, []).append(stamp_ns(message.data))
            sizes.setdefault(channel.topic, set()).add(len(message.data))
    steps = [k * throughput.CONTROL_PERIOD_NS for k in range(1, 151)]
    for topic in (topics.CLOCK, topics.PLANT_STATE, topics.PEDALS, topics.TCU_COMMAND):
        assert stamps[topic] == steps, topic          # every step, once, in order: the barrier held
    state = throughput._sample_state()
    assert sizes[topics.PLANT_STATE] == {len(conv.STATE_WRITER.encode(10, *conv.plant_state_arrays(state)))}
    assert sizes[topics.TCU_COMMAND] == {len(conv.tcu_command_bytes(conv.TcuCommand(), 10))}
    assert sizes[topics.PEDALS] == {len(conv.pedals_bytes(conv.Pedals(selector='D'), 10))}
    assert result['messages'] == 4 * 150


def test_the_work_budget_run_spends_its_work_in_every_step_and_keeps_the_lockstep(tmp_path):
    out = tmp_path / 'work.mcap'
    result = throughput.messaging_limit_run(50, out, work_us=4000.0)
    assert result['wall_time_s'] >= 50 * 4e-3            # the busy work ran once per step, not once in all
    assert result['rtf'] < 2.5                            # 10 ms steps with 4 ms of work each cannot reach 2.5x
    with open(out, 'rb') as stream:
        commands = [stamp_ns(m.data) for _s, c, m in make_reader(stream).iter_messages() if c.topic == topics.TCU_COMMAND]
    assert commands == [k * throughput.CONTROL_PERIOD_NS for k in range(1, 51)]


def test_a_child_run_reports_its_own_peak_memory(tmp_path):
    done = subprocess.run([sys.executable, '-m', 'dct_scenarios.bench.throughput', '--child', 'limit', '--end-time', '0.2',
                           '--out', str(tmp_path / 'x.mcap')], capture_output=True, text=True, timeout=120)
    assert done.returncode == 0, done.stderr
    result = json.loads(done.stdout.strip().splitlines()[-1])
    assert result['sim_time_s'] == 0.2 and 20.0 < result['peak_rss_mb'] < 4000.0


def test_the_report_states_each_goal_as_met_or_not():
    result = {
        'plant_rtf': 350.0, 'messaging_limit_rtf': 90.0, 'sil_rtf': 27.0, 'sil_to_limit_ratio': 0.3,
        'peak_rss_mb': 180.0, 'scaling': [{'sim_time_s': 450.0, 'wall_s_per_sim_s': 0.036, 'peak_rss_mb': 170.0},
                                          {'sim_time_s': 1800.0, 'wall_s_per_sim_s': 0.037, 'peak_rss_mb': 180.0}],
        'scaling_cost_ratio': 1.03, 'scaling_rss_ratio': 1.06,
        'step_cost_us': {'messaging_limit': 111.1, 'closed_loop': 370.4},
        'work_budget': [{'work_us': 25.0, 'rtf': 70.2, 'ratio_to_limit': 0.78, 'runs': [70.2]},
                        {'work_us': 50.0, 'rtf': 55.0, 'ratio_to_limit': 0.61, 'runs': [55.0]}],
        'runs': {'plant_rtf': [350.0], 'messaging_limit_rtf': [90.0], 'sil_rtf': [27.0],
                 'sil_to_limit_ratio_pairs': [0.3]},
        'cycle': 'wltc_class3b', 'cycle_s': 1800.0, 'control_period_s': 0.01, 'repeats': 1,
        'machine': {'cpus': 2}, 'goals': throughput.GOALS}
    text = '\n'.join(throughput.report_lines(result))
    assert 'plant_rtf               350.0x  (goal >= 300: met)' in text
    assert 'sil_rtf                  27.0x  (goal >= 30: NOT met)' in text
    assert 'sil_to_limit_ratio       0.30   (goal >= 0.55: NOT met)' in text
    assert 'peak_rss_mb               180   (goal < 400: met)' in text
    assert '450 s -> 36.0 ms/s, 170 MB' in text
    assert 'messaging limit 111, closed loop 370' in text
    assert '25 us -> 70.2x, ratio 0.78; 50 us -> 55.0x, ratio 0.61' in text
    assert 'step_breakdown' not in text                  # no breakdown measured: no line for one


def test_the_report_gives_both_breakdowns_and_how_much_slower_the_python_runs_over_dds():
    def breakdown(step, core, shells):
        return {'steps': 100, 'step': step, 'messaging': step - core - shells, 'messaging_dispatch': step - core - shells,
                'messaging_publish': 0.0, 'core': {'plant_advance': core}, 'core_total': core,
                'node_shells': {'dct_plant': shells}, 'node_shells_total': shells, 'node_shells_share': shells / step}

    dds, loopback = breakdown(450.0, 130.0, 150.0), breakdown(236.0, 105.0, 113.0)
    result = {'step_breakdown_us': dds, 'step_breakdown_loopback_us': loopback,
              'work_slowdown_over_dds': throughput._work_us(dds) / throughput._work_us(loopback),
              'plant_rtf': 350.0, 'messaging_limit_rtf': 90.0, 'sil_rtf': 27.0, 'sil_to_limit_ratio': 0.3,
              'loopback_rtf': 45.0, 'loopback_to_sil_ratio': 1.67,
              'peak_rss_mb': 180.0, 'scaling': [], 'scaling_cost_ratio': 1.0, 'scaling_rss_ratio': 1.0,
              'step_cost_us': {'messaging_limit': 111.1, 'closed_loop': 370.4}, 'work_budget': [],
              'runs': {'plant_rtf': [350.0], 'messaging_limit_rtf': [90.0], 'sil_rtf': [27.0],
                       'sil_to_limit_ratio_pairs': [0.3], 'loopback_rtf': [45.0], 'loopback_to_sil_ratio_pairs': [1.67]},
              'cycle': 'wltc_class3b', 'cycle_s': 1800.0, 'control_period_s': 0.01, 'repeats': 1,
              'machine': {'cpus': 2}, 'goals': throughput.GOALS}
    result['shell_budget_us'] = throughput.shell_budget(result)
    lines = throughput.report_lines(result)
    assert any(line.startswith('  step_breakdown_us (instrumented run, 450 us per step)') for line in lines)
    assert lines[-1].startswith('  shell_budget_us: the node shells take 150.0 (113.0 over the loopback)')
    (loopback_line,) = [line for line in lines if 'step_breakdown_loopback_us' in line]
    assert '236 us per step' in loopback_line and 'core 105.0' in loopback_line
    assert '(the same core calls and shells 1.28x as long over DDS)' in loopback_line      # 280 / 218


def test_the_shell_budget_is_what_each_goal_leaves_after_the_messaging_limit_and_the_cores():
    dds = {'step': 450.0, 'node_shells_total': 150.0, 'core': {'plant_advance': 70.0, 'recorder_write': 12.0}}
    loopback = {'step': 236.0, 'node_shells_total': 110.0, 'core': {'plant_advance': 60.0, 'recorder_write': 10.0}}
    result = {'step_breakdown_us': dds, 'step_breakdown_loopback_us': loopback, 'control_period_s': 0.01,
              'step_cost_us': {'messaging_limit': 110.0, 'closed_loop': 400.0},
              'sil_rtf': 25.0, 'loopback_rtf': 45.0, 'work_slowdown_over_dds': 1.2}   # 400 and 222.2 us a step
    budget = throughput.shell_budget(result)
    assert budget['node_shells'] == 150.0 and budget['node_shells_loopback'] == 110.0
    assert budget['cores_without_recorder_loopback'] == 60.0       # the limit's stand-ins record too
    assert budget['share_goal'] == pytest.approx(0.15 * 300.0 / 0.85)     # shells = 15 % of (300 + shells)
    assert budget['limit_ratio_goal'] == pytest.approx(110.0 / 0.55 - 110.0 - 60.0)  # 30 us
    # 55.6 us less Python: the loopback 166.7 us a step, DDS 400 - 1.2 x 55.6 = 333.3, twice that; the shells
    # over DDS then take 150 - 66.7
    assert budget['loopback_ratio_goal'] == pytest.approx(150.0 - 1.2 * (2 * 10_000 / 45.0 - 400.0) / 0.8)
    assert budget['loopback_ratio_goal'] == pytest.approx(83.33, abs=0.01)
    assert 'sil_goal' not in budget                                # no revision measured: no such goal

    result['against'] = {'revision': 'abc', 'sil_rtf': {'revision': 20.0}}          # 500 us a step
    budget = throughput.shell_budget(result)
    assert budget['sil_goal_step'] == pytest.approx(500.0 / 1.55)
    assert budget['sil_goal'] == pytest.approx(500.0 / 1.55 - 110.0 - 60.0)
    line = throughput.shell_budget_line(budget, 'abc')
    assert 'share <= 15 % 52.9, loopback_to_sil >= 2 83.3, sil_to_limit >= 0.55 30.0' in line
    assert 'sil_rtf >= 1.55x abc 152.6 (a 323 us step)' in line
    assert line.endswith("the last two after the messaging limit's 110 us and the cores' 60.0")
