"""Fixtures of the analysis tests: one real closed-loop recording per session (the paper's 1->2 upshift)."""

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
