# Copyright 2026 The DCT SIL testbench authors
# SPDX-License-Identifier: Apache-2.0
"""``dct-sim bench --against REV``: another git revision measured side by side with the code of this checkout.

The machines this runs on change speed by a factor of three from one day to the next, so a speed goal
against an earlier commit is only meaningful as a ratio measured in one run. ``REV`` (a commit, a tag, a
branch) is checked out into a temporary git worktree; its runs are made by its own code in processes of
their own, alternating with those of the current code, and both are reported with their ratios.

Its environment: when every exact pin of the revision's ``requirements.txt`` is installed here at that
version (the revision needs nothing this environment does not have), its processes use this interpreter's
third-party packages with the revision's four package folders first on ``PYTHONPATH`` -- its code, not
ours, and no install of minutes; otherwise a virtual environment of its own is made in the temporary
folder from its ``requirements.txt`` (pip, minutes) and used the same way. ``environment`` in the result
says which.

What is measured, per repeat and in this order, the two codes' runs in turn -- the current code's first in
the first repeat, the revision's first in the second, and so on (a machine that slows down or speeds up
during a run then favours neither code): the physics core alone
(:func:`plant_only_result` of each code, one 1800 s drive -- or the bench's length -- per run), the
messaging limit and the closed loop (the bench's child runs of each code: ``--child limit`` / ``sil``, which
every revision since the bench exists understands). Then, once, a recording of the whole WLTC class 3b made by the
current code (written back to disk before the timings start, not during the first of them), and per repeat
``dct-sim analyze --json`` and ``dct-sim export --csv`` of it by each code in the same turns (the
wall time of the command's process, as a user waits for it): ``analyze_s`` and ``export_s`` with their
``speedup`` (the revision's time over the current code's). The result, under ``against`` in ``dct-sim bench
--json``: per figure the medians of both, ``ratio`` (current / revision) and the runs; the goals of issue
15 as ratios (``goals``). The temporary worktree and folder are removed afterwards, also on an error.
"""

from __future__ import annotations

import json
import os
import re
import shutil
import statistics
import subprocess
import sys
import tempfile
import time
from importlib import metadata
from pathlib import Path

PACKAGE_FOLDERS = ('dct_msgs_py', 'dct_plant', 'dct_tcu', 'scenarios')
# The figures compared, and the module of the child runs and of the plant drive, by the layout of a revision.
THROUGHPUT_MODULES = ('dct_scenarios.bench.throughput', 'dct_scenarios.throughput')
PLANT_DRIVE_MODULES = ('dct_scenarios.loop.plant_drive', 'dct_scenarios.plant_drive')
CLI_MODULES = ('dct_scenarios.cli.main', 'dct_scenarios.cli')
GOALS = {'sil_rtf': 1.55, 'plant_rtf': 1.15}        # current / revision, issue 15
SPEEDUP_GOALS = {'analyze_s': 3.0, 'export_s': 2.0}  # revision's time / current's, issue 15
ANALYSIS_SCENARIO = 'wltc_class3b'                  # recorded once (whole, 1800 s) for the analysis timings
_PIN = re.compile(r'^\s*([A-Za-z0-9][A-Za-z0-9._-]*)\s*==\s*([^\s;#]+)')


class AgainstError(RuntimeError):
    """The revision cannot be measured (unknown, no bench, its environment cannot be made)."""


def repository_root() -> Path:
    """The git checkout this code runs from (``dct_scenarios`` is ``<root>/scenarios/dct_scenarios``)."""
    return Path(__file__).resolve().parents[3]


def _git(root: Path, *args) -> str:
    done = subprocess.run(['git', '-C', str(root), *args], capture_output=True, text=True, check=False)
    if done.returncode != 0:
        raise AgainstError(f'git {" ".join(args)}: {done.stderr.strip() or done.stdout.strip()}')
    return done.stdout.strip()


def missing_pins(requirements: str) -> list[str]:
    """The exact pins (``name==version``) of a requirements text that this environment does not have."""
    missing = []
    for line in requirements.splitlines():
        match = _PIN.match(line)
        if match is None:
            continue
        name, version = match.groups()
        try:
            installed = metadata.version(name)
        except metadata.PackageNotFoundError:
            installed = None
        if installed != version:
            missing.append(f'{name}=={version}' + (f' (here {installed})' if installed else ' (not here)'))
    return missing


def _module(tree: Path, candidates) -> str:
    for module in candidates:
        if (tree / 'scenarios' / Path(*module.split('.'))).with_suffix('.py').is_file():
            return module
    raise AgainstError(f'the revision has none of {", ".join(candidates)}: it predates dct-sim bench')


class Code:
    """One code to measure: an interpreter, the PYTHONPATH that selects its packages, its module names."""

    def __init__(self, label: str, python: str, tree: Path | None):
        self.label, self.python = label, python
        self.env = dict(os.environ)
        self.env.setdefault('ROS_AUTOMATIC_DISCOVERY_RANGE', 'OFF')
        source = tree or repository_root()
        if tree is not None:
            self.env['PYTHONPATH'] = os.pathsep.join(
                [str(tree / folder) for folder in PACKAGE_FOLDERS]
                + ([self.env['PYTHONPATH']] if self.env.get('PYTHONPATH') else []))
        self.throughput = _module(source, THROUGHPUT_MODULES)
        self.plant_drive = _module(source, PLANT_DRIVE_MODULES)
        self.cli = _module(source, CLI_MODULES)

    def _run(self, command, what) -> dict:
        done = subprocess.run([self.python, *command], capture_output=True, text=True, env=self.env, check=False)
        if done.returncode != 0:
            raise AgainstError(f'{self.label}: {what} failed:\n{done.stderr[-2000:]}')
        return json.loads(done.stdout.strip().splitlines()[-1])

    def child(self, kind: str, end_time_s: float) -> dict:
        with tempfile.TemporaryDirectory(prefix='dct_against_run_') as folder:
            return self._run(['-m', self.throughput, '--child', kind, '--end-time', str(end_time_s),
                              '--out', str(Path(folder) / f'{kind}.mcap')], f'{kind} run')

    def cli_seconds(self, *arguments) -> float:
        """Wall time of one ``dct-sim`` command of this code in a process of its own, as a user waits for it
        (interpreter start and imports included)."""
        code = f'import sys; from {self.cli} import main; sys.exit(main({list(arguments)!r}))'
        started = time.perf_counter()
        done = subprocess.run([self.python, '-c', code], capture_output=True, text=True, env=self.env, check=False)
        wall = time.perf_counter() - started
        if done.returncode != 0:
            raise AgainstError(f'{self.label}: dct-sim {arguments[0]} failed:\n{done.stderr[-2000:]}')
        return wall

    def analysis_parts(self, recording: Path) -> dict:
        """The parts of one analysis of ``recording`` in a process of its own
        (:func:`dct_scenarios.bench.analysis_timing.time_parts`; the current code's only)."""
        return self._run(['-m', 'dct_scenarios.bench.analysis_timing', str(recording), '--json'], 'analysis parts')

    def plant(self, duration_s: float) -> dict:
        code = (f'import json; from {self.plant_drive} import plant_only_result; '
                f'print(json.dumps(plant_only_result({duration_s!r}, 1)))')
        return self._run(['-c', code], 'plant-only run')


def _environment(tree: Path, folder: Path, say) -> tuple[str, str]:
    """(python, description) for the revision in ``tree`` (the module docstring)."""
    requirements = tree / 'requirements.txt'
    text = requirements.read_text() if requirements.is_file() else ''
    missing = missing_pins(text)
    if not missing:
        return sys.executable, 'shared: every pin of its requirements.txt is installed here'
    say(f'the revision pins what this environment lacks ({", ".join(missing[:3])}...): making its own')
    venv = folder / 'venv'
    for command in ([sys.executable, '-m', 'venv', str(venv)],
                    [str(venv / 'bin' / 'python'), '-m', 'pip', 'install', '--disable-pip-version-check', '-q',
                     '-r', str(requirements)]):
        done = subprocess.run(command, capture_output=True, text=True, check=False)
        if done.returncode != 0:
            raise AgainstError(f'making the revision\'s environment: {" ".join(command[:4])}...: '
                               f'{done.stderr[-1500:]}')
    return str(venv / 'bin' / 'python'), f'its own virtual environment from its requirements.txt ({len(missing)} ' \
                                         'pins differ)'


def _figure(current: list, revision: list) -> dict:
    c, r = statistics.median(current), statistics.median(revision)
    return {'current': c, 'revision': r, 'ratio': c / r, 'runs': {'current': current, 'revision': revision},
            'pair_ratios': [a / b for a, b in zip(current, revision)]}


def _in_turn(codes, k: int):
    """``(code, side)`` of both codes for repeat ``k``: the current code first in even repeats, the revision
    first in odd ones."""
    turns = list(zip(codes, ('current', 'revision')))
    return turns if k % 2 == 0 else turns[::-1]


def _analysis_times(codes, repeats: int, folder: Path, say) -> dict:
    """``analyze_s`` and ``export_s``: ``dct-sim analyze --json`` and ``dct-sim export --csv`` of one recording
    of the whole WLTC class 3b (recorded here by the current code), each code's run alternating; the figure's
    ``speedup`` is the revision's median time over the current code's. ``analyze_s`` also has the current
    code's ``parts_s`` (medians of one timed analysis per repeat) and ``speedup_without_scipy_signal``: the
    speed-up if importing ``scipy.signal`` cost nothing and everything else stayed."""
    recording = folder / 'analysis.mcap'
    say(f'recording {ANALYSIS_SCENARIO} (whole) for the analysis timings')
    codes[0].cli_seconds('run', ANALYSIS_SCENARIO, '--out', str(recording), '--quiet')
    os.sync()
    times = {key: {'current': [], 'revision': []} for key in ('analyze_s', 'export_s')}
    parts = []
    for k in range(repeats):
        for code, side in _in_turn(codes, k):
            say(f'analyze and export {k + 1}/{repeats}: {code.label}')
            times['analyze_s'][side].append(code.cli_seconds('analyze', str(recording), '--json'))
            csv = folder / f'export_{side}_{k}.csv'
            times['export_s'][side].append(code.cli_seconds('export', str(recording), '--csv', str(csv)))
            csv.unlink(missing_ok=True)
        say(f'analysis parts {k + 1}/{repeats}: {codes[0].label}')
        parts.append(codes[0].analysis_parts(recording))
    out = {}
    for key, runs in times.items():
        figure = _figure(runs['current'], runs['revision'])
        figure['speedup'] = 1.0 / figure['ratio']
        out[key] = figure
    analyze = out['analyze_s']
    analyze['parts_s'] = {part: statistics.median(p[part] for p in parts) for part in parts[0]}
    analyze['speedup_without_scipy_signal'] = analyze['revision'] / (analyze['current']
                                                                     - analyze['parts_s']['scipy_signal'])
    return out


def compare(revision: str, repeats: int, end_time_s: float, plant_duration_s: float, progress=None,
            analysis: bool = True) -> dict:
    """Measure ``revision`` against the current code (the module docstring); the ``against`` result."""
    say = progress or (lambda _text: None)
    root = repository_root()
    commit = _git(root, 'rev-parse', '--verify', f'{revision}^{{commit}}')
    folder = Path(tempfile.mkdtemp(prefix='dct_against_'))
    tree = folder / 'tree'
    try:
        say(f'checking out {revision} ({commit[:10]}) into a temporary worktree')
        _git(root, 'worktree', 'add', '--detach', str(tree), commit)
        python, environment = _environment(tree, folder, say)
        codes = (Code('current', sys.executable, None), Code(f'revision {revision}', python, tree))
        runs = {key: {'current': [], 'revision': []} for key in ('plant_rtf', 'messaging_limit_rtf', 'sil_rtf')}
        for k in range(repeats):
            for key, measure in (('plant_rtf', lambda code: code.plant(plant_duration_s)['plant_rtf']),
                                 ('messaging_limit_rtf', lambda code: code.child('limit', end_time_s)['rtf']),
                                 ('sil_rtf', lambda code: code.child('sil', end_time_s)['rtf'])):
                for code, side in _in_turn(codes, k):
                    say(f'{key} {k + 1}/{repeats}: {code.label}')
                    runs[key][side].append(measure(code))
        result = {'revision': revision, 'commit': commit, 'environment': environment, 'repeats': repeats,
                  'cycle_s': end_time_s, **{key: _figure(v['current'], v['revision']) for key, v in runs.items()}}
        ratios = [s / m for s, m in zip(runs['sil_rtf']['current'], runs['messaging_limit_rtf']['current'])]
        result['sil_to_limit_ratio'] = {'current': statistics.median(ratios), 'revision': statistics.median(
            s / m for s, m in zip(runs['sil_rtf']['revision'], runs['messaging_limit_rtf']['revision']))}
        result['goals'] = {f'{key}_ratio': {'goal': goal, 'value': result[key]['ratio'],
                                            'met': result[key]['ratio'] >= goal} for key, goal in GOALS.items()}
        if analysis:
            result.update(_analysis_times(codes, repeats, folder, say))
            for key, goal in SPEEDUP_GOALS.items():
                speedup = result[key]['speedup']
                result['goals'][f'{key}_speedup'] = {'goal': goal, 'value': speedup, 'met': speedup >= goal}
        return result
    finally:
        subprocess.run(['git', '-C', str(root), 'worktree', 'remove', '--force', str(tree)], capture_output=True,
                       check=False)
        shutil.rmtree(folder, ignore_errors=True)
        subprocess.run(['git', '-C', str(root), 'worktree', 'prune'], capture_output=True, check=False)


def report_lines(against: dict) -> list[str]:
    lines = [f'  against {against["revision"]} ({against["commit"][:10]}; environment {against["environment"]}), '
             f'current / revision, medians of {against["repeats"]}:']
    for key in ('plant_rtf', 'messaging_limit_rtf', 'sil_rtf'):
        figure = against[key]
        goal = against['goals'].get(f'{key}_ratio')
        verdict = f'  (goal >= {goal["goal"]:g}: {"met" if goal["met"] else "NOT met"})' if goal else ''
        lines.append(f'    {key:20s} {figure["current"]:8.1f}x vs {figure["revision"]:8.1f}x  ratio '
                     f'{figure["ratio"]:.2f}{verdict}  pairs ' + ', '.join(f'{r:.2f}' for r in figure['pair_ratios']))
    ratio = against['sil_to_limit_ratio']
    lines.append(f'    sil_to_limit_ratio   {ratio["current"]:8.2f}  vs {ratio["revision"]:8.2f}')
    for key in SPEEDUP_GOALS:
        if key in against:
            figure, goal = against[key], against['goals'][f'{key}_speedup']
            lines.append(f'    {key:20s} {figure["current"]:8.2f} s vs {figure["revision"]:8.2f} s  speed-up '
                         f'{figure["speedup"]:.2f} (goal >= {goal["goal"]:g}: {"met" if goal["met"] else "NOT met"})')
    if 'analyze_s' in against:
        figure = against['analyze_s']
        parts = ', '.join(f'{part.replace("_", ".")} {s:.2f}' for part, s in figure['parts_s'].items() if part != 'total')
        lines.append(f'    analyze_s parts (current, s): {parts}; without the scipy.signal import the speed-up would '
                     f'be {figure["speedup_without_scipy_signal"]:.2f}')
    return lines
