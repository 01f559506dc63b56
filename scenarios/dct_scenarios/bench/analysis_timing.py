# Copyright 2026 The DCT SIL testbench authors
# SPDX-License-Identifier: Apache-2.0
"""Timing of the analysis of a long recording (a benchmark command, not a test).

    .venv/bin/python -m dct_scenarios.bench.analysis_timing --make /tmp/long_drive.mcap   # record 1800 s first
    .venv/bin/python -m dct_scenarios.bench.analysis_timing /tmp/long_drive.mcap

``--make`` writes a scenario of ``--cycles`` (default 30) 60 s cycles -- brake held, WOT launch through the
gears for 25 s, lift off, brake 0.5 from 30 s to a stop -- next to the output and records it closed loop with
the real TCU (``dct-sim run``), then times it (:func:`time_parts`): the imports, the reading, the import of
``scipy.signal`` (the filters of the jerk and vibration metrics; timed on its own, before the metrics that
would otherwise pay it) and the metrics, wall clock in this process. ``--json`` prints the parts as one
object, as ``dct-sim bench --against`` reads them.
"""

from __future__ import annotations

import argparse
import json
import subprocess
import sys
import time
from pathlib import Path


def long_drive_yaml(cycles=30):
    throttle, brake = [], []
    for c in range(cycles):
        t0 = 60.0 * c
        throttle += [(t0, 0.0), (t0 + 0.6, 0.0), (t0 + 0.7, 1.0), (t0 + 25.0, 1.0), (t0 + 25.5, 0.0)]
        brake += [(t0, 1.0), (t0 + 0.5, 0.0), (t0 + 30.0, 0.5), (t0 + 50.0, 1.0)]

    def points(p):
        return '[' + ', '.join(f'[{a:.1f}, {b:.1f}]' for a, b in p) + ']'

    return (f'description: {cycles} WOT / brake-to-stop cycles (analysis benchmark)\n'
            f'end_time_s: {60.0 * cycles:.1f}\ntcu_profile: optimal\ntcu_mode: comfort\n'
            'initial: {speed_kmh: 0.0, selector: D, gear: 1}\ninputs:\n'
            f'  throttle:\n    interpolation: linear\n    points: {points(throttle)}\n'
            f'  brake:\n    interpolation: previous\n    points: {points(brake)}\n')


def time_parts(path: Path):
    """``(parts, recording, summary, shifts)``: the analysis of ``path`` as ``dct-sim analyze`` makes it, the
    wall seconds of each part in ``parts`` (``imports``, ``read``, ``scipy_signal``, ``metrics``, ``total``).
    Call it in a fresh process: what was imported before is not timed."""
    begin = time.perf_counter()
    from dct_scenarios.analysis.metrics import analyze
    from dct_scenarios.recording.reader import read_recording
    imported = time.perf_counter()
    recording = read_recording(path)
    read = time.perf_counter()
    from scipy import signal  # noqa: F401 -- timed here, not inside the metrics, which import it when they filter
    filters = time.perf_counter()
    summary, shifts = analyze(recording)
    analysed = time.perf_counter()
    parts = {'imports': imported - begin, 'read': read - imported, 'scipy_signal': filters - read,
             'metrics': analysed - filters, 'total': analysed - begin}
    return parts, recording, summary, shifts


def main(argv=None):
    parser = argparse.ArgumentParser(prog='python -m dct_scenarios.bench.analysis_timing')
    parser.add_argument('file', metavar='FILE.mcap')
    parser.add_argument('--make', action='store_true', help='record the long drive to FILE.mcap first')
    parser.add_argument('--cycles', type=int, default=30)
    parser.add_argument('--json', action='store_true', help='print the parts as one JSON object')
    args = parser.parse_args(argv)
    path = Path(args.file)
    if args.make:
        scenario = path.with_suffix('.yaml')
        scenario.write_text(long_drive_yaml(args.cycles))
        subprocess.run([str(Path(sys.executable).with_name('dct-sim')), 'run', str(scenario), '--out', str(path),
                        '--quiet'], check=True)
    parts, recording, summary, shifts = time_parts(path)
    if args.json:
        print(json.dumps(parts))
        return 0
    size = sum(a.nbytes for a in recording.state.values()) if recording.state else 0
    print(f'{path}: {summary["sim_time_s"]:.0f} s simulated, {len(recording)} plant states, '
          f'{sum(recording.message_counts.values())} messages decoded (state, command, pedals, TCU status), {len(shifts)} events')
    print(f'  import {parts["imports"]:.2f} s, read {parts["read"]:.2f} s, scipy.signal {parts["scipy_signal"]:.2f} s, '
          f'metrics {parts["metrics"]:.2f} s, total {parts["total"]:.2f} s (state arrays {size / 1e6:.0f} MB)')
    return 0


if __name__ == '__main__':
    sys.exit(main())
