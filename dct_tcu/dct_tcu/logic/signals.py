"""What the TCU senses and what it commands, as plain dataclasses (SI units).

``TcuInputs`` holds only what a real TCU can measure or read from the vehicle bus: the engine ECU's speed
and torque, the two input-shaft speed sensors (hollow/odd, solid/even), the output-shaft and wheel speed
sensors, the four shift-sleeve position sensors, the two clutch pressure sensors and the driver's controls.
It deliberately has no plant truth such as the clutch lock state: lock-up is detected from speeds.

The message contract (``dct_msgs_py``) can fill the same dataclass from ``/dct/plant/state`` plus
``/dct/driver/pedals``; ``from_plant_state`` does it from the plant core's ``PlantState`` for tests and
batch runs. Every field is a float, an int, a bool, a str or a tuple of four floats, and has a default, so a
converter can set them by name. ``problems()`` names the fields that break a validity rule;
``is_valid()``, the TCU's per-step check, answers the same from the same rules without building messages.

``TcuOutput`` is the command of one step; its fields match ``dct_msgs_py.conversions.TcuCommand`` and the
plant's ``PlantInputs`` field for field (``clutch1_pressure_pa`` ... ``torque_reduction_nm``).
"""

from __future__ import annotations

import math
import sys
from dataclasses import dataclass, fields

from .gears import engaged_gears

SELECTOR_POSITIONS = ('P', 'R', 'N', 'D', 'M')


@dataclass
class TcuInputs:
    """One sample of everything the TCU reads (one control step)."""

    time_s: float = 0.0                        # sample time of the speed/pressure sensors (s)
    engine_speed_radps: float = 0.0            # crankshaft speed from the engine ECU
    engine_torque_nm: float = 0.0              # actual engine torque from the ECU (after any TCU reduction)
    odd_shaft_speed_radps: float = 0.0         # hollow input shaft (gears 1 3 5, clutch CL1)
    even_shaft_speed_radps: float = 0.0        # solid input shaft (gears 2 4 6 R, clutch CL2)
    output_speed_radps: float = 0.0            # transmission output, axle frame (wheel speed when rigid)
    wheel_speed_radps: float = 0.0             # driven-wheel speed (ABS sensors)
    vehicle_speed_mps: float = 0.0             # vehicle speed from the bus (informative; the TCU uses output speed)
    # Sleeve position sensors SYN13, SYN24, SYN5R, SYN6: -1 .. +1, +-0.5 while synchronizing.
    sleeve_positions: tuple[float, float, float, float] = (0.0, 0.0, 0.0, 0.0)
    clutch1_pressure_pa: float = 0.0           # applied pressure sensors
    clutch2_pressure_pa: float = 0.0
    throttle: float = 0.0                      # accelerator pedal 0..1
    brake: float = 0.0                         # brake pedal 0..1
    selector: str = 'D'                        # P R N D M
    paddle_up: bool = False                    # levels; the TCU acts on rising edges
    paddle_down: bool = False
    pedals_time_s: float | None = None         # time the pedal sample belongs to; None: same as time_s

    @property
    def odd_gear_engaged(self) -> int:
        """Gear meshed on the odd shaft per the sleeve sensors (0 none)."""
        return engaged_gears(self.sleeve_positions)[0]

    @property
    def even_gear_engaged(self) -> int:
        """Gear meshed on the even shaft per the sleeve sensors (0 none, -1 reverse)."""
        return engaged_gears(self.sleeve_positions)[1]

    def shaft_speed(self, shaft: str) -> float:
        return self.odd_shaft_speed_radps if shaft == 'odd' else self.even_shaft_speed_radps

    def applied_pressure(self, clutch: int) -> float:
        return self.clutch1_pressure_pa if clutch == 1 else self.clutch2_pressure_pa

    def problems(self) -> list[str]:
        """Fields that are not finite numbers or out of their range, as 'field: value' strings."""
        return [rule.message.format(name=name, value=value) for name, rule in _CHECKS
                if not rule.ok(value := getattr(self, name))]

    # is_valid(self) -> bool, true exactly when problems() is empty, is compiled from the same rules below
    # (_compile_is_valid): the TCU's per-step check, which builds no message.


def _finite(value) -> bool:
    return isinstance(value, (int, float)) and not isinstance(value, bool) and math.isfinite(value)


def _sleeve_positions_ok(value) -> bool:
    if len(value) != 4:
        return False
    if _PLAIN_FLOAT.issuperset(map(type, value)):
        # Plain floats, the usual case: a comparison with nan is false, so the bounds test finiteness too.
        first, second, third, fourth = value
        return -1.5 <= first <= 1.5 and -1.5 <= second <= 1.5 and -1.5 <= third <= 1.5 and -1.5 <= fourth <= 1.5
    return all(_finite(v) and -1.5 <= v <= 1.5 for v in value)


_PLAIN_FLOAT = frozenset({float})


# ------------------------------------------------------------------------------- validity rules
# A rule is a Python expression in ``v``, true for a good value, and the message for a bad one; each is
# written once. ``problems()`` evaluates a rule as a function of one field. ``is_valid()`` is every rule
# compiled into one function at import (``_compile_is_valid``): no Python call per field. The TCU checks
# every sample, and a call per field cost more than the whole rest of the check. The expressions test a
# plain float (what the decoders produce) first, by comparisons only -- a comparison with nan is false,
# and +-inf lie outside +-MAX_FLOAT -- and fall back to ``_finite`` for anything else.
_NAMESPACE = {'_finite': _finite, '_sleeve_positions_ok': _sleeve_positions_ok, 'MAX_FLOAT': sys.float_info.max,
              'SELECTOR_POSITIONS': SELECTOR_POSITIONS, 'inf': math.inf}


class _Rule:
    """One validity rule: ``test`` (source, for ``is_valid``), ``ok(value)`` (the same, compiled) and
    ``message``."""

    def __init__(self, test: str, message: str) -> None:
        self.test = test                             # expression in v
        self.message = message                       # str.format with name and value
        self.ok = eval(f'lambda v: {test}', _NAMESPACE)


def _range_rule(low: float, high: float, message: str) -> _Rule:
    """Inside [low, high]; a non-number passes (its field's own rule reports it: one message per value)."""
    return _Rule(f'type(v) is float and {low!r} <= v <= {high!r} or not _finite(v) or {low!r} <= v <= {high!r}',
                 message)


_NUMBER = _Rule('type(v) is float and -MAX_FLOAT <= v <= MAX_FLOAT or _finite(v)',
                '{name}: {value!r} is not a finite number')
_FIELD_RULES = {
    'selector': _Rule('v in SELECTOR_POSITIONS', 'selector: {value!r} is not one of ' + str(SELECTOR_POSITIONS)),
    'paddle_up': _Rule('isinstance(v, (bool, int))', '{name}: {value!r} is not a bool'),
    'sleeve_positions': _Rule('_sleeve_positions_ok(v)',
                              'sleeve_positions: {value!r} is not four finite positions in [-1, 1]'),
    'pedals_time_s': _Rule('v is None or type(v) is float and -MAX_FLOAT <= v <= MAX_FLOAT or _finite(v)',
                           'pedals_time_s: {value!r} is not finite'),
}
_FIELD_RULES['paddle_down'] = _FIELD_RULES['paddle_up']
_UNIT_RANGE = _range_rule(0.0, 1.0, '{name}: {value!r} is outside [0, 1]')
_PRESSURE_FLOOR = _range_rule(-1e5, math.inf, '{name}: {value!r} is negative')

# (field, rule) in the order ``problems()`` reports them: every field by its kind, then the ranges.
_CHECKS = tuple((f.name, _FIELD_RULES.get(f.name, _NUMBER)) for f in fields(TcuInputs)) + (
    ('throttle', _UNIT_RANGE), ('brake', _UNIT_RANGE),
    ('clutch1_pressure_pa', _PRESSURE_FLOOR), ('clutch2_pressure_pa', _PRESSURE_FLOOR))


def _compile_is_valid():
    """``TcuInputs.is_valid``: the rules of ``_CHECKS`` in order, each on its field, false at the first
    that fails."""
    lines = ['def is_valid(self):']
    for name, rule in _CHECKS:
        lines += [f'    v = self.{name}', f'    if not ({rule.test}):', '        return False']
    lines.append('    return True')
    namespace = dict(_NAMESPACE)
    exec('\n'.join(lines), namespace)               # noqa: S102 -- source made above from the rule table
    is_valid = namespace['is_valid']
    is_valid.__qualname__ = 'TcuInputs.is_valid'
    is_valid.__doc__ = 'True exactly when ``problems()`` is empty; builds no message (the per-step check).'
    return is_valid


TcuInputs.is_valid = _compile_is_valid()


@dataclass(slots=True)
class TcuOutput:
    """The TCU's command of one step (fields as ``dct_msgs_py`` ``TcuCommand`` and the plant's inputs)."""

    clutch1_pressure_pa: float = 0.0           # CL1 apply pressure command (Pa)
    clutch2_pressure_pa: float = 0.0           # CL2 apply pressure command (Pa)
    odd_gear_target: int = 0                   # 0, 1, 3, 5
    even_gear_target: int = 0                  # 0, 2, 4, 6, -1 (reverse)
    torque_reduction_nm: float = 0.0           # engine torque reduction request to the ECU (N m, >= 0)

    def copy(self) -> 'TcuOutput':
        """A new command with the same fields (the Tcu hands out copies of the command it keeps)."""
        return TcuOutput(self.clutch1_pressure_pa, self.clutch2_pressure_pa, self.odd_gear_target,
                         self.even_gear_target, self.torque_reduction_nm)


OUTPUT_FIELDS = tuple(f.name for f in fields(TcuOutput))


def from_plant_state(state, throttle: float = 0.0, brake: float = 0.0, selector: str = 'D',
                     paddle_up: bool = False, paddle_down: bool = False,
                     pedals_time_s: float | None = None) -> TcuInputs:
    """``TcuInputs`` from the plant core's ``PlantState`` (duck-typed: no dct_plant import) plus pedals.

    Only sensed quantities are copied; the plant's clutch states, slips and torques are not.
    """
    return TcuInputs(
        time_s=state.time_s,
        engine_speed_radps=state.engine_speed_radps,
        engine_torque_nm=state.engine_torque_nm,
        odd_shaft_speed_radps=state.hollow_shaft_speed_radps,
        even_shaft_speed_radps=state.solid_shaft_speed_radps,
        output_speed_radps=state.output_speed_radps,
        wheel_speed_radps=state.wheel_speed_radps,
        vehicle_speed_mps=state.vehicle_speed_mps,
        sleeve_positions=tuple(state.sleeve_positions),
        clutch1_pressure_pa=state.clutch1_pressure_pa,
        clutch2_pressure_pa=state.clutch2_pressure_pa,
        throttle=throttle, brake=brake, selector=selector,
        paddle_up=paddle_up, paddle_down=paddle_down, pedals_time_s=pedals_time_s,
    )


def from_state_and_pedals(state, pedals, pedals_time_s: float | None = None) -> TcuInputs:
    """``TcuInputs`` from a ``PlantState`` and a pedals object with the fields of ``dct_msgs_py``'s
    ``Pedals`` (throttle, brake, selector, paddle_up, paddle_down), e.g. both decoded from one lockstep step."""
    return from_plant_state(state, pedals.throttle, pedals.brake, pedals.selector, bool(pedals.paddle_up),
                            bool(pedals.paddle_down), pedals_time_s)
