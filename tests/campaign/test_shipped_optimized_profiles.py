# Copyright 2026 The DCT SIL testbench authors
# SPDX-License-Identifier: Apache-2.0
"""The profiles named ``optimized`` that the two shipped studies found keep their claim as shipped.

The studies ran on unrounded trial values; the calibration files carry them rounded to 3 decimals. Each
shipped profile is run closed loop on its paper scenario beside the hand-tuned profile it replaces, and
must still be better in every objective of its study (peak jerk, VDV, clutch energy) within every
constraint (scenarios/studies/*.yaml): a recalibration of the plant or a change to the TCU that loses
that shows here, not in a user's study.
"""

from __future__ import annotations

from dct_scenarios.analysis.metrics import analyze
from dct_scenarios.loop.runner import run_scenario
from dct_scenarios.recording.reader import read_recording

ENGINE_FLARE_LIMIT_RADPS = 15.7      # 150 rpm, the 1-2 study's constraint


def _event(tmp_path, scenario, profile, kind, tcu_parameters=None):
    path = tmp_path / f'{scenario}_{profile}.mcap'
    run_scenario(scenario, path, profile=profile, transport='loopback', tcu_parameters=tcu_parameters)
    recording = read_recording(path)
    _summary, events = analyze(recording)
    found = [e for e in events if e['kind'] == kind]
    assert found, f'{scenario} with {profile!r}: no {kind}'
    return found[0], recording


def _energy(event):
    return sum(event['clutch_energy_j'].values())


def test_optimized_1_2_upshift_dominates_the_hand_tuned_optimal_one(tmp_path):
    # the launch before the shift held at the study's ('optimal'): 'optimized' names a launch profile too
    held = {'launch_profile': 'optimal'}
    hand, _ = _event(tmp_path, 'paper_upshift_12_optimal', 'optimal', 'upshift', held)
    found, found_rec = _event(tmp_path, 'paper_upshift_12_optimal', 'optimized', 'upshift', held)
    assert [r['profile'] for _t, r in found_rec.launch_records] == ['optimal']
    assert (hand['from_gear'], hand['to_gear']) == (found['from_gear'], found['to_gear']) == (1, 2)
    assert found['peak_jerk_mps3'] < hand['peak_jerk_mps3']
    assert found['vdv_mps175'] < hand['vdv_mps175']
    assert _energy(found) < _energy(hand)
    assert found['duration_s'] <= hand['duration_s']
    assert found['engine_flare_radps'] <= ENGINE_FLARE_LIMIT_RADPS
    assert found['tie_up_s'] == 0.0


def test_optimized_launch_dominates_the_hand_tuned_aggressive_one(tmp_path):
    hand, hand_rec = _event(tmp_path, 'paper_launch_aggressive', 'aggressive', 'launch')
    found, found_rec = _event(tmp_path, 'paper_launch_aggressive', 'optimized', 'launch')
    # the TCU's own launch records name the profile each run launched with
    assert [r['profile'] for _t, r in hand_rec.launch_records] == ['aggressive']
    assert [r['profile'] for _t, r in found_rec.launch_records] == ['optimized']
    assert found['peak_jerk_mps3'] < hand['peak_jerk_mps3']
    assert found['vdv_mps175'] < hand['vdv_mps175']
    assert _energy(found) < _energy(hand)
    assert found['time_to_lock_s'] <= hand['time_to_lock_s'] + 1e-9
