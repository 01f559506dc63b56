# Copyright 2026 The DCT SIL testbench authors
# SPDX-License-Identifier: Apache-2.0
"""``python -m dct_scenarios.bench.publish_cost``: the publisher's cost by matched readers, from a process of
its own with its readers in another. Only that it measures what it says is checked here (the readers it
asked for matched, messages sent); the figures themselves are a benchmark's, not a test's."""

from __future__ import annotations

import json
import subprocess
import sys

import harness


def _bench(*arguments):
    return subprocess.run([sys.executable, '-m', 'dct_scenarios.bench.publish_cost', *arguments],
                          capture_output=True, text=True, env=harness.multiprocess_env(), timeout=120)


def test_each_reader_count_is_matched_and_measured():
    done = _bench('--readers', '0,2', '--seconds', '0.2', '--json')
    assert done.returncode == 0, done.stderr[-2000:]
    results = json.loads(done.stdout)
    assert [r['readers'] for r in results] == [0, 2]
    for r in results:
        assert r['matched'] == r['readers']
        assert r['messages'] > 0 and r['rate_per_s'] > 0 and r['cpu_us_per_message'] > 0


def test_bad_arguments_are_exit_2_naming_the_option():
    for arguments, words in ((['--readers', 'three'], '--readers'), (['--readers', '-1'], '--readers'),
                             (['--seconds', 'nan'], '--seconds')):
        done = _bench(*arguments)
        assert done.returncode == 2 and words in done.stderr, (arguments, done.stderr)
