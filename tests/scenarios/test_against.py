# Copyright 2026 The DCT SIL testbench authors
# SPDX-License-Identifier: Apache-2.0
"""dct-sim bench --against: the revision's own code in a temporary worktree, its environment, the report."""

import subprocess
import sys
from importlib import metadata

import pytest

from dct_scenarios.bench import against


def test_pins_this_environment_has_need_no_environment_of_their_own():
    mcap = metadata.version('mcap')
    assert against.missing_pins(f'# a comment\nmcap=={mcap}\n\n-e ./local\n') == []
    assert against.missing_pins('mcap==0.0.1  # older\nno-such-package-here==1.0\n') == [
        f'mcap==0.0.1 (here {mcap})', 'no-such-package-here==1.0 (not here)']


def test_an_unknown_revision_is_refused_with_what_git_says():
    with pytest.raises(against.AgainstError, match='rev-parse'):
        against.compare('no-such-revision-xyz', 1, 0.2, 1.0)


def test_head_against_itself_alternates_both_codes_and_leaves_no_worktree(tmp_path):
    root = against.repository_root()
    before = subprocess.run(['git', '-C', str(root), 'worktree', 'list'], capture_output=True, text=True).stdout
    result = against.compare('HEAD', 1, 0.3, 2.0, analysis=False)   # the analysis timings: the next test
    after = subprocess.run(['git', '-C', str(root), 'worktree', 'list'], capture_output=True, text=True).stdout
    assert after == before                                   # the temporary worktree is gone
    assert result['environment'].startswith('shared')        # HEAD pins what this environment has
    for key in ('plant_rtf', 'messaging_limit_rtf', 'sil_rtf'):
        figure = result[key]
        assert len(figure['runs']['current']) == len(figure['runs']['revision']) == 1
        assert figure['current'] > 0 and figure['revision'] > 0
        assert figure['ratio'] == pytest.approx(figure['current'] / figure['revision'])
    assert set(result['goals']) == {'sil_rtf_ratio', 'plant_rtf_ratio'}
    text = '\n'.join(against.report_lines(result))
    assert 'against HEAD' in text and 'sil_rtf' in text and 'ratio' in text


def test_the_analysis_timings_run_both_codes_on_one_recording(tmp_path, monkeypatch):
    """analyze_s and export_s: each code's dct-sim analyze and export of the same recording, alternating; the
    speed-up is the revision's time over the current code's (a short scenario stands in for the cycle)."""
    monkeypatch.setattr(against, 'ANALYSIS_SCENARIO', 'paper_upshift_12_optimal')
    codes = (against.Code('current', sys.executable, None), against.Code('revision', sys.executable, None))
    calls = []
    original = against.Code.cli_seconds

    def counting(self, *arguments):
        calls.append((self.label, arguments[0]))
        return original(self, *arguments)

    monkeypatch.setattr(against.Code, 'cli_seconds', counting)
    result = against._analysis_times(codes, 2, tmp_path, lambda _text: None)
    # in turns: the current code first in the first repeat, the revision first in the second
    assert calls == [('current', 'run')] + [(label, command) for turn in (('current', 'revision'),
                                                                          ('revision', 'current'))
                                            for label in turn for command in ('analyze', 'export')]
    for key in ('analyze_s', 'export_s'):
        figure = result[key]
        assert len(figure['runs']['current']) == len(figure['runs']['revision']) == 2
        assert all(t > 0 for t in figure['runs']['current'] + figure['runs']['revision'])
        assert figure['speedup'] == pytest.approx(figure['revision'] / figure['current'])
    assert not list(tmp_path.glob('export_*.csv'))                   # the CSV files are removed
    analyze = result['analyze_s']
    parts = analyze['parts_s']                     # the current code's analysis, part by part, in its own process
    assert set(parts) == {'imports', 'read', 'scipy_signal', 'metrics', 'total'}
    assert all(seconds > 0.0 for seconds in parts.values())
    assert analyze['speedup_without_scipy_signal'] == pytest.approx(
        analyze['revision'] / (analyze['current'] - parts['scipy_signal']))
    figures = {key: against._figure([2.0], [1.0]) for key in ('plant_rtf', 'messaging_limit_rtf', 'sil_rtf')}
    goals = {f'{key}_speedup': {'goal': 3.0, 'value': result[key]['speedup'], 'met': False}
             for key in ('analyze_s', 'export_s')}
    text = '\n'.join(against.report_lines({'revision': 'r', 'commit': '0' * 40, 'environment': 'shared', 'repeats': 2,
                                           'sil_to_limit_ratio': {'current': 0.4, 'revision': 0.3}, 'goals': goals,
                                           **figures, **result}))
    assert f'without the scipy.signal import the speed-up would be {analyze["speedup_without_scipy_signal"]:.2f}' in text
    assert f'scipy.signal {parts["scipy_signal"]:.2f}' in text
