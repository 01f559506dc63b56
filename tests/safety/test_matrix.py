# Copyright 2026 The DCT SIL testbench authors
# SPDX-License-Identifier: Apache-2.0
"""The fault matrix end to end: a 2 x 2 mini matrix run in parallel processes, judged, written as text, HTML
and JSON; a fault run recorded twice gives the same bytes; the full default matrix (slow tier)."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from dct_scenarios.safety.matrix import MATRIX_FILE, load_matrix, run_matrix
from dct_scenarios.safety.report import text_matrix, write_html, write_json

MINI = Path(__file__).with_name('mini_matrix.yaml')
SILENT = Path(__file__).with_name('silent_matrix.yaml')
LATENT = Path(__file__).with_name('latent_matrix.yaml')
CELL_FIELDS = {'fault', 'maneuver', 'expected_fault_code', 'detected_fault_codes', 'detection_time_s', 'reaction',
               'limp_home', 'safety', 'verdict', 'recording'}


def test_the_mini_matrix_judges_every_cell(tmp_path):
    matrix = load_matrix(MINI)
    result = run_matrix(matrix, tmp_path, jobs=2)
    cells = {(c['fault'], c['maneuver']): c for c in result['cells']}
    assert len(cells) == 2 and result['summary']['counts']['error'] == 0, [c['message'] for c in result['cells']]
    for cell in cells.values():
        assert CELL_FIELDS <= set(cell)
        assert Path(cell['recording']).is_file() and Path(cell['figure']).is_file()
        assert set(cell['safety']) >= {'clutch_tie_up_duration', 'unintended_deceleration', 'engine_overspeed',
                                       'engine_stall', 'gear_overspeed', 'detection', 'limp_home_drive_away'}
    shaft = cells[('odd_shaft_speed_zero', 'brake_32')]       # 3rd (odd) at 45 km/h: the odd shaft dies
    assert shaft['verdict'] == 'pass' and shaft['limp_home'] == 'even'
    assert [d['code'] for d in shaft['detected_fault_codes']] == ['ODD_SHAFT_RATIO']
    assert 0.19 <= shaft['detection_time_s'] <= 0.3
    text = text_matrix(result)
    assert 'odd_shaft_speed_zero' in text and 'PASS' in text
    html = write_html(result, tmp_path / 'matrix.html').read_text()
    assert 'figures/odd_shaft_speed_zero__brake_32.png' in html
    back = json.loads(write_json(result, tmp_path / 'matrix.json').read_text())
    assert back['summary']['counts'] == result['summary']['counts']


def test_a_latent_fault_is_timed_from_its_first_effect_not_its_start(tmp_path):
    """The CL1 pressure sensor stuck at 0 from 1.0 s, in 2nd with CL1 open: until the 2->3 fills CL1 it
    reads what CL1 has, and nothing could tell. Its first effect is when the fault-free run's CL1 pressure
    leaves 0 (read here from that run's plant state, not by the matrix's rule), and the detection goal is
    timed from there: 0.3 s, within the table's 0.5 s (from the fault's start it would be 3.8 s)."""
    import numpy as np

    from dct_scenarios.recording.reader import read_recording

    result = run_matrix(load_matrix(LATENT), tmp_path, jobs=2, transport='loopback')
    cells = {c['fault']: c for c in result['cells']}
    cell, baseline = cells['clutch1_pressure_sensor_stuck_zero'], cells['no_fault']
    assert baseline['verdict'] == 'pass' and cell['fault_window_s'][0] == pytest.approx(1.0)
    healthy = read_recording(baseline['recording'])
    pressure = healthy.effort('clutch1_pressure')
    rises = np.flatnonzero((healthy.t_s >= 1.0) & (np.abs(pressure) > 1e-3))
    assert cell['first_effect_s'] == pytest.approx(healthy.t_s[rises[0]], abs=1e-9) and cell['first_effect_s'] > 4.0
    detected = next(d['t_s'] for d in cell['detected_fault_codes'] if d['code'] == 'CLUTCH1_PRESSURE')
    assert cell['detection_time_s'] == pytest.approx(detected - cell['first_effect_s'], abs=1e-9)
    assert cell['detection_time_s'] <= 0.5 and cell['safety']['detection']['pass']
    assert cell['verdict'] == 'pass' and cell['limp_home'] == 'even'


@pytest.mark.parametrize('transport', ['dds', 'loopback'])
def test_the_tcu_takes_up_the_lockstep_again_after_it_was_silent(tmp_path, transport):
    result = run_matrix(load_matrix(SILENT), tmp_path, jobs=1, transport=transport)
    silent = result['cells'][0]
    assert result['summary']['counts']['error'] == 0, silent['message']
    assert silent['verdict'] == 'pass' and silent['detected_fault_codes'][0]['code'] == 'INPUT_STALE'
    assert silent['reaction']['safe_state']


def test_a_fault_run_records_the_same_bytes_twice(tmp_path, ros_context):
    from regression.reference import topic_digests

    from dct_scenarios.faults.spec import parse_faults
    from dct_scenarios.loop.runner import run_scenario

    faults = parse_faults([{'kind': 'noisy', 'row': 'engine', 'sigma': 4.0, 'seed': 3, 'when': {'time_s': 0.5}},
                           {'kind': 'drop', 'channel': 'command', 'share': 0.3, 'seed': 5, 'when': {'launch': 1}},
                           {'kind': 'clutch_slow', 'clutch': 1, 'time_constant_s': 0.1, 'when': {'time_s': 0.8}}])
    digests = []
    for name in ('first', 'second'):
        run_scenario('paper_upshift_12_optimal', tmp_path / f'{name}.mcap', context=ros_context, faults=faults,
                     plant_overrides={'end_time_s': 2.0})
        digests.append(topic_digests(tmp_path / f'{name}.mcap'))
    for digest in digests:
        digest.pop('/diagnostics')                # holds wall-clock figures (the runner's docstring)
    assert digests[0] == digests[1]
    assert {'/dct/faults', '/dct/faults/tcu/state', '/dct/faults/tcu/command'} <= set(digests[0])


@pytest.mark.slow
def test_the_default_matrix_every_cell_has_a_verdict(tmp_path):
    matrix = load_matrix(MATRIX_FILE)
    assert len(matrix.faults) - 1 >= 30 and len(matrix.maneuvers) >= 4
    result = run_matrix(matrix, tmp_path, jobs=2)
    assert len(result['cells']) == len(matrix.faults) * len(matrix.maneuvers)
    assert all(c['verdict'] in ('pass', 'fail', 'not_detected_ok', 'error') for c in result['cells'])
    assert result['summary']['counts']['error'] == 0
