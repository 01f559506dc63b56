# Copyright 2026 The DCT SIL testbench authors
# SPDX-License-Identifier: Apache-2.0
"""Parameter files and inputs: bad values are refused with the field and the value named."""

from __future__ import annotations

import math

import pytest
import yaml

from dct_plant.model.parameters import ParameterError, default_parameter_text, load_parameters
from dct_plant.model.plant import DctPlant, InputError, PlantInputs


def write(tmp_path, document) -> str:
    path = tmp_path / 'plant.yaml'
    path.write_text(yaml.safe_dump(document))
    return str(path)


def default_document():
    return yaml.safe_load(default_parameter_text())


def test_default_set_is_the_papers_table_1():
    p = load_parameters()
    assert p.vehicle.mass_kg == 3000.0
    assert p.gearbox.gear_ratios == (3.14, 1.98, 1.37, 1.00, 0.76, 0.60)
    assert p.gearbox.final_drive_ratio == 3.07
    assert p.mount.block_inertia_kgm2 == 2.7
    assert p.input_shaft.stiffness_nm_per_rad == 4920.0
    # every value the paper does not give is marked as assumed in the file
    assert default_parameter_text().count('[assumed]') >= 15


@pytest.mark.parametrize('group, field, value, words', [
    ('vehicle', 'mass_kg', None, ['vehicle.mass_kg', 'missing']),
    ('vehicle', 'mass_kg', 'heavy', ['vehicle.mass_kg', "'heavy'"]),
    ('vehicle', 'mass_kg', -5.0, ['vehicle.mass_kg', '-5.0']),
    ('clutch1', 'friction_static', float('nan'), ['clutch1.friction_static', 'nan']),
    ('gearbox', 'gear_ratios', [3.14, 1.98], ['gearbox.gear_ratios', '6 forward']),
    ('engine', 'map_speeds_radps', [0.0, 52.36, 40.0] + [60.0 * i for i in range(1, 15)],
     ['engine.map_speeds_radps[2]', '40.0']),
    ('integrator', 'lock_refinement', 2.5, ['integrator.lock_refinement', '2.5']),
])
def test_a_bad_value_is_refused_naming_field_and_value(tmp_path, group, field, value, words):
    document = default_document()
    if value is None:
        del document[group][field]
    else:
        document[group][field] = value
    with pytest.raises(ParameterError) as error:
        load_parameters(write(tmp_path, document))
    for word in words:
        assert word in str(error.value)


def test_an_unknown_field_and_an_unreadable_file_are_refused(tmp_path):
    document = default_document()
    document['vehicle']['mass_lb'] = 6600
    with pytest.raises(ParameterError, match=r'vehicle\.mass_lb.*unknown'):
        load_parameters(write(tmp_path, document))
    with pytest.raises(ParameterError, match='cannot read'):
        load_parameters(tmp_path / 'absent.yaml')
    bad = tmp_path / 'bad.yaml'
    bad.write_text('vehicle: [unclosed\n')
    with pytest.raises(ParameterError, match='not valid YAML'):
        load_parameters(bad)


@pytest.mark.parametrize('field, value', [
    ('throttle', math.nan), ('throttle', 1.5), ('brake', -0.1), ('clutch1_pressure_pa', math.inf),
    ('clutch2_pressure_pa', 2.0e7), ('odd_gear_target', 2), ('even_gear_target', 7), ('grade_rad', 1.0),
])
def test_a_bad_input_is_refused_and_the_previous_inputs_stay(field, value):
    plant = DctPlant()
    good = PlantInputs(throttle=0.2, odd_gear_target=1)
    plant.set_inputs(good)
    bad = PlantInputs(throttle=0.2, odd_gear_target=1)
    setattr(bad, field, value)
    with pytest.raises(InputError) as error:
        plant.set_inputs(bad)
    assert field in str(error.value) and repr(value) in str(error.value)
    assert plant.inputs is good
    plant.advance(0.5)
    assert all(math.isfinite(v) for v in (plant.state().engine_speed_radps, plant.state().output_torque_nm))


def test_a_part_of_the_inputs_is_checked_on_its_own_from_any_object_with_those_fields():
    """The plant node checks each message as it arrives: the pedals' fields on the decoded pedals, the
    command's on the decoded command, naming the first bad field in the order of a whole check."""
    from types import SimpleNamespace

    plant = DctPlant()
    pedals = SimpleNamespace(throttle=0.3, brake=0.0, grade_rad=0.02)
    plant.check_input_fields(pedals, ('throttle', 'brake', 'grade_rad'))
    pedals.brake, pedals.grade_rad = 1.5, math.nan
    with pytest.raises(InputError, match=r'brake: value 1\.5 is outside'):
        plant.check_input_fields(pedals, ('throttle', 'brake', 'grade_rad'))
    plant.check_input_fields(pedals, ('throttle',))                  # only the fields asked for
    command = SimpleNamespace(clutch1_pressure_pa=1.0e5, clutch2_pressure_pa=0.0, torque_reduction_nm=0.0,
                              odd_gear_target=4, even_gear_target=2)
    with pytest.raises(InputError, match=r'odd_gear_target: value 4 is not one of'):
        plant.check_input_fields(command, ('clutch1_pressure_pa', 'clutch2_pressure_pa', 'torque_reduction_nm',
                                           'odd_gear_target', 'even_gear_target'))
