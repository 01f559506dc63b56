# Copyright 2026 The DCT SIL testbench authors
# SPDX-License-Identifier: Apache-2.0
"""Issue 11, "What was seen", the parts about files and exit codes: each case here failed on the code before
(an existing recording truncated by a run that fails before its first step, ``resim`` and ``export`` writing
over their own input, an existing file overwritten without a word, tracebacks for bad input, a full disk
reported as ``Broken pipe``, ``resim --calibration`` with a bad value exiting 1).

Every refusal is exit 2 with one line ``dct-sim COMMAND: ...`` naming what is wrong; a failed run is exit 1.
"""

import os
import struct
import subprocess
import sysconfig
import time
from pathlib import Path

import pytest
import yaml

from dct_scenarios.cli import main as cli
from dct_scenarios.outputs.guard import partial_path

from .conftest import SHORT_DRIVE, STANDIN_TCU_SPEC

DCT_SIM = Path(sysconfig.get_path('scripts')) / 'dct-sim'
OLD = b'an older recording the user keeps'


def one_line_error(capsys, command):
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith(f'dct-sim {command}: '), err
    assert 'Traceback' not in err[0]
    return err[0]


@pytest.fixture(scope='module')
def recording(tmp_path_factory):
    """A real recording of the short drive (stand-in TCU)."""
    from dct_scenarios.loop.runner import run_scenario

    from .standin_tcu import StandInTcu

    folder = tmp_path_factory.mktemp('recorded')
    scenario = folder / 'short_drive.yaml'
    scenario.write_text(SHORT_DRIVE)
    path = folder / 'short_drive.mcap'
    run_scenario(scenario, path, tcu_factory=StandInTcu)
    return path


# --------------------------------------------------------------------------------- outputs
@pytest.mark.parametrize('option, value', [('--profile', 'no_such_profile'), ('--mode', 'no_such_mode')])
def test_a_run_that_cannot_start_leaves_an_existing_recording_untouched(short_drive, tmp_path, capsys, option,
                                                                          value):
    out = tmp_path / 'kept.mcap'
    out.write_bytes(OLD)
    assert cli.main(['run', str(short_drive), '--out', str(out), '--force', option, value, '--quiet']) == 2
    assert value in one_line_error(capsys, 'run')
    assert out.read_bytes() == OLD and not partial_path(out).exists()      # refused before any node started


def test_an_existing_output_is_refused_without_force(short_drive, recording, tmp_path, capsys):
    out = tmp_path / 'kept.mcap'
    out.write_bytes(OLD)
    assert cli.main(['run', str(short_drive), '--out', str(out), '--tcu', STANDIN_TCU_SPEC, '--quiet']) == 2
    assert 'exists; give --force to replace it' in one_line_error(capsys, 'run')
    csv = tmp_path / 'kept.csv'
    csv.write_text('old')
    assert cli.main(['export', str(recording), '--csv', str(csv)]) == 2
    assert 'kept.csv: exists' in one_line_error(capsys, 'export')
    assert out.read_bytes() == OLD and csv.read_text() == 'old'
    assert cli.main(['export', str(recording), '--csv', str(csv), '--force']) == 0
    assert csv.read_text().startswith('time_s') and not partial_path(csv).exists()


def test_resim_and_export_never_write_over_their_input_by_any_path(recording, tmp_path, capsys):
    original = recording.read_bytes()
    link = tmp_path / 'link.mcap'
    link.symlink_to(recording)
    for args, command in ((['resim', str(recording), '--out', str(recording), '--profile', 'X'], 'resim'),
                          (['resim', str(recording), '--out', str(link), '--force'], 'resim'),
                          (['export', str(recording), '--csv', str(recording)], 'export'),
                          (['export', str(link), '--csv', str(recording), '--force'], 'export')):
        assert cli.main(args) == 2, args
        assert 'an input is never overwritten' in one_line_error(capsys, command)
    assert recording.read_bytes() == original


def test_plots_are_published_only_when_complete_and_never_over_an_existing_figure(recording, tmp_path, capsys):
    plots = tmp_path / 'plots'
    plots.mkdir()
    (plots / 'overview.png').write_bytes(b'my own figure')
    assert cli.main(['analyze', str(recording), '--plots', str(plots), '--max-shift-figures', '0']) == 2
    assert 'overview.png: exists; give --force' in one_line_error(capsys, 'analyze')
    assert sorted(p.name for p in plots.iterdir()) == ['overview.png']     # nothing of the refused run
    assert not partial_path(plots).exists()
    assert cli.main(['analyze', str(recording), '--plots', str(plots), '--max-shift-figures', '0', '--force']) == 0
    assert (plots / 'report.html').is_file() and (plots / 'overview.png').read_bytes() != b'my own figure'


def test_a_run_that_fails_after_the_recorder_started_keeps_the_target_and_a_readable_partial(short_drive, tmp_path):
    from mcap.reader import make_reader

    from dct_scenarios.loop.runner import RunError, run_scenario

    def broken_tcu(**kwargs):
        raise RuntimeError('the TCU under test does not start')

    out = tmp_path / 'kept.mcap'
    out.write_bytes(OLD)
    with pytest.raises(RunError, match='does not start'):
        run_scenario(short_drive, out, tcu_factory=broken_tcu)
    assert out.read_bytes() == OLD
    with open(partial_path(out), 'rb') as stream:                          # a finished MCAP file
        assert make_reader(stream, validate_crcs=True).get_summary() is not None


def test_sigkill_of_a_forced_run_leaves_the_older_recording_in_place(write_scenario, tmp_path):
    long_drive = write_scenario(SHORT_DRIVE.replace('end_time_s: 0.8', 'end_time_s: 3000.0'), 'long_drive')
    out = tmp_path / 'kept.mcap'
    out.write_bytes(OLD)
    child = subprocess.Popen([str(DCT_SIM), 'run', str(long_drive), '--tcu', STANDIN_TCU_SPEC, '--out', str(out),
                              '--force', '--quiet'], stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                             env=dict(os.environ))
    deadline = time.monotonic() + 60
    while not (partial_path(out).is_file() and partial_path(out).stat().st_size > 50_000):
        assert child.poll() is None and time.monotonic() < deadline, child.communicate()
        time.sleep(0.05)
    child.kill()
    child.communicate(timeout=30)
    assert out.read_bytes() == OLD


# ------------------------------------------------------------------------------ bad input
def test_bad_values_and_names_are_one_line_errors_not_tracebacks(tmp_path):
    for args, words in ((['demo', '--duration', 'nan'], "'nan' is not a number of seconds > 0"),
                        (['demo', '--duration', 'inf'], "'inf' is not a number of seconds > 0"),
                        (['run', 'x' * 100_000, '--quiet'], 'not a scenario name or file')):
        result = subprocess.run([str(DCT_SIM), *args], capture_output=True, text=True, timeout=120,
                                env=dict(os.environ))
        assert result.returncode == 2, (args[:2], result.stderr[-2000:])
        assert 'Traceback' not in result.stderr and words in result.stderr
        assert len(result.stderr) < 2000                                  # the 100 kB name is not printed


def test_files_that_are_not_what_they_should_be_are_refused_naming_the_byte_or_the_file(write_scenario, tmp_path,
                                                                                       capsys):
    latin1 = tmp_path / 'latin1.yaml'
    latin1.write_bytes(SHORT_DRIVE.replace('a short drive', 'Gr\u00f6\u00dfe').encode('latin-1'))
    assert cli.main(['run', str(latin1), '--quiet']) == 2
    assert 'not UTF-8 text (byte 0xf6 at offset' in one_line_error(capsys, 'run')
    table = write_scenario(SHORT_DRIVE.replace('  brake: 0.0', '  brake: {column: brake}') + 'table: t.csv\n',
                           'tabled')
    (tmp_path / 't.csv').write_bytes('time_s,brake\n0.0,0.0\n# \u00e9\n'.encode('latin-1'))
    assert cli.main(['run', str(table), '--quiet']) == 2
    assert 'not UTF-8 text (byte 0xe9 at offset 23)' in one_line_error(capsys, 'run')
    passwd = write_scenario(SHORT_DRIVE.replace('  brake: 0.0', '  brake: {column: brake}')
                            + 'table: ../../../../../../../../etc/passwd\n', 'passwd')
    assert cli.main(['run', str(passwd), '--quiet']) == 2
    message = one_line_error(capsys, 'run')
    assert 'not a scenario table' in message and 'root' not in message and '/bin/' not in message
    bomb = tmp_path / 'bomb.yaml'
    bomb.write_text(SHORT_DRIVE + 'x0: &a0 [lol, lol, lol, lol, lol, lol, lol, lol, lol, lol]\n' + ''.join(
        f'x{k}: &a{k} [' + ', '.join([f'*a{k - 1}'] * 10) + ']\n' for k in range(1, 9)))
    start = time.perf_counter()
    assert cli.main(['run', str(bomb), '--quiet']) == 2
    assert time.perf_counter() - start < 1.0
    assert 'an alias bomb?' in one_line_error(capsys, 'run')


def test_a_bad_calibration_value_in_resim_is_bad_input_not_a_failed_run(recording, tmp_path, capsys):
    from dct_tcu.logic.calibration import MAIN_FILE, config_directory

    folder = tmp_path / 'calibration'
    folder.mkdir()
    for source in config_directory().glob('*.yaml'):
        (folder / source.name).write_bytes(source.read_bytes())
    main = yaml.safe_load((folder / MAIN_FILE).read_text())
    main['clutch_model']['max_pressure_pa'] = 15.0                        # meant as bar
    (folder / MAIN_FILE).write_text(yaml.safe_dump(main))
    out = tmp_path / 'resim.mcap'
    assert cli.main(['resim', str(recording), '--out', str(out), '--calibration', str(folder / MAIN_FILE),
                     '--quiet']) == 2
    assert 'clutch_model.max_pressure_pa: value 15.0 is outside [100000.0, 10000000.0] Pa' in one_line_error(
        capsys, 'resim')
    assert not out.exists() and not partial_path(out).exists()


# ------------------------------------------------------------------ the file system says no
@pytest.fixture
def tiny_filesystem(tmp_path):
    """A 256 kB tmpfs (as root, ``mount`` works here), unmounted afterwards."""
    mount_point = tmp_path / 'tiny'
    mount_point.mkdir()
    result = subprocess.run(['mount', '-t', 'tmpfs', '-o', 'size=256k', 'tmpfs', str(mount_point)],
                            capture_output=True, text=True)
    if result.returncode != 0:
        pytest.skip(f'cannot mount a tmpfs here: {result.stderr.strip()}')
    try:
        yield mount_point
    finally:
        subprocess.run(['umount', '-l', str(mount_point)], check=False)


def test_a_full_disk_is_reported_as_such_by_the_recorder_not_as_a_broken_pipe(tiny_filesystem):
    from dct_scenarios.recording.recorder import McapRecorder, RecorderError

    recorder = McapRecorder(tiny_filesystem / 'full.mcap', compression='none', chunk_size=4096,
                            flush_period_s=0.01)
    channel = recorder.add_channel('/clock', 'rosgraph_msgs/msg/Clock')
    noise = os.urandom(4000)                                              # incompressible
    for k in range(1, 400):                                               # 1.6 MB into 256 kB
        recorder.write(channel, b'\x00\x01\x00\x00' + struct.pack('<iI', 0, k) + noise, k)
        time.sleep(0.0005)
    with pytest.raises(RecorderError) as error:
        recorder.close()
    assert 'No space left on device' in str(error.value) and 'Broken pipe' not in str(error.value)
    assert 'full.mcap.partial' in str(error.value) and not (tiny_filesystem / 'full.mcap').exists()


def test_a_full_disk_while_exporting_is_exit_1_saying_so_and_leaves_nothing_half_written(recording,
                                                                                        tiny_filesystem, capsys):
    big = tiny_filesystem / 'filler'
    with open(big, 'wb') as stream:                                      # leave about 8 kB free
        stream.write(b'\0' * (256 * 1024 - 8192))
    out = tiny_filesystem / 'out.csv'
    assert cli.main(['export', str(recording), '--csv', str(out)]) == 1
    assert 'No space left on device' in one_line_error(capsys, 'export')
    assert not out.exists() and not partial_path(out).exists()


def test_a_read_only_folder_and_a_denied_write_are_bad_input_saying_so(recording, tmp_path, capsys, monkeypatch):
    """EROFS with a real read-only bind mount; EACCES by a monkeypatched open (as root, permission bits do not
    stop a write, so the PermissionError the kernel would give a user is raised where the export opens)."""
    source, read_only = tmp_path / 'source', tmp_path / 'read_only'
    source.mkdir()
    read_only.mkdir()
    if subprocess.run(['mount', '--bind', str(source), str(read_only)], capture_output=True).returncode != 0:
        pytest.skip('cannot bind-mount here')
    try:
        subprocess.run(['mount', '-o', 'remount,bind,ro', str(read_only)], check=True, capture_output=True)
        assert cli.main(['export', str(recording), '--csv', str(read_only / 'x.csv')]) == 2
        assert 'Read-only file system' in one_line_error(capsys, 'export')
    finally:
        subprocess.run(['umount', '-l', str(read_only)], check=False)

    from dct_scenarios.analysis import export

    def denied(path, *args, **kwargs):
        raise PermissionError(13, 'Permission denied', str(path))

    monkeypatch.setattr(export, 'open', denied, raising=False)     # the export's own open of its file
    assert cli.main(['export', str(recording), '--csv', str(tmp_path / 'y.csv')]) == 2
    assert 'y.csv.partial: Permission denied' in one_line_error(capsys, 'export')


def test_the_exit_code_of_each_kind_of_error():
    assert cli.exit_code(OSError(28, 'No space left on device', 'x.mcap')) == (1, 'x.mcap: No space left on device')
    assert cli.exit_code(PermissionError(13, 'Permission denied', 'x.csv')) == (2, 'x.csv: Permission denied')
    assert cli.exit_code(KeyboardInterrupt()) == (130, 'interrupted')
    assert cli.exit_code(ZeroDivisionError('a bug')) is None               # a bug keeps its traceback


# ------------------------------------------- a failure part-way, for every command that writes a file
# Where no tmpfs can be mounted, a real ENOSPC comes from /dev/full: the .partial file a command writes is made
# a link to it beforehand (with --force, which lets a command start over a .partial left behind), so every
# write of the command's own writer fails as on a full disk. Other failures (an exception, Ctrl-C) are raised
# part-way by a monkeypatched writer that has already written part of its file.
def _partial_on_a_full_disk(target):
    partial_path(target).symlink_to('/dev/full')


def _half_written_then(error, path_argument=0):
    def writer(*args, **kwargs):
        path = Path(args[path_argument] if len(args) > path_argument else kwargs['fname'])
        path.write_bytes(b'half of the new file')
        raise error
    return writer


def test_run_onto_a_full_disk_is_exit_1_saying_so_and_keeps_the_older_recording(short_drive, tmp_path, capfd):
    out = tmp_path / 'kept.mcap'
    out.write_bytes(OLD)
    _partial_on_a_full_disk(out)
    assert cli.main(['run', str(short_drive), '--out', str(out), '--force', '--tcu', STANDIN_TCU_SPEC,
                     '--quiet']) == 1
    message = one_line_error(capfd, 'run')
    assert 'No space left on device' in message and 'Broken pipe' not in message
    assert out.read_bytes() == OLD


def test_an_interrupted_run_keeps_the_older_recording_and_finishes_its_own_as_partial(short_drive, tmp_path):
    from mcap.reader import make_reader

    from dct_scenarios.loop.runner import run_scenario

    from .standin_tcu import StandInTcu

    def ctrl_c(sim_s, _end_s, _wall_s):
        raise KeyboardInterrupt

    out = tmp_path / 'kept.mcap'
    out.write_bytes(OLD)
    summary = run_scenario(short_drive, out, tcu_factory=StandInTcu, progress=ctrl_c)
    assert summary.interrupted and summary.output == partial_path(out)
    assert out.read_bytes() == OLD
    with open(partial_path(out), 'rb') as stream:                          # finished: summary and footer
        assert make_reader(stream, validate_crcs=True).get_summary() is not None


@pytest.mark.parametrize('error, code, words', [
    (OSError(28, 'No space left on device'), 1, 'No space left on device'),
    (KeyboardInterrupt(), 130, 'interrupted'),
    (RuntimeError('the CSV writer broke'), None, 'the CSV writer broke')])
def test_an_export_that_fails_part_way_leaves_the_older_csv_and_no_half_file(recording, tmp_path, capsys,
                                                                            monkeypatch, error, code, words):
    from dct_scenarios.analysis import export

    format_rows, formatted = export._csv_text, []

    def half_written_then_error(rows):
        # on the writer's threads: two blocks of rows are written to the file, the third fails
        formatted.append(len(rows))
        if len(formatted) > 2:
            raise error
        return format_rows(rows)

    out = tmp_path / 'kept.csv'
    out.write_text('old')
    monkeypatch.setattr(export, 'ROWS_PER_BLOCK', 10)
    monkeypatch.setattr(export, '_csv_text', half_written_then_error)
    if code is None:                                                       # a bug: its traceback, nothing lost
        with pytest.raises(RuntimeError, match=words):
            cli.main(['export', str(recording), '--csv', str(out), '--force'])
    else:
        assert cli.main(['export', str(recording), '--csv', str(out), '--force']) == code
        assert words in one_line_error(capsys, 'export')
    assert len(formatted) >= 3 and out.read_text() == 'old' and not partial_path(out).exists()


def test_an_export_onto_a_full_disk_leaves_the_older_csv(recording, tmp_path, capsys):
    out = tmp_path / 'kept.csv'
    out.write_text('old')
    _partial_on_a_full_disk(out)
    assert cli.main(['export', str(recording), '--csv', str(out), '--force']) == 1
    assert 'No space left on device' in one_line_error(capsys, 'export')
    assert out.read_text() == 'old' and not partial_path(out).exists()


@pytest.mark.parametrize('error, code', [(OSError(28, 'No space left on device'), 1), (KeyboardInterrupt(), 130)])
def test_plots_that_fail_part_way_leave_the_folder_as_it_was(recording, tmp_path, capsys, monkeypatch, error,
                                                             code):
    from dct_scenarios.analysis import plots as plots_module
    from dct_scenarios.analysis import report

    plots = tmp_path / 'plots'
    plots.mkdir()
    (plots / 'overview.png').write_bytes(b'my own figure')
    monkeypatch.setattr(report, 'write_report', _half_written_then(error, path_argument=1))
    assert cli.main(['analyze', str(recording), '--plots', str(plots), '--max-shift-figures', '0', '--force']) == code
    one_line_error(capsys, 'analyze')
    assert sorted(p.name for p in plots.iterdir()) == ['overview.png']
    assert (plots / 'overview.png').read_bytes() == b'my own figure' and not partial_path(plots).exists()

    real = plots_module.write_comparison_plots

    def compare_then_fail(runs, out_dir, **kwargs):
        real(runs, out_dir, **kwargs)                                      # every figure rendered, then
        raise error
    monkeypatch.setattr(plots_module, 'write_comparison_plots', compare_then_fail)
    assert cli.main(['compare', str(recording), str(recording), '--plots', str(plots), '--force']) == code
    one_line_error(capsys, 'compare')
    assert sorted(p.name for p in plots.iterdir()) == ['overview.png'] and not partial_path(plots).exists()


def test_resim_keeps_the_scenario_files_of_an_earlier_resim_unless_forced(recording, tmp_path, capfd):
    # capfd, not capsys: the closed loop's executor needs the real stderr (faulthandler)
    kept = tmp_path / 'kept'
    kept.mkdir()
    (kept / 'short_drive_resim.yaml').write_text('my own notes')
    args = ['resim', str(recording), '--out', str(tmp_path / 'new.mcap'), '--scenario-dir', str(kept), '--quiet',
            '--tcu', STANDIN_TCU_SPEC]
    assert cli.main(args) == 2
    assert 'short_drive_resim.yaml: exists; give --force' in one_line_error(capfd, 'resim')
    assert [p.name for p in kept.iterdir()] == ['short_drive_resim.yaml'] and not (tmp_path / 'new.mcap').exists()
    assert cli.main(args + ['--force']) == 0
    assert 're-simulation of' in (kept / 'short_drive_resim.yaml').read_text()
    assert sorted(p.name for p in kept.iterdir()) == ['short_drive_resim.csv', 'short_drive_resim.yaml']


@pytest.mark.parametrize('args, named', [
    (['run', 'no_such_scenario', '--quiet'], "'no_such_scenario'"),
    (['run', '{short_drive}', '--wait', '5', '--quiet'], '--wait: only with --external-tcu'),
    (['run', '{short_drive}', '--quiet', '--bogus'], '--bogus'),
    (['analyze', '{missing}'], 'missing.mcap'),
    (['analyze', '{recording}', '--max-shift-figures', '-1'], "'-1'"),
    (['export', '{missing}', '--csv', '{tmp}/x.csv'], 'missing.mcap'),
    (['export', '{recording}'], '--csv'),
    (['compare', '{recording}', '{recording}', '--tolerance', 'nan'], 'nan'),
    (['compare', '{recording}', '{recording}', '--limit', 'no_such_metric:max=1'], 'no_such_metric'),
    (['resim', '{recording}', '--out', '{tmp}/r.mcap', '--profile', 'no_such_profile', '--quiet'],
     "'no_such_profile'"),
    (['replay', '{recording}', '--rate', 'fast'], "'fast'"),
    (['replay', '{missing}'], 'missing.mcap'),
    (['faults', '--jobs', '0'], 'value 0'),
    (['faults', '--matrix', '{missing}'], 'missing.mcap'),
    (['export-fmu', 'tcu', '--out', '{tmp}/x.zip'], 'x.zip'),
    (['bench', '--repeats', 'many'], "'many'"),
    (['bench', '--repeats', '0'], "'0' is not an integer >= 1"),
    (['bench', '--end-time', 'nan'], "'nan' is not a number of seconds > 0"),
    (['bench', '--end-time', '0'], "'0' is not a number of seconds > 0"),
    (['compare', '{recording}', '{recording}', '--tolerance', 'inf'], "'inf' is not a number of seconds >= 0"),
    (['demo', '--duration', 'nan'], "'nan'"),
    (['demo', '--bogus'], '--bogus'),
    (['list', 'extra'], 'extra')])
def test_every_command_refuses_a_bad_input_with_exit_2_and_one_line_naming_it(args, named, short_drive, recording,
                                                                               tmp_path, capsys):
    values = {'short_drive': short_drive, 'recording': recording, 'missing': tmp_path / 'missing.mcap',
              'tmp': tmp_path}
    args = [arg.format(**values) for arg in args]
    before = sorted(tmp_path.iterdir())
    try:
        code = cli.main(args)
    except SystemExit as exit_:                                          # argparse's own errors
        code = exit_.code
    assert code == 2, args
    assert named in one_line_error(capsys, args[0])
    assert sorted(tmp_path.iterdir()) == before                          # nothing written
