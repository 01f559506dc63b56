"""Fixtures of the analysis tests: real closed-loop recordings, one per session each (the paper's 1->2 upshift,
its braking 3->2->1 downshifts, its WOT launch with the aggressive profile; a hill start, whose launch clutch
sticks and slips again before it locks for good)."""

import pytest


@pytest.fixture(scope='session')
def upshift_recording(tmp_path_factory):
    from dct_scenarios.runner import run_scenario

    path = tmp_path_factory.mktemp('analysis') / 'paper_upshift_12_optimal.mcap'
    run_scenario('paper_upshift_12_optimal', path)
    return path


@pytest.fixture(scope='session')
def downshift_recording(tmp_path_factory):
    from dct_scenarios.runner import run_scenario

    path = tmp_path_factory.mktemp('analysis') / 'paper_downshift_32_brake.mcap'
    run_scenario('paper_downshift_32_brake', path)
    return path


@pytest.fixture(scope='session')
def launch_recording(tmp_path_factory):
    from dct_scenarios.runner import run_scenario

    path = tmp_path_factory.mktemp('analysis') / 'paper_launch_aggressive.mcap'
    run_scenario('paper_launch_aggressive', path)
    return path


@pytest.fixture(scope='session')
def hill_start_recording(tmp_path_factory):
    from dct_scenarios.runner import run_scenario

    path = tmp_path_factory.mktemp('analysis') / 'hill_start.mcap'
    run_scenario('hill_start', path)
    return path
