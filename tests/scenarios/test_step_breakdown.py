# Copyright 2026 The DCT SIL testbench authors
# SPDX-License-Identifier: Apache-2.0
"""The step breakdown of ``dct-sim bench``: exclusive times that add up, measured on a run whose recording
is byte for byte the regression reference."""

import json

import pytest

from dct_scenarios.bench.step_breakdown import CORE_PARTS, DISPATCH, ExclusiveClock, StepBreakdown, report_line
from regression.reference import REFERENCE_FILE, capped_end_time, topic_digests


class FakeClock:
    def __init__(self):
        self.now = 0.0

    def __call__(self):
        return self.now


def test_nested_parts_count_exclusive_time_and_the_rest_is_dispatch():
    fake = FakeClock()
    clock = ExclusiveClock(fake)
    clock.reset()

    def inner():
        fake.now += 3.0
        return 'inner result'

    timed_inner = clock.wrap('core', inner)

    def outer(x):
        fake.now += 1.0
        assert timed_inner() == 'inner result'
        fake.now += 2.0
        return x * 2

    timed_outer = clock.wrap('shell', outer)
    fake.now += 5.0                       # outside every part
    assert timed_outer(21) == 42
    fake.now += 0.5
    clock.stop()
    fake.now += 100.0                     # after the window: not counted
    timed_outer(1)
    assert clock.seconds == {DISPATCH: 5.5, 'shell': 3.0, 'core': 3.0}
    assert clock.window_s == 11.5


def test_an_exception_leaves_the_clock_consistent():
    fake = FakeClock()
    clock = ExclusiveClock(fake)
    clock.reset()

    def failing():
        fake.now += 2.0
        raise ValueError('bad input')

    with pytest.raises(ValueError):
        clock.wrap('shell', failing)()
    fake.now += 1.0
    clock.stop()
    assert clock.seconds == {'shell': 2.0, DISPATCH: 1.0}


@pytest.mark.parametrize('transport', ['dds', 'loopback'])
def test_the_timed_closed_loop_records_the_reference_bytes_and_its_parts_add_up(ros_context, tmp_path, transport):
    from dct_scenarios.loop.runner import run_scenario
    from dct_scenarios.scenario.loader import load_scenario

    name = 'wltc_class3b'                 # the bench's cycle: driver model, launches and shifts
    scenario = load_scenario(name)
    breakdown = StepBreakdown()
    output = tmp_path / 'timed.mcap'
    summary = run_scenario(scenario, output, context=ros_context, observe=breakdown.observe,
                           plant_overrides={'end_time_s': capped_end_time(scenario)}, transport=transport)
    assert topic_digests(output) == json.loads(REFERENCE_FILE.read_text())[name]
    result = breakdown.result()
    assert 0 < result['steps'] <= summary.steps
    assert result['steps'] >= summary.steps - 2         # the window is the lockstep itself
    assert set(result['core']) == set(CORE_PARTS)
    assert set(result['node_shells']) == {'dct_plant', 'dct_tcu', 'dct_scenario', 'dct_recorder'}
    parts = [result['messaging_dispatch'], result['messaging_publish'], *result['core'].values(),
             *result['node_shells'].values()]
    assert all(part > 0.0 for part in parts), result
    assert sum(parts) == pytest.approx(result['step'], rel=1e-9)
    assert result['messaging'] == pytest.approx(result['messaging_dispatch'] + result['messaging_publish'])
    assert result['node_shells_share'] == pytest.approx(result['node_shells_total'] / result['step'])
    line = report_line(result)
    assert f'node shells {result["node_shells_total"]:.1f}' in line and 'plant_advance' in line
