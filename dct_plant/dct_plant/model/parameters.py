"""Plant parameter set: typed, range-checked, loaded from YAML.

The default set is the paper's Table 1 (Kulkarni, Shim, Zhang 2007) completed with the values the paper
does not give; those are marked ``assumed`` in ``config/paper_table1.yaml`` with their reason. Every
field carries its SI unit and a physically sensible range, so a file with a missing, mistyped or
out-of-range value is refused with a message that names the dotted field path and the value.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Mapping

import yaml

DEFAULT_PARAMETER_FILE = 'paper_table1.yaml'


class ParameterError(ValueError):
    """A parameter file or value that cannot be used; the message names the field and the value."""


def _quantity(unit: str, low: float, high: float, *, low_open: bool = False) -> Any:
    return field(metadata={'unit': unit, 'low': low, 'high': high, 'low_open': low_open})


def _count(low: int, high: int) -> Any:
    return field(metadata={'unit': '1', 'low': low, 'high': high, 'integer': True})


def _table(unit: str, low: float, high: float) -> Any:
    return field(metadata={'unit': unit, 'low': low, 'high': high, 'table': True})


@dataclass(frozen=True)
class EngineParameters:
    """Engine crankshaft and its mean-value torque map (paper eqs 1, 9-10, 20-23)."""

    crank_inertia_kgm2: float = _quantity('kg m^2', 0.0, 5.0, low_open=True)
    map_speeds_radps: tuple[float, ...] = _table('rad/s', 0.0, 1200.0)
    map_throttles: tuple[float, ...] = _table('1', 0.0, 1.0)
    full_load_torque_nm: tuple[float, ...] = _table('N m', 0.0, 2000.0)
    drag_torque_nm: tuple[float, ...] = _table('N m', -500.0, 0.0)
    throttle_progression: tuple[float, ...] = _table('1', 0.0, 1.0)
    idle_speed_radps: float = _quantity('rad/s', 30.0, 200.0)
    idle_gain_per_radps: float = _quantity('1/(rad/s)', 0.0, 1.0)
    idle_integral_gain_per_rad: float = _quantity('1/rad', 0.0, 10.0)
    idle_max_throttle: float = _quantity('1', 0.0, 1.0)
    fuel_cut_speed_radps: float = _quantity('rad/s', 200.0, 1200.0)
    fuel_resume_speed_radps: float = _quantity('rad/s', 200.0, 1200.0)
    stall_speed_radps: float = _quantity('rad/s', 0.0, 100.0)


@dataclass(frozen=True)
class MountParameters:
    """Engine-transmission block on its mounts (paper eqs 7-8)."""

    block_inertia_kgm2: float = _quantity('kg m^2', 0.0, 100.0, low_open=True)
    stiffness_nm_per_rad: float = _quantity('N m/rad', 0.0, 1e7, low_open=True)
    damping_nms_per_rad: float = _quantity('N m s/rad', 0.0, 1e5)


@dataclass(frozen=True)
class ShaftParameters:
    """A torsional spring-damper shaft (paper eqs 11, 15, 21, 31)."""

    stiffness_nm_per_rad: float = _quantity('N m/rad', 0.0, 1e8, low_open=True)
    damping_nms_per_rad: float = _quantity('N m s/rad', 0.0, 1e5)


@dataclass(frozen=True)
class ClutchParameters:
    """One wet friction clutch (paper eqs 2-3, 25-28): T = C * mu(slip) * P while slipping."""

    capacity_constant_m3: float = _quantity('m^3', 0.0, 1.0, low_open=True)
    friction_static: float = _quantity('1', 0.0, 1.0, low_open=True)
    friction_at_high_slip: float = _quantity('1', 0.0, 1.0, low_open=True)
    friction_slip_scale_radps: float = _quantity('rad/s', 0.0, 1000.0, low_open=True)
    max_pressure_pa: float = _quantity('Pa', 0.0, 1e8, low_open=True)
    pressure_time_constant_s: float = _quantity('s', 0.0, 1.0)


@dataclass(frozen=True)
class SynchronizerParameters:
    """Cone synchronizers and shift sleeves (paper eq 4)."""

    cone_torque_nm: float = _quantity('N m', 0.0, 1000.0, low_open=True)
    travel_time_s: float = _quantity('s', 0.0, 2.0)
    release_time_s: float = _quantity('s', 0.0, 2.0)


@dataclass(frozen=True)
class GearboxParameters:
    """Gear ratios and the rotating masses of the layshaft box (paper eqs 14, 18-19, 30, 33; Table 1)."""

    gear_ratios: tuple[float, ...] = _table('1', 0.1, 10.0)
    reverse_ratio: float = _quantity('1', 0.1, 10.0)
    final_drive_ratio: float = _quantity('1', 0.5, 10.0)
    input_shaft_inertia_kgm2: float = _quantity('kg m^2', 0.0, 1.0, low_open=True)
    hollow_shaft_inertia_kgm2: float = _quantity('kg m^2', 0.0, 1.0, low_open=True)
    solid_shaft_inertia_kgm2: float = _quantity('kg m^2', 0.0, 1.0, low_open=True)
    odd_gears_inertia_kgm2: float = _quantity('kg m^2', 0.0, 1.0)
    even_gears_inertia_kgm2: float = _quantity('kg m^2', 0.0, 1.0)
    intermediate_shaft_inertia_kgm2: float = _quantity('kg m^2', 0.0, 1.0, low_open=True)
    final_drive_gears_inertia_kgm2: float = _quantity('kg m^2', 0.0, 1.0)
    differential_inertia_kgm2: float = _quantity('kg m^2', 0.0, 10.0)


@dataclass(frozen=True)
class VehicleParameters:
    """Vehicle, wheels, service brake and road load (paper eqs 5-6, 16-17)."""

    mass_kg: float = _quantity('kg', 0.0, 1e5, low_open=True)
    rolling_radius_m: float = _quantity('m', 0.05, 2.0)
    wheel_inertia_kgm2: float = _quantity('kg m^2', 0.0, 1000.0)
    drag_coefficient_n_per_mps2: float = _quantity('N/(m/s)^2', 0.0, 10.0)
    rolling_coefficient: float = _quantity('1', 0.0, 0.5)
    brake_torque_max_nm: float = _quantity('N m', 0.0, 1e6)
    gravity_mps2: float = _quantity('m/s^2', 9.0, 10.0)


@dataclass(frozen=True)
class IntegratorParameters:
    """Fixed physics step of the exponential integrator."""

    step_s: float = _quantity('s', 0.0, 0.05, low_open=True)
    lock_refinement: int = _count(1, 100)


@dataclass(frozen=True)
class PlantParameters:
    engine: EngineParameters
    mount: MountParameters
    input_shaft: ShaftParameters
    output_shaft: ShaftParameters
    clutch1: ClutchParameters
    clutch2: ClutchParameters
    synchronizer: SynchronizerParameters
    gearbox: GearboxParameters
    vehicle: VehicleParameters
    integrator: IntegratorParameters

    def replace(self, **changes: Mapping[str, Any]) -> 'PlantParameters':
        """Copy with some fields of some groups changed, e.g. ``replace(vehicle={'mass_kg': 2000.0})``."""
        groups = {}
        for group_name, group_changes in changes.items():
            if group_name not in _GROUPS:
                raise ParameterError(f'unknown parameter group {group_name!r}')
            merged = dataclasses.asdict(getattr(self, group_name))
            for key, value in group_changes.items():
                if key not in merged:
                    raise ParameterError(f'unknown parameter {group_name}.{key}')
                merged[key] = value
            groups[group_name] = merged
        document = {name: dataclasses.asdict(getattr(self, name)) for name in _GROUPS}
        document.update(groups)
        return parameters_from_dict(document)


_GROUPS = {f.name: f.type for f in dataclasses.fields(PlantParameters)}
_GROUP_CLASSES = {
    'engine': EngineParameters, 'mount': MountParameters, 'input_shaft': ShaftParameters,
    'output_shaft': ShaftParameters, 'clutch1': ClutchParameters, 'clutch2': ClutchParameters,
    'synchronizer': SynchronizerParameters, 'gearbox': GearboxParameters,
    'vehicle': VehicleParameters, 'integrator': IntegratorParameters,
}


def _number(path: str, value: Any) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise ParameterError(f'{path}: expected a number, got {value!r}')
    number = float(value)
    if not math.isfinite(number):
        raise ParameterError(f'{path}: expected a finite number, got {value!r}')
    return number


def _check_range(path: str, number: float, meta: Mapping[str, Any]) -> None:
    low, high, unit = meta['low'], meta['high'], meta['unit']
    too_low = number <= low if meta.get('low_open') else number < low
    if too_low or number > high:
        bracket = '(' if meta.get('low_open') else '['
        raise ParameterError(f'{path}: value {number!r} is outside {bracket}{low}, {high}] {unit}')


def _group_from_dict(name: str, cls: type, raw: Any) -> Any:
    if not isinstance(raw, Mapping):
        raise ParameterError(f'{name}: expected a mapping of parameters, got {raw!r}')
    known = {f.name: f for f in dataclasses.fields(cls)}
    unknown = sorted(set(raw) - set(known))
    if unknown:
        raise ParameterError(f'{name}.{unknown[0]}: unknown parameter (value {raw[unknown[0]]!r})')
    values = {}
    for fname, fdef in known.items():
        path = f'{name}.{fname}'
        if fname not in raw:
            raise ParameterError(f'{path}: missing')
        meta = fdef.metadata
        if meta.get('table'):
            seq = raw[fname]
            if isinstance(seq, (str, bytes)) or not isinstance(seq, (list, tuple)) or not seq:
                raise ParameterError(f'{path}: expected a non-empty list of numbers, got {seq!r}')
            numbers = tuple(_number(f'{path}[{i}]', v) for i, v in enumerate(seq))
            for i, number in enumerate(numbers):
                _check_range(f'{path}[{i}]', number, meta)
            values[fname] = numbers
        elif meta.get('integer'):
            value = raw[fname]
            if isinstance(value, bool) or not isinstance(value, int):
                raise ParameterError(f'{path}: expected a whole number, got {value!r}')
            _check_range(path, value, meta)
            values[fname] = value
        else:
            number = _number(path, raw[fname])
            _check_range(path, number, meta)
            values[fname] = number
    return cls(**values)


def _require_increasing(path: str, values: tuple[float, ...]) -> None:
    for i in range(1, len(values)):
        if values[i] <= values[i - 1]:
            raise ParameterError(f'{path}[{i}]: value {values[i]!r} does not increase on {values[i - 1]!r}')


def _require_length(path: str, values: tuple[float, ...], length: int, against: str) -> None:
    if len(values) != length:
        raise ParameterError(f'{path}: has {len(values)} values, {against} has {length}')


def _check_consistency(p: PlantParameters) -> None:
    e = p.engine
    _require_increasing('engine.map_speeds_radps', e.map_speeds_radps)
    _require_increasing('engine.map_throttles', e.map_throttles)
    n_speeds = len(e.map_speeds_radps)
    _require_length('engine.full_load_torque_nm', e.full_load_torque_nm, n_speeds, 'engine.map_speeds_radps')
    _require_length('engine.drag_torque_nm', e.drag_torque_nm, n_speeds, 'engine.map_speeds_radps')
    _require_length('engine.throttle_progression', e.throttle_progression, len(e.map_throttles),
                    'engine.map_throttles')
    if e.map_throttles[0] != 0.0 or e.map_throttles[-1] != 1.0:
        raise ParameterError(f'engine.map_throttles: must run from 0 to 1, got {list(e.map_throttles)!r}')
    if e.fuel_resume_speed_radps >= e.fuel_cut_speed_radps:
        raise ParameterError(
            f'engine.fuel_resume_speed_radps: value {e.fuel_resume_speed_radps!r} must be below '
            f'engine.fuel_cut_speed_radps {e.fuel_cut_speed_radps!r}')
    if len(p.gearbox.gear_ratios) != 6:
        raise ParameterError(f'gearbox.gear_ratios: expected 6 forward ratios, got {list(p.gearbox.gear_ratios)!r}')
    for name in ('clutch1', 'clutch2'):
        c = getattr(p, name)
        if c.friction_at_high_slip < c.friction_static:
            raise ParameterError(
                f'{name}.friction_at_high_slip: value {c.friction_at_high_slip!r} is below '
                f'{name}.friction_static {c.friction_static!r}; a falling mu(slip) makes slip unstable')


def parameters_from_dict(document: Any, source: str = '<dict>') -> PlantParameters:
    """Validate a nested mapping (as read from YAML) and build the parameter set."""
    if not isinstance(document, Mapping):
        raise ParameterError(f'{source}: expected a mapping of parameter groups, got {document!r}')
    unknown = sorted(set(document) - set(_GROUP_CLASSES))
    if unknown:
        raise ParameterError(f'{source}: unknown parameter group {unknown[0]!r}')
    groups = {}
    for name, cls in _GROUP_CLASSES.items():
        if name not in document:
            raise ParameterError(f'{name}: missing parameter group')
        groups[name] = _group_from_dict(name, cls, document[name])
    params = PlantParameters(**groups)
    _check_consistency(params)
    return params


def load_parameters(path: str | Path | None = None) -> PlantParameters:
    """Load a parameter file; with no path, the packaged default set (the paper's Table 1)."""
    if path is None:
        text = default_parameter_text()
        source = DEFAULT_PARAMETER_FILE
    else:
        source = str(path)
        try:
            text = Path(path).read_text(encoding='utf-8')
        except OSError as error:
            raise ParameterError(f'{source}: cannot read parameter file ({error.strerror})') from error
    try:
        document = yaml.safe_load(text)
    except yaml.YAMLError as error:
        raise ParameterError(f'{source}: not valid YAML ({error})') from error
    try:
        return parameters_from_dict(document, source)
    except ParameterError as error:
        raise ParameterError(f'{source}: {error}') from None


def default_parameter_text() -> str:
    """The text of the packaged default parameter file."""
    return (config_directory() / DEFAULT_PARAMETER_FILE).read_text(encoding='utf-8')


def config_directory() -> Path:
    """The parameter files: beside the package in a source tree, or under share/ after colcon build."""
    source_tree = Path(__file__).resolve().parents[2] / 'config'
    if (source_tree / DEFAULT_PARAMETER_FILE).is_file():
        return source_tree
    from ament_index_python.packages import PackageNotFoundError, get_package_share_directory
    try:
        share = Path(get_package_share_directory('dct_plant')) / 'config'
    except PackageNotFoundError as error:
        raise ParameterError('dct_plant: no config folder in the source tree or the ament index') from error
    return share
