# Copyright 2026 The DCT SIL testbench authors
# SPDX-License-Identifier: Apache-2.0
"""``python -m dct_scenarios.bench.take_cost``: the reader process's cost per message taken, by its number
of readers. Only that it measures what it says is checked here (the readers matched, every message sent
at a low rate taken by each of them, a cost figure); the figures themselves are a benchmark's."""

from __future__ import annotations

import json
import subprocess
import sys

import harness


def _bench(*arguments):
    return subprocess.run([sys.executable, '-m', 'dct_scenarios.bench.take_cost', *arguments],
                          capture_output=True, text=True, env=harness.multiprocess_env(), timeout=180)


def test_each_reader_takes_every_message_sent_and_the_cost_is_measured():
    done = _bench('--readers', '1,2', '--rate', '1000', '--seconds', '0.5', '--json')
    assert done.returncode == 0, done.stderr[-2000:]
    results = json.loads(done.stdout)
    assert [r['readers'] for r in results] == [1, 2]
    for r in results:
        assert r['matched'] == r['readers'] and r['sent'] > 0
        assert r['taken'] == r['sent'] * r['readers'], r
        assert r['cpu_us_per_take'] > 0


def test_bad_arguments_are_exit_2_naming_the_option():
    for arguments, words in ((['--readers', '0'], '--readers'), (['--readers', 'x'], '--readers'),
                             (['--rate', 'inf'], '--rate'), (['--seconds', '-1'], '--seconds')):
        done = _bench(*arguments)
        assert done.returncode == 2 and words in done.stderr, (arguments, done.stderr)
