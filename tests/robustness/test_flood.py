# Copyright 2026 The DCT SIL testbench authors
# SPDX-License-Identifier: Apache-2.0
"""A live flood during a real closed-loop run: malformed and mis-stamped messages on every lockstep input
(state, pedals, command) from another process, at 20,000 a second per topic, while a shipped scenario runs
with its recording. The lockstep must not stall, and the run's own state, pedals and command messages --
told apart from the flood's in the recording by their empty frame id (:func:`own_messages`) -- and its
/clock ticks must be byte for byte those of the same run without the flood. A message the flood made a
node lose (a reader's history overrun) is recovered by the plant sending that state and its /clock again,
answered alike: the same bytes once more, compared once (:func:`flood_bench.own_lockstep`).

Default run: a 1.5 s flood; ``slow`` tier: 10 s. The flood's cost on the wall time is not asserted here (a
benchmark measures it: ``python -m dct_scenarios.bench.flood_bench``).
"""

import pytest

import harness
from dct_msgs_py import topics
from dct_scenarios.bench import flood_bench
from dct_scenarios.bench.flood import FLOOD_TOPICS, KINDS, VIA_PUBLISH, VIA_RTPS

RATE = 20_000.0


def _run(tmp_path, scenario, name, end_time_s, flood=None):
    output = tmp_path / f'{name}.mcap'
    summary, _wall, result = flood_bench.run_once(scenario, end_time_s, output, harness.init_localhost_context, flood)
    return summary, output, result


# Who refuses a flooded input: the nodes that read it, by the prefix of their refusal counts.
REFUSERS = {topics.PLANT_STATE: [('dct_tcu', 'refused_state_')],
            topics.PEDALS: [('dct_plant', 'refused_pedals_'), ('dct_tcu', 'refused_pedals_')],
            topics.TCU_COMMAND: [('dct_plant', 'refused_command_')]}


def _check(tmp_path, scenario, end_time_s, duration_s, flood_topics=FLOOD_TOPICS, rate=RATE, via=VIA_PUBLISH):
    quiet_summary, quiet_path, _ = _run(tmp_path, scenario, 'quiet', end_time_s)
    summary, flood_path, result = _run(tmp_path, scenario, 'flood', end_time_s,
                                       (rate, duration_s, harness.multiprocess_env(), flood_topics, via))
    assert 'error' not in result, result
    # The lockstep went on to the end time, not stalled.
    assert summary.steps == quiet_summary.steps == round(end_time_s * 100) and not summary.interrupted
    quiet, _counts = flood_bench.own_lockstep(quiet_path)
    flooded, counts = flood_bench.own_lockstep(flood_path)
    for topic in (topics.CLOCK, *FLOOD_TOPICS):
        assert len(flooded[topic]) == len(quiet[topic]) == summary.steps, topic
        assert flooded[topic] == quiet[topic], f'{topic}: the run changed under the flood'
    # The flood really ran during the run, of every kind, and the nodes refused its messages.
    assert result['sent_per_topic'] >= len(KINDS)
    assert all(count > 0 for kinds in result['kinds'].values() for count in kinds.values())
    assert all(counts[topic] > len(quiet[topic]) for topic in flood_topics)
    refused = flood_bench.refusal_counts(flood_path)
    for node, prefix in (pair for topic in flood_topics for pair in REFUSERS[topic]):
        assert sum(n for key, n in refused[node].items() if key.startswith(prefix)) > 0, (node, prefix, refused)
    return summary, result


def test_a_short_flood_neither_stalls_nor_changes_the_run(tmp_path):
    _check(tmp_path, 'paper_wot', end_time_s=20.0, duration_s=1.5)


def test_a_short_flood_sent_as_rtps_datagrams_neither_stalls_nor_changes_the_run(tmp_path):
    """The flood's cheaper way of sending (many messages to a datagram), at a rate well under what the
    loop's process can take on a 2-core machine (about 7,000 a second per topic, all three at once)."""
    _summary, result = _check(tmp_path, 'paper_wot', end_time_s=20.0, duration_s=1.5, rate=3000.0, via=VIA_RTPS)
    assert result['via'] == VIA_RTPS


@pytest.mark.slow
def test_a_ten_second_flood_neither_stalls_nor_changes_the_run(tmp_path):
    summary, result = _check(tmp_path, 'wltc_class3b', end_time_s=600.0, duration_s=10.0)
    # The whole flood fell inside the run (it starts with the run's first /clock).
    assert result['wall_s'] >= 10.0 and summary.wall_time_s >= result['wall_s']


@pytest.mark.slow
def test_a_ten_second_flood_on_the_state_alone_loses_nothing(tmp_path):
    """The state alone, 14,000-17,600 stray messages a second on this machine: once, before the recorder read
    the lockstep topics with a deeper history, its reader was overrun and the recording lost one of the
    loop's states (the run fails on that now: the step ledger, recording.completeness)."""
    summary, result = _check(tmp_path, 'wltc_class3b', end_time_s=300.0, duration_s=10.0,
                             flood_topics=(topics.PLANT_STATE,))
    assert set(result['kinds']) == {topics.PLANT_STATE} and summary.wall_time_s >= result['wall_s']


def test_bad_bench_arguments_are_exit_2_naming_the_option(tmp_path, capsys):
    crowded = tmp_path / 'crowded'
    crowded.mkdir()
    (crowded / 'quiet_0.mcap').write_bytes(b'an earlier recording')
    for arguments, option in ((['--keep', str(crowded)], '--keep'), (['--topics', '/dct/nope'], '--topics'),
                              (['--rate', 'nan'], '--rate'), (['--repeats', '0'], '--repeats')):
        assert flood_bench.main(arguments) == 2, arguments
        assert option in capsys.readouterr().err
    assert (crowded / 'quiet_0.mcap').read_bytes() == b'an earlier recording'
    with pytest.raises(SystemExit) as exit_info:
        flood_bench.main(['--via', 'carrier-pigeon'])
    assert exit_info.value.code == 2 and '--via' in capsys.readouterr().err
