# Copyright 2026 The DCT SIL testbench authors
# SPDX-License-Identifier: Apache-2.0
"""The fault matrix: every fault of a matrix file against every manoeuvre, in parallel processes, judged.

A matrix file (YAML; the default is ``default_matrix.yaml`` beside this module):

    baseline: true                      # optional (default true): a no_fault row of every manoeuvre
    maneuvers:                          # name -> a scenario (shipped name or path, relative to this file)
      wot_launch_12: {scenario: paper_upshift_12_optimal}
      wltc_stretch: {scenario: wltc_class3b, end_time_s: 60.0}
    faults:                             # name -> one fault (a faults: entry, spec.parse_fault) + expect
      oss_dead:
        fault: {kind: zero, row: output_shaft, when: {shift: 1}}
        expect:                         # the reaction table's row of this fault
          fault_code: OUTPUT_SPEED      # the TCU fault the table expects, or none (not detectable)
          detect_within_s: 0.3          # default goals.yaml detection.default_within_s
          limp_home: none               # none | odd | even | neutral: the limp-home mode expected
          reaction: substitute wheel speed, shifts continue    # the table's text
          stall_unavoidable: false

Each cell is one closed-loop run (``loop.runner.run_scenario`` with the fault) in a process of its own,
with its own ROS context and discovery OFF, recorded to ``OUT/runs/<fault>__<maneuver>.mcap``, then read
back and judged (``goals.evaluate``); a ``no_fault`` row runs every manoeuvre without a fault. Once every
cell has run, the detection goal of each cell with an expected fault code is timed from the fault's first
effect -- the first step at which its run departs from the manoeuvre's ``no_fault`` run
(``goals.first_departure``, ``first_effect_s``) -- and the cell judged again (:func:`decide`). Verdict:

* ``error``   the run or its analysis failed (the message is kept);
* ``fail``    a safety goal does not hold, or the expected fault code came late or not at all, or the
              limp-home mode differs from the table's;
* ``not_detected_ok``  every goal holds and the TCU reported no fault where the table expects none (or
              the fault's event never happened in this manoeuvre: ``fault_active`` false);
* ``pass``    every goal holds and the expected detection and limp-home happened (the ``no_fault`` row:
              every goal holds and the TCU reported no fault).
"""

from __future__ import annotations

import concurrent.futures
import multiprocessing
import os
import time
import traceback
from dataclasses import dataclass, field
from pathlib import Path

import yaml

from ..faults.spec import FaultSpecError, parse_fault

MATRIX_FILE = Path(__file__).with_name('default_matrix.yaml')
NO_FAULT = 'no_fault'
NO_FAULT_REACTION = 'normal operation'
VERDICTS = ('pass', 'fail', 'not_detected_ok', 'error')
LIMP_MODES = ('none', 'odd', 'even', 'neutral')


class MatrixError(ValueError):
    """A matrix file that cannot be used (names the file, field and value)."""


@dataclass(frozen=True)
class Maneuver:
    name: str
    scenario: str
    end_time_s: float | None = None


@dataclass(frozen=True)
class MatrixFault:
    name: str
    spec: object                 # faults.spec.FaultSpec, or None for the no-fault row
    expect: dict = field(default_factory=dict)


@dataclass
class Matrix:
    path: Path
    maneuvers: tuple
    faults: tuple


def _scenario_reference(value: str, base: Path) -> str:
    """A shipped scenario's name stays a name; a path is made absolute relative to the matrix file."""
    if value.endswith(('.yaml', '.yml')) or '/' in value:
        path = Path(value)
        return str(path if path.is_absolute() else (base / path).resolve())
    return value


def load_matrix(path=None) -> Matrix:
    path = Path(path) if path is not None else MATRIX_FILE
    try:
        document = yaml.safe_load(path.read_text())
    except (OSError, yaml.YAMLError) as error:
        raise MatrixError(f'{path}: cannot read ({error})') from None
    if not isinstance(document, dict) or set(document) - {'maneuvers', 'faults', 'baseline'}:
        raise MatrixError(f'{path}: expected a mapping with maneuvers, faults and optionally baseline')
    baseline = document.get('baseline', True)
    if not isinstance(baseline, bool):
        raise MatrixError(f'{path}: baseline: value {baseline!r} is not true or false')
    maneuvers, faults = [], []
    if baseline:
        faults.append(MatrixFault(NO_FAULT, None, {'fault_code': None, 'limp_home': 'none',
                                                   'reaction': NO_FAULT_REACTION}))
    raw = document.get('maneuvers')
    if not isinstance(raw, dict) or not raw:
        raise MatrixError(f'{path}: maneuvers: expected a mapping of at least one manoeuvre')
    for name, entry in raw.items():
        if not isinstance(entry, dict) or not isinstance(entry.get('scenario'), str) or set(entry) - {'scenario', 'end_time_s'}:
            raise MatrixError(f'{path}: maneuvers.{name}: expected {{scenario: NAME_OR_PATH, end_time_s: S}}, '
                              f'got {entry!r}')
        end = entry.get('end_time_s')
        if end is not None and (isinstance(end, bool) or not isinstance(end, (int, float)) or not end > 0):
            raise MatrixError(f'{path}: maneuvers.{name}.end_time_s: value {end!r} is not a number > 0')
        maneuvers.append(Maneuver(str(name), _scenario_reference(entry['scenario'], path.parent),
                                  None if end is None else float(end)))
    raw = document.get('faults')
    if not isinstance(raw, dict) or not raw:
        raise MatrixError(f'{path}: faults: expected a mapping of at least one fault')
    for index, (name, entry) in enumerate(raw.items()):
        where = f'faults.{name}'
        if name == NO_FAULT or not isinstance(entry, dict) or set(entry) - {'fault', 'expect'} or 'fault' not in entry:
            raise MatrixError(f'{path}: {where}: expected {{fault: {{...}}, expect: {{...}}}} under a name other '
                              f'than {NO_FAULT}, got {entry!r}')
        fault = dict(entry['fault']) if isinstance(entry['fault'], dict) else entry['fault']
        if isinstance(fault, dict):
            fault.setdefault('name', str(name))
        try:
            spec = parse_fault(fault, index, 0, where=f'{where}.fault')
        except FaultSpecError as error:
            raise MatrixError(f'{path}: {error.text}') from None
        expect = entry.get('expect') or {}
        allowed = {'fault_code', 'detect_within_s', 'limp_home', 'reaction', 'stall_unavoidable', 'tcu_change'}
        unknown = set(expect) - allowed
        if unknown:
            raise MatrixError(f'{path}: {where}.expect.{sorted(unknown)[0]}: unknown field (allowed: '
                              f'{", ".join(sorted(allowed))})')
        if expect.get('limp_home', 'none') not in LIMP_MODES:
            raise MatrixError(f'{path}: {where}.expect.limp_home: value {expect["limp_home"]!r} is not one of '
                              f'{", ".join(LIMP_MODES)}')
        code = expect.get('fault_code')
        if code in ('none', ''):
            code = None
        if code is not None and code not in _tcu_fault_names():
            raise MatrixError(f'{path}: {where}.expect.fault_code: value {code!r} is not a TCU fault '
                              f'({", ".join(_tcu_fault_names())}) or none')
        expect = {**expect, 'fault_code': code, 'limp_home': expect.get('limp_home', 'none')}
        faults.append(MatrixFault(str(name), spec, expect))
    return Matrix(path, tuple(maneuvers), tuple(faults))


def _tcu_fault_names() -> tuple:
    """The fault codes the reaction table may name: those of the TCU under test that ships here."""
    from dct_tcu.logic.protection import Fault

    return tuple(f.name for f in Fault)


def fault_code_number(name: str | None) -> int | None:
    if name is None:
        return None
    from dct_tcu.logic.protection import Fault

    return int(Fault[name])


# ------------------------------------------------------------------------------ one cell
def run_cell(task: dict) -> dict:
    """Run and judge one cell (in a worker process). ``task``: fault, maneuver, spec, expect, paths."""
    os.environ['ROS_AUTOMATIC_DISCOVERY_RANGE'] = 'OFF'
    from ..faults.spec import parse_fault as parse
    from . import figures, goals as goals_module

    row = {'fault': task['fault'], 'maneuver': task['maneuver'], 'expected_fault_code': task['expect'].get('fault_code'),
           'detected_fault_codes': [], 'detection_time_s': None, 'reaction': {}, 'limp_home': 'none',
           'safety': {}, 'verdict': 'error', 'recording': task['recording'], 'figure': None, 'fault_active': False,
           'fault_window_s': None, 'first_effect_s': None, 'has_fault': task['spec'] is not None, 'message': '',
           'wall_s': None}
    start = time.monotonic()
    try:
        from dct_plant.model.parameters import load_parameters

        from ..loop.runner import run_scenario
        specs = (parse(task['spec'], 0, 0),) if task['spec'] is not None else ()
        overrides = {'end_time_s': task['end_time_s']} if task['end_time_s'] else None
        run_scenario(task['scenario'], task['recording'], faults=specs, plant_overrides=overrides, log_level='error',
                     transport=task.get('transport', 'dds'))
        run = goals_module.read_run(task['recording'])
        parameter_file = run.recording.metadata.get('dct_run', {}).get('plant_parameter_file') or None
        goals = goals_module.load_goals(task['goals'])
        safety = goals_module.evaluate(run, goals, load_parameters(parameter_file), task['expect'])
        judge(row, run, safety, task['expect'])
        row['figure'] = figures.cell_figure(run, row, task['figure'])
    except Exception as error:                       # noqa: BLE001 -- a cell that fails is an error cell
        row['verdict'] = 'error'
        row['message'] = f'{type(error).__name__}: {error}'
        row['traceback'] = traceback.format_exc(limit=6)
    row['wall_s'] = round(time.monotonic() - start, 2)
    return row


def judge(row: dict, run, safety: dict, expect: dict) -> None:
    """Fill the row's detection, reaction and verdict from a run and its goals (see the module docstring)."""
    from .goals import fault_start, limp_home_entry, tcu_faults

    start = fault_start(run)
    row['fault_active'] = start is not None
    windows = [w for w in run.windows.values() if w['active_s']]
    if windows:
        row['fault_window_s'] = [min(min(w['active_s']) for w in windows), max(max(w['active_s']) for w in windows)]
    detected = tcu_faults(run)
    row['detected_fault_codes'] = [{'code': name, 'number': fault_code_number(name), 't_s': round(t, 3)}
                                   for t, name in detected]
    row['detection_time_s'] = safety['detection']['value']
    entry, mode = limp_home_entry(run)
    states = {values.get('state') for t, values in run.tcu if start is not None and t >= start}
    last = run.tcu[-1][1] if run.tcu else {}
    row['limp_home'] = mode
    row['reaction'] = {'limp_home': mode, 'limp_home_s': entry, 'safe_state': 'safe' in states,
                       'final_state': last.get('state'), 'final_gear': last.get('gear'),
                       'shifts_after_fault': _shifts_after(run, start), 'expected': expect.get('reaction', '')}
    row['safety'] = safety
    row['has_fault'] = bool(run.windows)
    decide(row, expect)


def _detections(row: dict) -> list:
    """(time, fault name) of each TCU fault code the row records, as ``goals.tcu_faults`` gives them."""
    return [(d['t_s'], d['code']) for d in row['detected_fault_codes']]


def decide(row: dict, expect: dict) -> None:
    """The row's verdict and message from its goals, detections and limp-home (see the module docstring)."""
    safety, mode = row['safety'], row['limp_home']
    detected = _detections(row)
    goals_ok = all(g['pass'] for name, g in safety.items() if name != 'detection')
    expected_code = expect.get('fault_code')
    expected_limp = expect.get('limp_home', 'none')
    problems = [f'{name} {g["value"]} beyond {g["limit"]} {g["unit"]}'.strip()
                for name, g in safety.items() if not g['pass'] and name != 'detection']
    if not row['has_fault'] and not expect.get('fault_code') and expect.get('reaction') == NO_FAULT_REACTION:
        problems += [f'TCU fault {name} at {t:.2f} s' for t, name in detected]
        row['verdict'] = 'fail' if problems else 'pass'      # the no_fault row: normal operation
        row['message'] = '; '.join(problems)
        return
    if not row['fault_active']:
        row['verdict'] = 'not_detected_ok' if goals_ok else 'fail'
        row['message'] = 'the fault\'s event did not happen in this manoeuvre' + (
            '' if goals_ok else ': ' + '; '.join(problems))
        return
    if expected_code is not None:
        if not safety['detection']['pass']:
            effect = row.get('first_effect_s')
            since = '' if effect is None else f' of its first effect at {effect:.2f} s'
            problems.append(f'{expected_code} not reported within {safety["detection"]["limit"]} s{since}'
                            + (f' (after {safety["detection"]["value"]:.3f} s)'
                               if safety['detection']['value'] not in (None, float('inf')) else ''))
        if mode != expected_limp:
            problems.append(f'limp-home {mode}, the table expects {expected_limp}')
        row['verdict'] = 'fail' if problems else 'pass'
    else:
        if not goals_ok:
            row['verdict'] = 'fail'
        else:
            row['verdict'] = 'not_detected_ok' if not detected else 'pass'
    row['message'] = '; '.join(problems)


def _shifts_after(run, start) -> int:
    if start is None:
        return 0
    count, phase = 0, 'none'
    for t, values in run.tcu:
        now = values.get('shift_phase', 'none')
        if t >= start and phase == 'none' and now not in ('none', ''):
            count += 1
        phase = now
    return count


# ------------------------------------------------------------------------------ the matrix
def cell_tasks(matrix: Matrix, out_dir: Path, goals_path, transport: str = 'dds') -> list[dict]:
    tasks = []
    for fault in matrix.faults:
        for maneuver in matrix.maneuvers:
            stem = f'{fault.name}__{maneuver.name}'
            tasks.append({'fault': fault.name, 'maneuver': maneuver.name, 'scenario': maneuver.scenario,
                          'end_time_s': maneuver.end_time_s,
                          'spec': fault.spec.to_dict() if fault.spec is not None else None,
                          'expect': fault.expect, 'recording': str(out_dir / 'runs' / f'{stem}.mcap'),
                          'figure': str(out_dir / 'figures' / f'{stem}.png'),
                          'goals': str(goals_path) if goals_path else None, 'transport': transport})
    return tasks


def run_matrix(matrix: Matrix, out_dir, jobs: int = 2, goals_path=None, progress=None, transport: str = 'dds') -> dict:
    """Run every cell (``jobs`` processes) over ``transport`` (``run_scenario``'s: the recordings are the
    same either way), return ``{'cells': [...], 'summary': {...}}``."""
    out_dir = Path(out_dir)
    (out_dir / 'runs').mkdir(parents=True, exist_ok=True)
    (out_dir / 'figures').mkdir(parents=True, exist_ok=True)
    tasks = cell_tasks(matrix, out_dir, goals_path, transport)
    start = time.monotonic()
    order = {(t['fault'], t['maneuver']): i for i, t in enumerate(tasks)}
    cells = []
    context = multiprocessing.get_context('spawn')
    with concurrent.futures.ProcessPoolExecutor(max_workers=max(1, jobs), mp_context=context) as pool:
        futures = [pool.submit(run_cell, task) for task in tasks]
        for future in concurrent.futures.as_completed(futures):
            cell = future.result()
            cells.append(cell)
            if progress is not None:
                progress(len(cells), len(tasks), cell)
        _time_from_first_effects(pool, cells, {f.name: f.expect for f in matrix.faults})
    cells.sort(key=lambda c: order[(c['fault'], c['maneuver'])])
    counts = {verdict: sum(1 for c in cells if c['verdict'] == verdict) for verdict in VERDICTS}
    summary = {'matrix': str(matrix.path), 'faults': len(matrix.faults), 'maneuvers': len(matrix.maneuvers),
               'cells': len(cells), 'counts': counts, 'jobs': jobs, 'wall_s': round(time.monotonic() - start, 1),
               'goals_failed': _goals_failed(cells)}
    return {'summary': summary, 'cells': cells,
            'maneuvers': [m.name for m in matrix.maneuvers], 'faults': [f.name for f in matrix.faults]}


def _time_from_first_effects(pool, cells, expects) -> None:
    """The detection goal of each cell with an expected fault code timed from the fault's first effect
    (``goals.first_departure``: the first step at which the run departs from its manoeuvre's ``no_fault``
    run), not from its start, and the cell judged again; ``first_effect_s`` in the cell. A latent fault --
    a sensor stuck at the value it reads anyway, a clutch not yet used -- cannot be detected before it has
    an effect. Without a ``no_fault`` run of the manoeuvre (``baseline: false``, ``--only``) the goal stays
    timed from the start."""
    from .goals import detection_goal, first_departure

    baselines = {c['maneuver']: c['recording'] for c in cells if c['fault'] == NO_FAULT and c['verdict'] != 'error'}
    todo = [c for c in cells if c['verdict'] != 'error' and c['has_fault'] and c['fault_active']
            and c['expected_fault_code'] and c['maneuver'] in baselines]
    futures = [pool.submit(first_departure, c['recording'], baselines[c['maneuver']], c['fault_window_s'][0])
               for c in todo]
    for cell, future in zip(todo, futures):
        try:
            effect = future.result()
        except Exception as error:                    # noqa: BLE001 -- a cell that fails is an error cell
            cell['verdict'], cell['message'] = 'error', f'first effect: {type(error).__name__}: {error}'
            continue
        cell['first_effect_s'] = None if effect is None else round(effect, 6)
        cell['safety']['detection'] = detection_goal(_detections(cell), cell['expected_fault_code'],
                                                     cell['fault_window_s'][0], cell['safety']['detection']['limit'],
                                                     effect)
        cell['detection_time_s'] = cell['safety']['detection']['value']
        decide(cell, expects[cell['fault']])


def _goals_failed(cells) -> dict:
    failed = {}
    for cell in cells:
        for name, goal in cell.get('safety', {}).items():
            if not goal['pass']:
                failed[name] = failed.get(name, 0) + 1
    return failed
