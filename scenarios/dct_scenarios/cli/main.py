# Copyright 2026 The DCT SIL testbench authors
# SPDX-License-Identifier: Apache-2.0
"""``dct-sim``: the command-line tool of the DCT software-in-the-loop testbench.

Every subcommand runs its nodes inside this one process, so the ROS environment
defaults set here keep all DDS traffic inside the process:

* ``ROS_AUTOMATIC_DISCOVERY_RANGE=OFF`` (nodes in one process still find each other),
* ``ROS_LOG_DIR`` under the repository's ``.ros_log/`` (or a temporary folder when
  the package is installed outside a source checkout),
* no ``ROS_STATIC_PEERS``.

They are set with ``os.environ.setdefault`` when this module is imported, before
anything imports rclpy; a value already exported by the caller is kept
(:func:`dct_scenarios.loop.environment.set_ros_env_defaults`, which each Dask worker of
``sweep`` and ``optimize`` applies too).

``replay`` is the exception: other processes (Foxglove bridge, a TCU under
development) are to see what it publishes, so it runs with discovery ``LOCALHOST``
unless the caller exported a range (:func:`replay_discovery_range`).

The work itself lives in :mod:`dct_scenarios.loop.plant_drive` (``demo``, ``bench``),
:mod:`dct_scenarios.scenario.loader` (``list``), :mod:`dct_scenarios.loop.runner` (``run``),
:mod:`dct_scenarios.analysis.resimulation` (``resim``) and :mod:`dct_scenarios.analysis` (``analyze``, ``export``,
``compare``: plain Python, no rclpy), :mod:`dct_scenarios.campaign` (``sweep``, ``optimize``,
``bench --campaign``; the parsers in :mod:`dct_scenarios.cli.campaign_commands`),
imported lazily inside the subcommand handlers so that this module imports without
them (and without rclpy).

Exit codes, the same for every command (:func:`exit_code` maps the errors to them, in this one place; the
command handlers raise): 0 done; 1 the run failed (a stalled lockstep, a node or TCU that cannot start, a full
disk, the recorder's writer failing; ``compare``: a limit of the gate crossed); 2 bad input (an argument,
path, file or value that cannot be used, an output that exists without ``--force`` or is one of the inputs,
parameter sets that do not fit together, a ``--calibration``, ``--parameters`` or ``--set`` that cannot
be used, a campaign or study file that cannot be used, a recording that cannot be read); 130 interrupted
(Ctrl-C or SIGTERM; a run's recording is finished all the same). Every error is one line, ``dct-sim COMMAND: ...``.

Outputs (``run --out``, ``resim --out``, ``export --csv``, ``--plots``) go through
:mod:`dct_scenarios.outputs.guard`: an input is never overwritten, an existing output only with ``--force``,
and a file is written as ``NAME.partial`` and renamed into place when finished. ``analyze`` and ``export``
read the intact part of a damaged recording and say so (a warning, the text output's first line,
``"integrity"`` in ``--json``); ``resim`` and ``replay`` refuse one (exit 2) unless ``--allow-damaged``.
"""

import os
import sys
import tempfile
from pathlib import Path

from dct_scenarios.loop.environment import set_ros_env_defaults  # imports no rclpy

# Before any import of rclpy, in this process or in a module imported later.
CALLER_DISCOVERY_RANGE = os.environ.get('ROS_AUTOMATIC_DISCOVERY_RANGE')
set_ros_env_defaults()


def replay_discovery_range(caller_value):
    """The discovery range of ``dct-sim replay``: the caller's own, else LOCALHOST (this machine only)."""
    return caller_value or 'LOCALHOST'

import argparse  # noqa: E402
import errno  # noqa: E402
import importlib  # noqa: E402

EXIT_DONE, EXIT_RUN_FAILED, EXIT_BAD_INPUT, EXIT_INTERRUPTED = 0, 1, 2, 130
# The errors that mean "this input cannot be used" (exit 2) and "the run failed" (exit 1), by module: an error
# of a module that was never imported cannot have been raised, so the mapping imports nothing (no rclpy).
BAD_INPUT_ERRORS = (
    ('dct_scenarios.scenario.loader', 'ScenarioError'), ('dct_plant.model.parameters', 'ParameterError'),
    ('dct_tcu.logic.calibration', 'CalibrationError'), ('dct_tcu.logic.profile_selection', 'TcuConfigurationError'),
    ('dct_plant.plant_node', 'PlantConfigurationError'), ('dct_scenarios.loop.preflight', 'PreflightError'),
    ('dct_scenarios.outputs.guard', 'OutputError'), ('dct_scenarios.analysis.compare', 'GateError'),
    ('dct_scenarios.analysis.resimulation', 'ResimulationError'), ('dct_scenarios.recording.reader', 'RecordingError'),
    ('dct_scenarios.replay.replay_node', 'ReplayConfigurationError'), ('dct_scenarios.cli.tcu_seat', 'SeatError'),
    ('dct_scenarios.loop.run_inputs', 'InputError'), ('dct_scenarios.campaign.spec', 'CampaignError'),
    ('dct_scenarios.campaign.optimize', 'StudyError'))
RUN_FAILED_ERRORS = (('dct_scenarios.loop.runner', 'RunError'), ('dct_scenarios.recording.recorder', 'RecorderError'))
NO_SPACE = (errno.ENOSPC, errno.EDQUOT, errno.EFBIG)
NOT_PERMITTED = (errno.EACCES, errno.EPERM, errno.EROFS)
MESSAGE_CHARS = 1000


def _loaded(names):
    return tuple(getattr(sys.modules[module], name) for module, name in names if module in sys.modules)


def exit_code(error: BaseException):
    """``(exit code, one-line message)`` of an error a command raised, or None for a bug (a traceback)."""
    if isinstance(error, KeyboardInterrupt):
        return EXIT_INTERRUPTED, 'interrupted'
    if isinstance(error, OSError) and error.errno is not None:
        where = f'{error.filename}: ' if error.filename else ''
        text = f'{where}{error.strerror or error}'
        if error.errno in NO_SPACE:
            return EXIT_RUN_FAILED, text
        if error.errno in NOT_PERMITTED or error.errno in (errno.ENOENT, errno.ENOTDIR, errno.EISDIR,
                                                           errno.ENAMETOOLONG):
            return EXIT_BAD_INPUT, text
        return EXIT_RUN_FAILED, text
    if isinstance(error, _loaded(BAD_INPUT_ERRORS)):
        return EXIT_BAD_INPUT, _one_line(error)
    if isinstance(error, _loaded(RUN_FAILED_ERRORS)):
        return EXIT_RUN_FAILED, _one_line(error)
    return None


def _one_line(error) -> str:
    text = ' '.join(str(error).split('\n')).strip() or type(error).__name__
    return text if len(text) <= MESSAGE_CHARS else text[:MESSAGE_CHARS - 1] + '\u2026'


def _plant_drive():
    """Import :mod:`dct_scenarios.loop.plant_drive` on demand."""
    try:
        plant_drive = importlib.import_module('dct_scenarios.loop.plant_drive')
    except ModuleNotFoundError as exc:
        if exc.name == 'dct_scenarios.loop.plant_drive':
            print('dct-sim: dct_scenarios.loop.plant_drive is not available in this install.',
                  file=sys.stderr)
            return None
        raise
    return plant_drive


def _cmd_demo(args):
    module = _plant_drive()
    if module is None:
        return 1
    # The options after ``demo`` are handed over unparsed (a list of strings).
    return int(module.run_wot_demo(list(args.options), parser_class=_OneLineErrors))


def _cmd_bench(args):
    if args.plant_only:
        module = _plant_drive()
        if module is None:
            return 1
        return int(module.bench_plant_only(as_json=args.json))
    if args.campaign:
        from dct_scenarios.campaign.throughput import main as campaign_bench

        return campaign_bench(as_json=args.json, repeats=args.repeats)
    from dct_scenarios.bench.throughput import main as bench_main

    return bench_main((['--json'] if args.json else []) + ['--repeats', str(args.repeats)]
                      + (['--end-time', str(args.end_time)] if args.end_time is not None else [])
                      + (['--against', args.against] if args.against else []))


def _cmd_list(args):
    from dct_scenarios.scenario.loader import list_scenarios

    for name in list_scenarios():
        print(name)
    return 0


class _Progress:
    """The progress line of ``dct-sim run``: a bar redrawn in place on a terminal, else a line every 2 s."""

    WIDTH = 24

    def __init__(self, stream=None):
        self.stream = stream or sys.stderr
        self.tty = self.stream.isatty()
        self._last_line = -1e9
        self._drawn = False

    def __call__(self, sim_s, end_s, wall_s):
        fraction = min(1.0, sim_s / end_s) if end_s > 0 else 1.0
        rtf = sim_s / wall_s if wall_s > 0 else float('inf')
        filled = round(fraction * self.WIDTH)
        text = (f'[{"#" * filled}{"." * (self.WIDTH - filled)}] {sim_s:7.2f} / {end_s:.2f} s simulated, '
                f'{rtf:5.1f}x real time')
        if self.tty:
            self.stream.write('\r' + text)
            self._drawn = True
        elif wall_s - self._last_line >= 2.0 or fraction >= 1.0:
            self.stream.write(text + '\n')
            self._last_line = wall_s
        self.stream.flush()

    def end(self):
        if self.tty and self._drawn:
            self.stream.write('\n')
            self.stream.flush()
            self._drawn = False


def _cmd_run(args):
    from dct_scenarios.cli.tcu_seat import seat_from_args
    from dct_scenarios.outputs.guard import check_output
    from dct_scenarios.recording.recorder import default_output
    from dct_scenarios.scenario.loader import load_scenario

    scenario = load_scenario(args.scenario)
    seat = seat_from_args(args)
    from dct_scenarios.loop.runner import run_scenario

    from dct_scenarios.loop.run_inputs import RunInputs, parse_setting

    inputs = RunInputs(args.calibration, args.parameters, tuple(parse_setting(text) for text in args.set))
    output = None
    if not args.no_record:
        given = [path for path in (scenario.path, scenario.table, scenario.trace_file, args.tcu_fmu, args.fmu_map,
                                   args.calibration, args.parameters) if path]
        output = check_output(args.out or default_output(scenario.name), inputs=given, force=args.force,
                              what='--out')
    if not seat.external:
        # Ctrl-C and SIGTERM end the run early; the runner finishes the recording and returns.
        return _closed_loop('run', args, lambda factory, **options: run_scenario(
            scenario, output, tcu_factory=seat.factory or factory, tcu_parameters=seat.parameters or None,
            profile=args.profile, mode=args.mode, transport=args.transport, inputs=inputs, **options))
    if args.transport != 'dds':
        print(f'dct-sim run: --transport {args.transport}: an external TCU is reached through the middleware; '
              'use --transport dds', file=sys.stderr)
        return 2
    previous = os.environ.get('ROS_AUTOMATIC_DISCOVERY_RANGE')
    os.environ['ROS_AUTOMATIC_DISCOVERY_RANGE'] = replay_discovery_range(CALLER_DISCOVERY_RANGE)
    print(f'dct-sim run: waiting up to {seat.wait_s:g} s for an external TCU on ROS_DOMAIN_ID '
          f'{os.environ.get("ROS_DOMAIN_ID", "0")} (ROS_AUTOMATIC_DISCOVERY_RANGE '
          f'{os.environ["ROS_AUTOMATIC_DISCOVERY_RANGE"]})', file=sys.stderr, flush=True)
    try:
        return _closed_loop('run', args, lambda _factory, **options: run_scenario(
            scenario, output, profile=args.profile, mode=args.mode, external_tcu=True,
            external_wait_s=seat.wait_s, inputs=inputs, **options))
    finally:
        if previous is None:
            os.environ.pop('ROS_AUTOMATIC_DISCOVERY_RANGE', None)
        else:
            os.environ['ROS_AUTOMATIC_DISCOVERY_RANGE'] = previous


def _closed_loop(command, args, start):
    """What ``run`` and ``resim`` share: the ``--tcu`` factory, the progress bar, the run and its summary.

    ``start(factory, progress=..., log_level=...)`` runs the closed loop and returns its RunSummary; 0, or 130
    when interrupted (errors go to :func:`exit_code`).
    """
    from dct_scenarios.loop.runner import load_factory

    factory = load_factory(args.tcu) if args.tcu else None
    progress = _Progress()
    try:
        summary = start(factory, progress=None if args.quiet else progress,
                        log_level='info' if args.verbose else 'warn')
    finally:
        progress.end()
    return _finish_run(command, summary, progress)


def _read_for_analysis(command, path, allow_damaged=True):
    """(recording, None) or (None, exit code 2) with the error printed on one line. A damaged recording is
    read (its intact part) with its warning printed, or refused when ``allow_damaged`` is false."""
    import warnings

    from dct_scenarios.recording.reader import DamagedRecordingWarning, RecordingError, read_recording

    try:
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter('always', DamagedRecordingWarning)
            recording = read_recording(path)
    except FileNotFoundError:
        print(f'dct-sim {command}: {path}: no such file', file=sys.stderr)
        return None, 2
    except OSError as error:
        print(f'dct-sim {command}: {path}: cannot be read ({error.strerror or error})', file=sys.stderr)
        return None, 2
    except RecordingError as error:
        print(f'dct-sim {command}: {error}', file=sys.stderr)
        return None, 2
    if not recording.integrity.ok and not allow_damaged:
        print(f'dct-sim {command}: {recording.integrity.summary()}: refused (--allow-damaged uses its intact '
              'part)', file=sys.stderr)
        for line in recording.integrity.lines()[1:]:
            print(f'dct-sim {command}: {line.strip()}', file=sys.stderr)
        return None, 2
    for warning in caught:
        print(f'dct-sim {command}: warning: {warning.message}', file=sys.stderr)
    return recording, None


def _say_damaged(recording, stream=None):
    """The plain statement on a text output that its results come from a damaged recording."""
    if not recording.integrity.ok:
        print(f'WARNING: results from the intact part of a DAMAGED recording: {recording.integrity.summary()}',
              file=stream or sys.stdout)


def _fmt(value, width=9):
    if value is None:
        return '-'.rjust(width)
    if isinstance(value, float):
        return f'{value:{width}.3f}'
    return str(value).rjust(width)


def _cmd_analyze(args):
    import json

    from dct_scenarios.analysis.metrics import LAUNCH_LOCKUP_TOLERANCE_S, analyze, with_tcu_launch_records
    from dct_scenarios.outputs.guard import check_folder

    if args.plots is not None:
        check_folder(args.plots, inputs=[args.file], what='--plots')
    recording, code = _read_for_analysis('analyze', args.file)
    if recording is None:
        return code
    summary, shifts = analyze(recording)
    events, unmatched = with_tcu_launch_records(shifts, recording.launch_records)
    if args.json:
        tcu_launches = {'count': len(recording.launch_records), 'match_tolerance_s': LAUNCH_LOCKUP_TOLERANCE_S,
                        'unmatched': [{'t_s': t_s, **record} for t_s, record in unmatched]}
        print(json.dumps({'summary': summary, 'shifts': events, 'tcu_launch_records': tcu_launches,
                          'integrity': recording.integrity.as_dict()}, indent=2))
        return _write_plots(args, recording, summary, shifts)
    _say_damaged(recording)
    print(f'{args.file}: {summary["sim_time_s"]:.2f} s simulated, {summary["distance_m"]:.1f} m, '
          f'max {summary["max_speed_mps"]:.2f} m/s, {summary["launch_count"]} launch(es), '
          f'{summary["shift_count"]} shift(s), energy residual {summary["energy_residual_j"]:.3g} J '
          f'(ratio {summary["energy_residual_ratio"]:.2e})')
    columns = (('kind', 'kind'), ('gears', None), ('start_s', 'start_s'), ('dur_s', 'duration_s'),
               ('torque_s', 'torque_phase_s'), ('inert_s', 'inertia_phase_s'), ('v0_mps', 'speed_at_start_mps'),
               ('thr0', 'throttle_at_start'), ('jerk', 'peak_jerk_mps3'), ('vdv', 'vdv_mps175'),
               ('hole', 'torque_hole_ratio'), ('oversh', 'overshoot_ratio'), ('flare', 'engine_flare_radps'),
               ('tieup_s', 'tie_up_s'), ('E_cl1_J', None), ('E_cl2_J', None), ('lock_s', 'time_to_lock_s'))
    print(' '.join(name.rjust(9) for name, _k in columns))
    for shift in shifts:
        cells = []
        for name, key in columns:
            if name == 'gears':
                cells.append(f'{shift["from_gear"]}->{shift["to_gear"]}'.rjust(9))
            elif name.startswith('E_cl'):
                cells.append(_fmt(shift['clutch_energy_j']['clutch' + name[4]]))
            else:
                cells.append(_fmt(shift[key]))
        print(' '.join(cells))
    _print_tcu_launches(events, unmatched, len(recording.launch_records), LAUNCH_LOCKUP_TOLERANCE_S)
    return _write_plots(args, recording, summary, shifts)


def _print_tcu_launches(events, unmatched, count, tolerance_s):
    """The analyze table's launches beside the TCU's launch records, in lock-up order; the launches without a
    record and the records without a launch have a row of their own."""
    from dct_scenarios.analysis.metrics import clutch_of

    print(f'TCU launch records (dct_tcu: launch): {count}; a record matches a launch of its gear locking up '
          f'within {tolerance_s:g} s')
    rows = []
    for event in events:
        if event['kind'] == 'launch':
            matched = event['tcu_lockup_s'] is not None
            rows.append((event['end_s'], f'0->{event["to_gear"]}', event['end_s'],
                         event['clutch_energy_j'][clutch_of(event['to_gear'])], event['tcu_lockup_s'],
                         event['tcu_energy_j'], event['tcu_profile'], 'matched' if matched else 'no record'))
    for _t_s, record in unmatched:
        rows.append((record['lockup_s'], f'0->{record["gear"]}', None, None, record['lockup_s'],
                     record['energy_j'], record['profile'], 'no launch'))
    if not rows:
        return
    print(' '.join(name.rjust(11) for name in ('gears', 'lock_s', 'E_J', 'tcu_lock_s', 'tcu_E_J', 'tcu_profile',
                                               'match')))
    for _order, *cells in sorted(rows, key=lambda row: row[0]):
        print(' '.join(_fmt(cell, 11) for cell in cells))


def _write_plots(args, recording, summary, shifts):
    """``analyze --plots DIR``: the figures and report.html into DIR; the files are listed (on stderr with
    --json, so that stdout stays one JSON document)."""
    if args.plots is None:
        return 0
    from dct_scenarios.analysis.plots import write_run_plots
    from dct_scenarios.analysis.report import write_report
    from dct_scenarios.outputs.guard import publish, rendering

    cap = {} if args.max_shift_figures is None else {'max_shift_figures': args.max_shift_figures}
    with rendering(args.plots, force=args.force) as scratch:
        figures = write_run_plots(recording, scratch, shifts, **cap)
        report = write_report(recording, scratch / 'report.html', summary, shifts, figures)
        files = publish([*figures, report], args.plots, inputs=[args.file], force=args.force)
    stream = sys.stderr if args.json else sys.stdout
    for path in files:
        print(path, file=stream)
    return 0


def _integer_from(minimum):
    """The ``type`` of an option that takes a whole number >= ``minimum``: else the argparse error naming it."""
    def integer(text):
        try:
            value = int(text)
        except ValueError:
            value = minimum - 1
        if value < minimum:
            raise argparse.ArgumentTypeError(f'{text[:60]!r} is not an integer >= {minimum}')
        return value
    return integer


_non_negative_int = _integer_from(0)


def _cmd_export(args):
    from dct_scenarios.analysis.export import export_csv
    from dct_scenarios.outputs.guard import check_output, replacing

    output = check_output(args.csv, inputs=[args.file], force=args.force, what='--csv')
    recording, code = _read_for_analysis('export', args.file)
    if recording is None:
        return code
    with replacing(output) as partial:
        rows_written = export_csv(recording, partial)
    if args.json:
        import json

        print(json.dumps({'csv': str(args.csv), 'rows': rows_written, 'integrity': recording.integrity.as_dict()},
                         indent=2))
        return 0
    _say_damaged(recording)
    print(f'{args.csv}: {rows_written} rows' + ('' if recording.integrity.ok else
                                               ' (steps of the damaged chunks missing)'))
    return 0


def _cmd_compare(args):
    import json

    from dct_scenarios.analysis import compare
    from dct_scenarios.analysis.metrics import analyze
    from dct_scenarios.outputs.guard import check_folder

    files = [args.baseline, *args.candidates]
    if args.plots:
        check_folder(args.plots, inputs=files, what='--plots')
    gate = compare.load_gate(args.gate) if args.gate else compare.Gate()
    for text in args.limit:
        gate = gate.with_limit(*compare.parse_limit(text))
    if args.unmatched is not None:
        gate.unmatched = args.unmatched
    if args.tolerance is not None:                 # a finite number >= 0 (_non_negative_seconds)
        gate.match_tolerance_s = args.tolerance
    files = [args.baseline, *args.candidates]
    recordings = []
    for path in files:
        recording, _code = _read_for_analysis('compare', path, allow_damaged=args.allow_damaged)
        if recording is None:
            return 2                       # 1 means a crossed gate here
        recordings.append(recording)
    integrity = {'ok': all(r.integrity.ok for r in recordings),
                 'files': [{'file': str(path), **r.integrity.as_dict()} for path, r in zip(files, recordings)]}
    results = [analyze(recording) for recording in recordings]
    report = compare.compare_runs((files[0], results[0]), list(zip(files[1:], results[1:])), gate)
    if args.plots:
        from dct_scenarios.analysis.compare_report import write_comparison_report
        from dct_scenarios.analysis.plots import write_comparison_plots
        from dct_scenarios.outputs.guard import publish, rendering

        labels = [Path(f).stem for f in files]
        if len(set(labels)) < len(labels):
            labels = files
        with rendering(args.plots, force=args.force) as scratch:
            figures = write_comparison_plots(list(zip(labels, recordings)), scratch,
                                             run_events=[shifts for _summary, shifts in results])
            page = write_comparison_report(report, scratch / 'report.html', figures, integrity)
            publish([*figures, page], args.plots, inputs=files, force=args.force)
        print(f'dct-sim compare: {len(figures)} figure(s) and {page.name} in {args.plots}', file=sys.stderr)
    if args.json:
        print(json.dumps({**report.as_dict(), 'integrity': integrity}, indent=2))
    else:
        for recording in recordings:
            _say_damaged(recording)
        print('\n'.join(report.lines()))
    return 0 if report.passed else 1


def _cmd_resim(args):
    from dct_scenarios.outputs.guard import check_output
    from dct_scenarios.analysis.resimulation import resimulate

    output = Path(args.out) if args.out else Path(args.file).with_name(Path(args.file).stem + '_resim.mcap')
    inputs = [args.file] + ([args.calibration] if args.calibration else [])
    output = check_output(output, inputs=inputs, force=args.force, what='--out')
    recording, _code = _read_for_analysis('resim', args.file, allow_damaged=args.allow_damaged)
    if recording is None:
        return 2
    if args.json:
        import json

        print(json.dumps({'source': str(args.file), 'integrity': recording.integrity.as_dict()}), flush=True)
    else:
        _say_damaged(recording)
    with tempfile.TemporaryDirectory(prefix='dct_resim_') as temporary:
        return _closed_loop('resim', args, lambda factory, **options: resimulate(
            recording, output, folder=args.scenario_dir or temporary, tcu_factory=factory, profile=args.profile,
            mode=args.mode, calibration_file=args.calibration, force=args.force, **options))


def _non_negative(text, what, zero=True):
    """A finite number >= 0 (> 0 unless ``zero``) from an option's text, or the argparse error naming it."""
    try:
        value = float(text)
    except ValueError:
        value = float('nan')
    if not (0.0 <= value if zero else 0.0 < value) or not value < float('inf'):
        raise argparse.ArgumentTypeError(f'{text[:60]!r} is not {what}')
    return value


def _replay_rate(text):
    """``--rate``: a number >= 0, or ``max`` (= 0, unpaced: as fast as the subscribers take the messages)."""
    if text.strip().lower() == 'max':
        return 0.0
    return _non_negative(text, "a number >= 0 or 'max'")


def _non_negative_seconds(text):
    return _non_negative(text, 'a number of seconds >= 0')


def _positive_seconds(text):
    return _non_negative(text, 'a number of seconds > 0', zero=False)


def _cmd_replay(args):
    from dct_scenarios.recording.reader import RecordingError
    from dct_scenarios.replay.replay_node import replay_recording
    from dct_scenarios.replay.schedule import open_recording

    if not Path(args.file).is_file():
        print(f'dct-sim replay: {args.file}: no such file', file=sys.stderr)
        return 2
    import warnings

    try:                                   # every chunk checked before anything is published
        with warnings.catch_warnings():
            warnings.simplefilter('ignore')
            open_recording(args.file, allow_damaged=args.allow_damaged)
    except (RecordingError, OSError) as error:
        print(f'dct-sim replay: {error}', file=sys.stderr)
        return 2
    previous = os.environ.get('ROS_AUTOMATIC_DISCOVERY_RANGE')
    os.environ['ROS_AUTOMATIC_DISCOVERY_RANGE'] = replay_discovery_range(CALLER_DISCOVERY_RANGE)
    try:
        tally = replay_recording(
            args.file, rate=args.rate, topics_wanted=args.topics, start_offset_s=args.start_offset,
            loop=args.loop, clock=args.clock, wait_for_subscribers=args.wait_for_subscribers,
            allow_damaged=args.allow_damaged,
            progress=None if args.quiet else lambda t: print(t.progress_line(), file=sys.stderr, flush=True),
            log_level='info' if args.verbose else 'warn')
    finally:
        if previous is None:
            os.environ.pop('ROS_AUTOMATIC_DISCOVERY_RANGE', None)
        else:
            os.environ['ROS_AUTOMATIC_DISCOVERY_RANGE'] = previous
    print('\n'.join(tally.lines(args.file, args.rate)))
    return 130 if tally.interrupted else 0


def _add_closed_loop_options(parser, whose, seat=False):
    """The options of a command that runs the closed loop: TCU profile, mode and node, progress, logs;
    with ``seat`` also a TCU FMU or an external TCU (:mod:`dct_scenarios.cli.tcu_seat`)."""
    parser.add_argument('--profile', metavar='NAME', help=f'TCU profile, instead of {whose}')
    parser.add_argument('--mode', metavar='NAME', help=f'TCU mode, instead of {whose}')
    if seat:
        from dct_scenarios.cli.tcu_seat import add_seat_options

        add_seat_options(parser)
    else:
        parser.add_argument('--tcu', metavar='MODULE:CLASS',
                            help='the TCU node (a module or a .py file, and a Node class or factory); default '
                                 'dct_tcu.tcu_node:TcuNode')
    parser.add_argument('--quiet', action='store_true', help='no progress line')
    parser.add_argument('--verbose', action='store_true', help="show the nodes' ROS log messages (INFO and up)")


def _add_force_option(parser, what):
    parser.add_argument('--force', action='store_true',
                        help=f'replace {what} if it exists (an input is never replaced)')


def _fuel_line(path):
    """Fuel and CO2 of a finished recording (the analysis's figures; README "Analysis", docs/campaigns.md)."""
    import warnings

    from dct_scenarios.analysis.fuel import fuel_summary
    from dct_scenarios.recording.reader import read_recording

    with warnings.catch_warnings():
        warnings.simplefilter('ignore')
        fuel = fuel_summary(read_recording(path))
    if fuel['fuel_kg'] is None:
        return '  fuel: the engine of the run is unknown'
    per_distance = (f'{fuel["fuel_l_per_100km"]:.2f} L/100 km, CO2 {fuel["co2_g_per_km"]:.0f} g/km'
                    if fuel['fuel_l_per_100km'] is not None else 'no distance driven')
    return f'  fuel {fuel["fuel_kg"] * 1000:.1f} g: {per_distance}'


def _finish_run(command, summary, progress):
    """Print a closed-loop run's summary; exit code 0, or 130 when it was interrupted."""
    progress.end()
    print('\n'.join(summary.lines()))
    if summary.output is not None and not summary.interrupted:
        print(_fuel_line(summary.output))
    if summary.interrupted:
        kept = '' if summary.output is None else (
            f'; the recording up to there is {summary.output} (a finished MCAP file; --out was left as it was)')
        print(f'dct-sim {command}: interrupted{kept}', file=sys.stderr)
        return 130
    return 0


class _OneLineErrors(argparse.ArgumentParser):
    """argparse with a bad argument reported like every other bad input: one line naming it, exit 2 (the
    usage is in ``--help``; argparse prints it before the error, over several lines)."""

    def error(self, message):
        self.exit(EXIT_BAD_INPUT, f'{self.prog}: {message} (see {self.prog} --help)\n')


def _version():
    from importlib import metadata

    return metadata.version('dct_scenarios')


class _VersionAction(argparse.Action):
    """``--version``, looked up only when asked for: importing ``importlib.metadata`` and reading the
    distribution cost about 45 ms at the start of every command."""

    def __init__(self, option_strings, dest=argparse.SUPPRESS, default=argparse.SUPPRESS, help=None):
        super().__init__(option_strings, dest=dest, default=default, nargs=0, help=help)

    def __call__(self, parser, namespace, values, option_string=None):
        print(f'dct-sim {_version()}')
        parser.exit(0)


def build_parser():
    parser = _OneLineErrors(
        prog='dct-sim',
        description='DCT software-in-the-loop testbench: run the simulated vehicle and '
                    'scenarios in one process (DDS discovery off by default).')
    parser.add_argument('--version', action=_VersionAction,
                        help="print the testbench's version (the packages' package.xml) and exit")
    sub = parser.add_subparsers(dest='command', metavar='COMMAND')
    sub.required = True

    demo = sub.add_parser(
        'demo', help='wide-open-throttle launch demo of the plant',
        description='Wide-open-throttle launch demo of the plant. Any further arguments '
                    'are passed unparsed to dct_scenarios.loop.plant_drive.run_wot_demo.')
    # Its options are plant_drive's own parser's (named here, imported only when the demo runs).
    demo.set_defaults(func=_cmd_demo, passthrough=True,
                      passthrough_parser='dct_scenarios.loop.plant_drive:demo_parser')

    bench = sub.add_parser(
        'bench', help='measure simulation throughput',
        description='Measure, side by side: the physics core alone (plant_rtf), the bare messaging limit of '
                    'the closed loop (messaging_limit_rtf), the full closed loop on WLTC class 3b with the '
                    'recorder (sil_rtf, sil_to_limit_ratio), where its steps go over DDS and over the loopback '
                    '(step_breakdown_us, step_breakdown_loopback_us), its peak memory and its cost over three '
                    'cycle lengths (scaling). About 15 minutes with 3 repeats on an idle 2-core machine '
                    '(--against about doubles it).')
    bench.add_argument('--campaign', action='store_true',
                       help='the same 16-run campaign on 1 Dask worker and on one per core: runs per minute, '
                            'campaign_speedup, peak memory, dispatch overhead (about 5 minutes)')
    bench.add_argument('--plant-only', action='store_true',
                       help='only the physics core alone, without ROS (about 15 s)')
    bench.add_argument('--repeats', type=_integer_from(1), default=3, metavar='N',
                       help='runs of each measurement; the medians are reported (default 3)')
    bench.add_argument('--end-time', type=_positive_seconds, metavar='S',
                       help='run the cycle only to S s of simulated time (default: all of it, 1800 s)')
    bench.add_argument('--against', metavar='REV',
                       help='also measure git revision REV (a commit, tag or branch) with its own code in a '
                            'temporary worktree, its runs alternating with the current code\'s; both and their '
                            'ratios are reported ("against" in the JSON)')
    bench.add_argument('--json', action='store_true', help='print the result as JSON')
    bench.set_defaults(func=_cmd_bench)

    from dct_scenarios.cli.tcu_seat import add_export_parser

    add_export_parser(sub)

    listing = sub.add_parser('list', help='list the scenario names, one a line',
                             description='Print the names of the shipped scenarios, one a line.')
    listing.set_defaults(func=_cmd_list)

    run = sub.add_parser(
        'run', help='run a scenario closed loop and record it to MCAP',
        description='Run a scenario closed loop (plant, scenario driver, TCU, recorder in this process, '
                    'lockstep) to its end time, recording every topic to MCAP.')
    run.add_argument('scenario', metavar='SCENARIO', help="a name from 'dct-sim list' or a scenario .yaml file")
    run.add_argument('--out', metavar='FILE.mcap', help='the recording (default runs/<scenario>.mcap)')
    _add_closed_loop_options(run, "the scenario's", seat=True)
    run.add_argument('--no-record', action='store_true', help='run without writing a recording')
    run.add_argument('--transport', choices=('dds', 'loopback'), default='dds',
                     help="how the nodes' messages travel: 'dds' through the middleware (default), 'loopback' "
                          'handed from publisher to subscriber in this process without it (the same nodes and '
                          'bytes, faster; nothing visible to other processes)')
    _add_force_option(run, 'the recording')
    run.add_argument('--calibration', metavar='FILE.yaml',
                     help='TCU calibration: a main file of the tcu.yaml layout (the files it names beside it)')
    run.add_argument('--parameters', metavar='FILE.yaml',
                     help='plant parameters: a file of the dct_plant/config/paper_table1.yaml layout')
    run.add_argument('--set', metavar='TARGET.PATH=VALUE', action='append', default=[],
                     help='one calibration or plant value, e.g. tcu.shift_profiles.upshift.optimal.release_level=1.2 '
                          'or plant.vehicle.mass_kg=2000 (repeatable; docs/campaigns.md)')
    run.set_defaults(func=_cmd_run)

    analyze = sub.add_parser(
        'analyze', help='detect launches and shifts in a recording and print their metrics',
        description='Read an MCAP recording, detect every launch, upshift and downshift and print the '
                    'shift-quality metrics and a run summary (definitions in docs/analysis.md).')
    analyze.add_argument('file', metavar='FILE.mcap')
    analyze.add_argument('--json', action='store_true',
                         help='print {"summary": {...}, "shifts": [...], "tcu_launch_records": {...}} as JSON')
    analyze.add_argument('--plots', metavar='DIR',
                         help='also write PNG figures (overview, each launch and shift, summary) and a '
                              'self-contained report.html into DIR (created); the files are listed')
    analyze.add_argument('--max-shift-figures', metavar='N', type=_non_negative_int,
                         help='with --plots: figures for the first N events of each kind (launch, upshift, '
                              'downshift) only; the summary figure and the report cover all (default 12)')
    _add_force_option(analyze, 'figures and report.html in --plots DIR')
    analyze.set_defaults(func=_cmd_analyze)

    export = sub.add_parser('export', help='export a recording as CSV, one row per control step',
                            description='Write one CSV row per control step, units in the column names.')
    export.add_argument('file', metavar='FILE.mcap')
    export.add_argument('--csv', metavar='OUT.csv', required=True, help='the CSV file to write')
    export.add_argument('--json', action='store_true',
                        help='print {"csv": ..., "rows": N, "integrity": {...}} as JSON')
    _add_force_option(export, 'the CSV file')
    export.set_defaults(func=_cmd_export)

    compare = sub.add_parser(
        'compare', help='compare runs with a baseline: metric deltas per shift, a regression gate',
        description='Analyse a baseline and candidate recordings, match their events (same kind and gears, in '
                    'order, nearest start within the tolerance), print the metric deltas per event and of the '
                    'summary, and check the limits of a gate. Exit codes: 0 every limit kept, 1 a limit '
                    'crossed, 2 a usage error, a bad gate file or a recording that cannot be read or is damaged (a '
                    'chunk CRC that does not match, a truncated file; --allow-damaged compares its intact part).')
    compare.add_argument('baseline', metavar='BASELINE.mcap')
    compare.add_argument('candidates', metavar='CANDIDATE.mcap', nargs='+')
    compare.add_argument('--gate', metavar='FILE.yaml',
                         help='limits per metric, e.g. "peak_jerk_mps3: {max_increase: 2.0}", '
                              '"shift_count: {max_change: 0}", "unmatched: fail" (docs/compare.md)')
    compare.add_argument('--limit', metavar='METRIC:KIND=VALUE', action='append', default=[],
                         help='a limit, added to those of --gate (repeatable), e.g. '
                              'overshoot_ratio:max_increase_ratio=0.1; kinds: max, min, max_increase, '
                              'max_decrease, max_change and their _ratio variants')
    compare.add_argument('--unmatched', choices=('fail', 'ignore'),
                         help="a missing or added event fails the gate ('fail') or is only reported")
    compare.add_argument('--tolerance', metavar='S', type=_non_negative_seconds,
                         help='largest start-time difference of matched events (default 1 s, or the gate file\'s '
                              'match_tolerance_s)')
    compare.add_argument('--json', action='store_true', help='print the result as JSON')
    compare.add_argument('--plots', metavar='DIR',
                         help='write overlay figures of the runs and a self-contained report.html into DIR')
    compare.add_argument('--allow-damaged', action='store_true',
                         help='compare the intact part of a damaged recording (a chunk CRC that does not match, a '
                              'truncated file) instead of refusing it with exit 2; the output says so')
    _add_force_option(compare, 'figures in --plots DIR')
    compare.set_defaults(func=_cmd_compare)

    resim = sub.add_parser(
        'resim', help='re-simulate a recording: its pedals drive a new closed loop (another TCU or calibration)',
        description='Play the recorded pedals (throttle, brake, selector, paddles, grade) of a recording to a '
                    'new closed loop from the same initial state, with another TCU profile, mode, calibration '
                    'or build, and record it. A drive-cycle recording is re-simulated open loop on its recorded '
                    'pedals (identical driver input, no driver model). Exit codes: 0 done, 1 the run failed, '
                    '2 a recording or file that cannot be used (a damaged recording unless --allow-damaged).')
    resim.add_argument('file', metavar='FILE.mcap', help='the recording to re-simulate')
    resim.add_argument('--out', metavar='NEW.mcap', help='the new recording (default FILE_resim.mcap beside FILE)')
    _add_closed_loop_options(resim, "the recorded run's")
    resim.add_argument('--calibration', metavar='FILE.yaml',
                       help="TCU calibration file (tcu.yaml layout), instead of the recorded run's")
    resim.add_argument('--allow-damaged', action='store_true',
                       help='re-simulate from the intact part of a damaged recording (its lost pedals are '
                            'interpolated over) instead of refusing it with exit 2')
    resim.add_argument('--json', action='store_true',
                       help='print {"source": FILE, "integrity": {...}} as JSON first (one line)')
    resim.add_argument('--scenario-dir', metavar='DIR',
                       help='keep the scenario written from the recording (YAML + CSV) in DIR (default: a '
                            'temporary folder)')
    _add_force_option(resim, 'the new recording (and the scenario files in --scenario-dir)')
    resim.set_defaults(func=_cmd_resim)

    replay = sub.add_parser(
        'replay', help='publish a recording again, paced by its simulated time (as ros2 bag play)',
        description='Publish the recorded topics of an MCAP file again with /clock, for Foxglove, another '
                    'tool or a TCU under development (discovery LOCALHOST unless ROS_AUTOMATIC_DISCOVERY_RANGE '
                    'is exported). Every chunk is checked first. Exit codes: 0 done, 1 the replay failed, 2 no such '
                    'file or a file that is not a replayable recording (damaged, not MCAP...), 130 interrupted.')
    replay.add_argument('file', metavar='FILE.mcap')
    replay.add_argument('--rate', type=_replay_rate, default=1.0, metavar='X',
                        help="simulated seconds per wall second (default 1); 0 or 'max': unpaced, as fast as "
                             'the subscribers take the messages (KEEP_ALL)')
    replay.add_argument('--topics', nargs='+', metavar='T', help='replay only these topics (default all)')
    replay.add_argument('--start-offset', type=_non_negative_seconds, default=0.0, metavar='S',
                        help='skip the first S seconds of simulated time')
    replay.add_argument('--loop', action='store_true', help='start again after the end, until Ctrl-C')
    replay.add_argument('--clock', action=argparse.BooleanOptionalAction, default=True,
                        help='publish /clock (the recorded one, or one made from the stamps); default on')
    replay.add_argument('--wait-for-subscribers', type=_non_negative_int, default=0, metavar='N',
                        help='start once every replayed topic has N matched subscriptions (default 0)')
    replay.add_argument('--allow-damaged', action='store_true',
                        help='replay a recording with damaged chunks, skipping them (default: refuse it, exit 2); '
                             'a cut end is always replayed up to its last complete chunk')
    replay.add_argument('--quiet', action='store_true', help='no progress line')
    replay.add_argument('--verbose', action='store_true', help="show the node's ROS log messages (INFO and up)")
    replay.set_defaults(func=_cmd_replay)

    from dct_scenarios.safety.command import add_parser as add_faults_parser
    add_faults_parser(sub)
    from dct_scenarios.cli.campaign_commands import add_parsers as add_campaign_parsers
    add_campaign_parsers(sub)
    return parser


def main(argv=None):
    parser = build_parser()
    args, extra = parser.parse_known_args(argv)
    if extra and not getattr(args, 'passthrough', False):
        print(f'dct-sim {args.command}: ' + _one_line(f'unrecognized arguments: {" ".join(extra)} (see dct-sim '
                                                     f'{args.command} --help)'), file=sys.stderr)
        return EXIT_BAD_INPUT
    args.options = extra
    try:
        return args.func(args)
    except BaseException as error:         # noqa: BLE001 -- mapped to an exit code in one place
        mapped = exit_code(error)
        if mapped is None:
            raise                          # a bug: its traceback
        code, text = mapped
        print(f'dct-sim {args.command}: {text}', file=sys.stderr)
        return code


if __name__ == '__main__':
    sys.exit(main())
