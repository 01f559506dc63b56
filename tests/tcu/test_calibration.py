# Copyright 2026 The DCT SIL testbench authors
# SPDX-License-Identifier: Apache-2.0
"""Calibration files: the packaged set loads, every error names the file, the field and the value."""

from __future__ import annotations

import runpy
import shutil
from pathlib import Path

import pytest
import yaml

from dct_tcu.logic import Tcu
from dct_tcu.logic.calibration import CalibrationError, config_directory, load_calibration

CONFIG = config_directory()


def test_packaged_calibration_loads_with_every_named_profile():
    cal = load_calibration()
    assert set(cal.schedules) == {'comfort', 'sport'}
    assert set(cal.shift_profiles.upshift) == {'optimal', 'high', 'low', 'optimized'}
    assert set(cal.launch_profiles.launch) == {'aggressive', 'optimal', 'gentle', 'optimized'}
    assert cal.main.defaults.mode == 'comfort'


def _copy_config(tmp_path: Path) -> Path:
    for f in CONFIG.glob('*.yaml'):
        shutil.copy(f, tmp_path / f.name)
    return tmp_path


def _edit(path: Path, edit) -> None:
    data = yaml.safe_load(path.read_text())
    edit(data)
    path.write_text(yaml.safe_dump(data))


@pytest.mark.parametrize('file, edit, message', [
    ('tcu.yaml', lambda d: d['shift'].pop('fill_timeout_s'), 'tcu.yaml: shift.fill_timeout_s: missing'),
    ('tcu.yaml', lambda d: d['shift'].update(fill_timeout_s=-1.0),
     'tcu.yaml: shift.fill_timeout_s: value -1.0 is outside (0.0, 10.0] s'),
    ('tcu.yaml', lambda d: d['launch'].update(lock_count=2.5),
     'tcu.yaml: launch.lock_count: expected a whole number, got 2.5'),
    ('tcu.yaml', lambda d: d['clutch_model'].update(bogus=1), 'tcu.yaml: clutch_model.bogus: unknown field (value 1)'),
    ('tcu.yaml', lambda d: d['vehicle'].update(gear_ratios=[3.14, 1.98, 1.37]),
     'tcu.yaml: vehicle.gear_ratios: expected 6 forward ratios'),
    ('tcu.yaml', lambda d: d['defaults'].update(upshift_profile='wild'),
     "tcu.yaml: defaults.upshift_profile: value 'wild' is not one of ['high', 'low', 'optimal', 'optimized']"),
    ('tcu.yaml', lambda d: d['defaults'].update(mode='eco'), "tcu.yaml: defaults.mode: value 'eco' is not one of"),
    ('tcu.yaml', lambda d: d['thermal'].update(derate_temperature_c=500.0),
     'tcu.yaml: thermal.derate_temperature_c: value 500.0'),
    ('schedule_sport.yaml', lambda d: d['upshift']['1-2'].__setitem__(2, -3.0),
     'schedule_sport.yaml: upshift.1-2[2]: value -3.0 is outside [0.0, 100.0] m/s'),
    ('schedule_comfort.yaml', lambda d: d['downshift']['2-1'].__setitem__(5, 8.5),
     'schedule_comfort.yaml: downshift.2-1[5]: value 8.5 is not at least min_hysteresis_mps 1.0 below '
     'upshift.1-2[5] 8.9'),
    ('schedule_comfort.yaml', lambda d: d['upshift'].pop('3-4'), 'schedule_comfort.yaml: upshift.3-4: missing'),
    ('schedule_comfort.yaml', lambda d: d['upshift']['2-3'].__setitem__(0, 5.0),
     'schedule_comfort.yaml: upshift.2-3[0]: value 5.0 is not above upshift.1-2[0] 6.5'),
    ('schedule_comfort.yaml', lambda d: d.update(throttle=[0.0, 0.5, 0.4, 0.6, 0.8, 1.0]),
     'schedule_comfort.yaml: throttle[2]: value 0.4 does not increase on 0.5'),
    ('shift_profiles.yaml', lambda d: d['upshift']['low']['torque_phase']['falling'].__setitem__(4, 0.1),
     'shift_profiles.yaml: upshift.low.torque_phase.falling[4]: value 0.1 must end at 0'),
    ('shift_profiles.yaml', lambda d: d['upshift']['high']['torque_phase']['rising'].pop(),
     'shift_profiles.yaml: upshift.high.torque_phase.rising: has 4 values, torque_phase.counter has 5'),
    ('launch_profiles.yaml', lambda d: d['launch']['gentle'].update(kp_nm_per_radps='fast'),
     "launch_profiles.yaml: launch.gentle.kp_nm_per_radps: expected a number, got 'fast'"),
])
def test_errors_name_the_file_the_field_and_the_value(tmp_path, file, edit, message):
    folder = _copy_config(tmp_path)
    _edit(folder / file, edit)
    with pytest.raises(CalibrationError) as error:
        load_calibration(folder / 'tcu.yaml')
    assert message in str(error.value)


def test_unreadable_and_invalid_files_are_reported(tmp_path):
    with pytest.raises(CalibrationError, match='nothere.yaml: cannot read calibration file'):
        load_calibration(tmp_path / 'nothere.yaml')
    folder = _copy_config(tmp_path)
    (folder / 'schedule_sport.yaml').write_text('throttle: [0, 1\n')
    with pytest.raises(CalibrationError, match='schedule_sport.yaml: not valid YAML'):
        load_calibration(folder / 'tcu.yaml')


def test_replace_validates_and_tcu_selects_modes_and_profiles():
    cal = load_calibration()
    quick = cal.replace(shift={'fill_timeout_s': 0.1})
    assert quick.main.shift.fill_timeout_s == 0.1 and cal.main.shift.fill_timeout_s != 0.1
    with pytest.raises(CalibrationError, match='shift.fill_timeout_s: value 0.0 is outside'):
        cal.replace(shift={'fill_timeout_s': 0.0})
    with pytest.raises(CalibrationError, match='shift.nope: unknown field'):
        cal.replace(shift={'nope': 1.0})
    tcu = Tcu(cal, mode='sport', upshift_profile='high', launch_profile='gentle')
    status = tcu.status()
    assert (status.mode, status.upshift_profile, status.launch_profile) == ('sport', 'high', 'gentle')
    assert tcu.auto.schedule.name == 'sport'
    with pytest.raises(CalibrationError, match="mode: value 'eco' is not one of"):
        tcu.set_mode('eco')
    with pytest.raises(CalibrationError, match="launch_profile: value 'wild' is not one of"):
        tcu.set_profiles(launch='wild')


def test_setup_py_installs_every_calibration_file(monkeypatch):
    import setuptools
    captured = {}
    monkeypatch.setattr(setuptools, 'setup', lambda **kwargs: captured.update(kwargs))
    package = CONFIG.parent
    monkeypatch.chdir(package)
    runpy.run_path(str(package / 'setup.py'))
    installed = {Path(f).name for dest, files in captured['data_files'] if dest == 'share/dct_tcu/config'
                 for f in files}
    assert installed == {f.name for f in CONFIG.glob('*.yaml')}
    assert {'tcu.yaml', 'schedule_comfort.yaml', 'schedule_sport.yaml', 'shift_profiles.yaml',
            'launch_profiles.yaml'} <= installed
