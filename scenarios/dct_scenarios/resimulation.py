"""Re-simulation: the pedals of a recording drive a new closed loop, with another TCU calibration or build.

For regression tests of TCU software (``dct-sim resim``, then ``dct-sim compare``): the driver's inputs of
a recorded run -- throttle, brake, selector, paddles, and the road grade, as recorded on
``/dct/driver/pedals`` -- are played back to a new TCU on the same plant, from the same initial state, so
that any difference in the new recording comes from the TCU.

:func:`scenario_from_recording` turns a recording into an ordinary scenario file (YAML) with a CSV table
beside it, so the scenario node plays it like any other: one row per step where a pedal changed, stamped
with the plant state's stamp it answered, every channel held (``previous``) until the next row. The values
are those of the recorded ``sensor_msgs/Joy`` (float32, written in full precision), so the new pedals
messages carry the same numbers. The initial conditions (speed, gears, locked clutch), the end time and the
TCU profile and mode come from the recording's ``dct_run`` metadata (written by the runner), the initial
selector from the first recorded pedals. A grade over distance in the original scenario file (when it can
still be read) is kept over distance -- the hill stays where it is on the road if the new TCU drives
differently; otherwise the recorded grade is played over time.

A recording of a drive-cycle scenario (a speed trace followed by the driver model) is re-simulated **open
loop** on its recorded pedals: the new TCU sees the identical driver input, and no driver corrects the
speed any more.

With the same TCU and calibration the re-simulation reproduces the recording: the lockstep is a data
barrier, the pedals are the recorded ones, so every plant state and command is the same
(``tests/scenarios/test_resimulation.py`` checks every value of every step).
"""

from __future__ import annotations

import csv
import math
from pathlib import Path

import numpy as np
import yaml

from dct_msgs_py import rows

from .scenario import ScenarioError, load_scenario

RUN_METADATA = 'dct_run'
TABLE_COLUMNS = ('time_s', 'throttle', 'brake', 'grade_rad', 'selector', 'paddle_up', 'paddle_down')
# Plant parameters a scenario sets (Scenario.plant_parameters), and the one the runner sets from the graph.
SCENARIO_PLANT_PARAMETERS = ('initial_speed_mps', 'initial_odd_gear', 'initial_even_gear', 'initial_locked_clutch',
                             'end_time_s')
RUNNER_PLANT_PARAMETERS = ('wait_for_subscribers',)
SCENARIO_TCU_PARAMETERS = ('profile', 'mode')
CARRIED_TCU_PARAMETERS = ('calibration_file',)


class ResimulationError(ValueError):
    """A recording that cannot be re-simulated; the message names the file and what is missing."""


def _run_metadata(recording):
    run = recording.metadata.get(RUN_METADATA)
    if run is None:
        raise ResimulationError(f'{recording.path}: no {RUN_METADATA!r} metadata (a recording made by dct-sim run '
                                f'or runner.run_scenario has it): the initial conditions are unknown')
    return run


def _metadata_number(run, key, recording, kind=float):
    try:
        value = kind(run[key])
    except KeyError:
        raise ResimulationError(f'{recording.path}: {RUN_METADATA} metadata has no {key!r}') from None
    except ValueError:
        raise ResimulationError(f'{recording.path}: {RUN_METADATA} metadata {key}: value {run[key]!r} is not '
                                f'a {"whole number" if kind is int else "number"}') from None
    if kind is float and not math.isfinite(value):
        raise ResimulationError(f'{recording.path}: {RUN_METADATA} metadata {key}: value {run[key]!r} is not finite')
    return value


def recorded_tcu_parameters(recording) -> dict:
    """The TCU node parameters of the recorded run that a scenario does not carry (a calibration file)."""
    run = _run_metadata(recording)
    given = {key[len('tcu_'):]: value for key, value in run.items() if key.startswith('tcu_')}
    unknown = sorted(set(given) - set(SCENARIO_TCU_PARAMETERS) - set(CARRIED_TCU_PARAMETERS))
    if unknown:
        raise ResimulationError(f'{recording.path}: the run set the TCU parameter(s) {", ".join(unknown)}, which a '
                                f're-simulation cannot re-create (their types are not recorded)')
    return {key: given[key] for key in CARRIED_TCU_PARAMETERS if key in given}


def _initial_gear(odd, even, locked, recording):
    """The scenario's ``initial.gear`` for the recorded plant start (one gear meshed, or the locked one)."""
    if locked == 1 or (locked == 0 and even == 0):
        gear, other = odd, even
    else:
        gear, other = even, odd
    if other != 0:
        raise ResimulationError(f'{recording.path}: the plant started with gears {odd} and {even} both meshed and '
                                f'clutch {locked} locked; a scenario starts with one gear')
    return gear


def _selector_letters(recording, steps):
    """The selector letter of each of ``steps`` from the one-hot selector buttons of the pedals."""
    buttons = np.column_stack([recording.pedals[f'selector_{letter.lower()}'][steps]
                               for letter in rows.SELECTOR_POSITIONS])
    ones = (buttons == 1.0).sum(axis=1)
    if not (ones == 1).all():
        bad = int(np.nonzero(ones != 1)[0][0])
        raise ResimulationError(f'{recording.path}: pedals at t = {recording.t_s[steps[bad]]:.3f} s: selector '
                                f'buttons {buttons[bad].tolist()} are not one position')
    return [rows.SELECTOR_POSITIONS[i] for i in np.argmax(buttons == 1.0, axis=1)]


def _distance_grade(run):
    """The ``grade`` mapping of the original scenario file when its grade is over distance, else None."""
    try:
        original = yaml.safe_load(Path(run.get('scenario_file', '')).read_text(encoding='utf-8'))
    except (OSError, yaml.YAMLError):
        return None
    grade = original.get('grade') if isinstance(original, dict) else None
    if isinstance(grade, dict) and grade.get('over') == 'distance':
        return grade
    return None


def _seconds(ns: int) -> str:
    """Exact decimal seconds of integer nanoseconds (read back to the same ns by the scenario loader)."""
    return f'{ns // 1_000_000_000}.{ns % 1_000_000_000:09d}'


def _write_table(path, recording):
    """The pedals CSV: one row at the first answered step and one at each step where a pedal changed.
    Returns (the first selector letter, rows written)."""
    p = recording.pedals
    # a step without pedals (none recorded for it) had the previous ones held by the plant: so does the table
    steps = np.nonzero(~np.isnan(p['throttle']))[0]
    if len(steps) == 0:
        raise ResimulationError(f'{recording.path}: no pedals recorded: nothing to play back')
    columns = zip(recording.stamp_ns[steps].tolist(), p['throttle'][steps].tolist(), p['brake'][steps].tolist(),
                  p['grade_rad'][steps].tolist(), _selector_letters(recording, steps),
                  p['paddle_up'][steps].astype(int).tolist(), p['paddle_down'][steps].astype(int).tolist())
    written, last, first_selector = 0, None, None
    with open(path, 'w', newline='', encoding='utf-8') as stream:
        stream.write(f'# Pedals of {recording.path} (recorded /dct/driver/pedals), held until the next row.\n')
        writer = csv.writer(stream)
        writer.writerow(TABLE_COLUMNS)
        for stamp_ns, *values in columns:
            if first_selector is None:
                first_selector = values[3]
            if values != last:
                writer.writerow((_seconds(stamp_ns), *(repr(v) if isinstance(v, float) else v for v in values)))
                written += 1
                last = values
    return first_selector, written


def scenario_from_recording(recording, folder):
    """Write ``<folder>/<scenario>_resim.yaml`` and its ``.csv`` from a recording (a path or a
    :class:`~dct_scenarios.analysis.reader.Recording`) and return the loaded :class:`Scenario`.

    Raises :class:`ResimulationError` for a recording without ``dct_run`` metadata or pedals, or with a
    start or parameters a scenario cannot express, and ``RecordingError`` / ``FileNotFoundError`` from the
    reader.
    """
    if isinstance(recording, (str, Path)):
        from .analysis.reader import read_recording

        recording = read_recording(recording)
    run = _run_metadata(recording)
    plant = {key[len('plant_'):]: value for key, value in run.items() if key.startswith('plant_')}
    unknown = sorted(set(plant) - set(SCENARIO_PLANT_PARAMETERS) - set(RUNNER_PLANT_PARAMETERS))
    if unknown:
        raise ResimulationError(f'{recording.path}: the run set the plant parameter(s) '
                                + ', '.join(f'{k}={plant[k]}' for k in unknown)
                                + ', which a scenario cannot express')
    recorded_tcu_parameters(recording)              # refuse what cannot be re-created before writing anything
    speed = _metadata_number(run, 'plant_initial_speed_mps', recording)
    odd, even, locked = (_metadata_number(run, f'plant_initial_{k}', recording, int)
                         for k in ('odd_gear', 'even_gear', 'locked_clutch'))
    gear = _initial_gear(odd, even, locked, recording)
    end_s = _metadata_number(run, 'plant_end_time_s' if 'plant_end_time_s' in run else 'end_time_s', recording)

    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    name = f'{run.get("scenario", Path(recording.path).stem)}_resim'
    table = folder / f'{name}.csv'
    selector, table_rows = _write_table(table, recording)
    document = {
        'description': f're-simulation of {recording.path} (scenario {run.get("scenario", "?")}): its recorded '
                       f'pedals, open loop ({table_rows} table rows)',
        'end_time_s': end_s,
        **{f'tcu_{key}': run[f'tcu_{key}'] for key in SCENARIO_TCU_PARAMETERS if f'tcu_{key}' in run},
        'initial': {'speed_mps': speed, 'selector': selector, 'gear': gear},
        'table': table.name,
        'inputs': {'throttle': {'interpolation': 'previous', 'column': 'throttle'},
                   'brake': {'interpolation': 'previous', 'column': 'brake'},
                   'selector': {'interpolation': 'previous', 'column': 'selector'},
                   'paddle_up': {'interpolation': 'previous', 'column': 'paddle_up'},
                   'paddle_down': {'interpolation': 'previous', 'column': 'paddle_down'}},
        'grade': _distance_grade(run) or {'unit': 'rad', 'interpolation': 'previous', 'column': 'grade_rad'},
    }
    path = folder / f'{name}.yaml'
    path.write_text(yaml.safe_dump(document, sort_keys=False), encoding='utf-8')
    scenario = load_scenario(path)
    expected = {k: plant[k] for k in SCENARIO_PLANT_PARAMETERS if k in plant}
    got = {k: str(v) for k, v in scenario.plant_parameters().items() if k in expected}
    if got != expected:
        raise ResimulationError(f'{recording.path}: the plant start {expected} cannot be expressed by a scenario '
                                f'(it would give {got})')
    return scenario


def resimulate(recording, output, *, folder, tcu_factory=None, profile=None, mode=None, calibration_file=None,
               progress=None, log_level=None):
    """Re-simulate ``recording`` (path or Recording) into ``output`` with the scenario written to ``folder``:
    the recorded TCU profile, mode and calibration file unless ``profile``, ``mode`` or ``calibration_file``
    is given; the TCU from ``tcu_factory`` (default: the runner's). Returns the runner's ``RunSummary``."""
    from .runner import run_scenario

    if isinstance(recording, (str, Path)):
        from .analysis.reader import read_recording

        recording = read_recording(recording)
    if calibration_file is not None and not Path(calibration_file).is_file():
        raise ScenarioError(f'{calibration_file}: no such calibration file')
    scenario = scenario_from_recording(recording, folder)
    tcu_parameters = recorded_tcu_parameters(recording)
    if calibration_file is not None:
        tcu_parameters['calibration_file'] = str(Path(calibration_file).resolve())
    return run_scenario(scenario, output, tcu_factory=tcu_factory, profile=profile, mode=mode,
                        tcu_parameters=tcu_parameters, progress=progress, log_level=log_level)
