# Copyright 2026 The DCT SIL testbench authors
# SPDX-License-Identifier: Apache-2.0
"""Conversions between the cores' dataclasses and the common_interfaces messages of the contract.

Pure functions, no node, no I/O. The row layout is :mod:`dct_msgs_py.rows`.

* ``PlantState`` -> ``sensor_msgs/JointState``: :func:`plant_state_to_joint_state` (the way back,
  every field including the energy ledger exactly, is ``dct_plant.state_message``).
* :class:`Pedals` <-> ``sensor_msgs/Joy``: :func:`pedals_to_joy`, :func:`joy_to_pedals` (axes are
  float32 on the wire: a value comes back exactly when it is a float32, e.g. 0.25, else rounded to one).
* :class:`TcuCommand` <-> ``sensor_msgs/JointState``: :func:`tcu_command_to_joint_state`,
  :func:`joint_state_to_tcu_command`.

Decoders raise ``ValueError`` naming the row (or axis/button) and the value for a missing row, a
duplicated row, an array of the wrong length, a NaN or infinity, or a non-integer where an integer code
is expected. Ranges (throttle 0..1, pressures 0..max, known gears) are the plant core's to check
(``PlantInputs.validate``), since the limits are its parameters.

The contract owns the state layout but not the plant's types: it imports nothing of the packages above
it. The encoders need only the attribute names and work on any object that has them; the plant's own
side -- a PlantState from a state message, PlantInputs from pedals and a command -- is
``dct_plant.state_message``, which uses the decoding helpers here (:func:`plant_state_row_values`,
:func:`row_indices`, :func:`as_int` ...) and is tested against this layout.

Hot path: the encoders fill a message passed in (``msg=...``) so a node can reuse one message object,
keep the row-name list when it is already right, and build each array with one ``array('d', map(...))``
over index tables computed at import.
"""

from __future__ import annotations

import math
import struct
from array import array
from dataclasses import dataclass
from operator import attrgetter, itemgetter

from . import cdr
from . import rows as R

NS_PER_S = 1_000_000_000


# ----------------------------------------------------------------------------------- time
def stamp_to_ns(stamp) -> int:
    """``builtin_interfaces/Time`` -> integer nanoseconds."""
    return stamp.sec * NS_PER_S + stamp.nanosec


def set_stamp(stamp, ns: int) -> None:
    """Write integer nanoseconds into a ``builtin_interfaces/Time`` in place."""
    stamp.sec, stamp.nanosec = divmod(ns, NS_PER_S)


def seconds_to_ns(seconds: float) -> int:
    return round(seconds * NS_PER_S)


def ns_to_seconds(ns: int) -> float:
    return ns / NS_PER_S


def clock_message(ns: int, msg=None):
    """A ``rosgraph_msgs/Clock`` at ``ns`` (fills ``msg`` when given)."""
    if msg is None:
        from rosgraph_msgs.msg import Clock
        msg = Clock()
    set_stamp(msg.clock, ns)
    return msg


# ------------------------------------------------------------------------------ dataclasses
@dataclass
class Pedals:
    """The driver's inputs (and the road grade) of one step, as carried by ``/dct/driver/pedals``."""

    throttle: float = 0.0
    brake: float = 0.0
    grade_rad: float = 0.0
    selector: str = 'N'           # one of rows.SELECTOR_POSITIONS: P R N D M
    paddle_up: bool = False       # held (level); the TCU acts on the rising edge
    paddle_down: bool = False


@dataclass
class TcuCommand:
    """The TCU's outputs of one step, as carried by ``/dct/tcu/command``."""

    clutch1_pressure_pa: float = 0.0
    clutch2_pressure_pa: float = 0.0
    odd_gear_target: int = 0      # 0 neutral, 1, 3, 5
    even_gear_target: int = 0     # 0 neutral, 2, 4, 6, -1 reverse
    torque_reduction_nm: float = 0.0


# ----------------------------------------------------------------------------- helpers
def _bad_number(label: str, value) -> ValueError:
    return ValueError(f'{label}: expected a finite number, got {value!r}')


def as_int(value: float, label: str) -> int:
    number = int(value)
    if number != value:
        raise ValueError(f'{label}: expected a whole number (integer code), got {value!r}')
    return number


def as_bool(value: float, label: str) -> bool:
    if value == 1.0:
        return True
    if value == 0.0:
        return False
    raise ValueError(f'{label}: expected 0 or 1, got {value!r}')


def check_finite(values, labels) -> None:
    """Raise naming the first non-finite value; one ``sum`` on the good path."""
    total = sum(values)
    if total - total == 0.0:
        return
    for value, label in zip(values, labels):
        if not math.isfinite(value):
            raise _bad_number(label, value)
    # Only an overflow of the sum itself: every value is finite.


def row_indices(names, expected: tuple, expected_list: list, what: str) -> list:
    """Index in ``names`` of each expected row; identity when the message has exactly our layout."""
    if names == expected_list:
        return _IDENTITY[: len(expected)]
    where = {}
    for i, name in enumerate(names):
        if name in where:
            raise ValueError(f'{what}: row {name!r} appears twice (at {where[name]} and {i})')
        where[name] = i
    indices = []
    for row in expected:
        try:
            indices.append(where[row])
        except KeyError:
            raise ValueError(f'{what}: missing row {row!r} (rows: {list(names)!r})') from None
    return indices


_IDENTITY = list(range(256))


def slot_arrays(msg, what: str, optional=()):
    n = len(msg.name)
    arrays = (msg.position, msg.velocity, msg.effort)
    for slot, values in enumerate(arrays):
        if len(values) != n and not (slot in optional and len(values) == 0):
            allowed = f'{n} (or 0)' if slot in optional else f'{n}'
            raise ValueError(f'{what}: {R.SLOT_NAMES[slot]} has {len(values)} values for {n} names; '
                             f'expected {allowed}')
    return arrays


def _set_names(msg, names_list: list) -> None:
    if msg.name != names_list:
        msg.name = list(names_list)


# ------------------------------------------------------------------ plant state: encoder
def _build_state_encoder():
    scalar = []          # attribute paths read with one attrgetter, in first-use order
    tuples = {'sleeve_positions': len(R.SLEEVES), 'sleeve_phases': len(R.SLEEVES)}
    tuple_base = {}
    for _row, *slot_fields in R.PLANT_STATE_LAYOUT:
        for path in slot_fields:
            if path is not None and '[' not in path and path not in scalar:
                scalar.append(path)
    base = len(scalar)
    for name, length in tuples.items():
        tuple_base[name] = base
        base += length
    zero = -1            # the 0.0 appended at the end of the source vector

    def source_index(path):
        if path is None:
            return zero
        if '[' in path:
            name, index = path[:-1].split('[')
            return tuple_base[name] + int(index)
        return scalar.index(path)

    slots = tuple([source_index(entry[1 + slot]) for entry in R.PLANT_STATE_LAYOUT] for slot in range(3))
    return attrgetter(*scalar), slots


_STATE_GETTER, (_STATE_POSITION_SRC, _STATE_VELOCITY_SRC, _STATE_EFFORT_SRC) = _build_state_encoder()
# One C-level gather per slot: the plant publishes a state every control step.
_STATE_POSITIONS, _STATE_VELOCITIES, _STATE_EFFORTS = (
    itemgetter(*_STATE_POSITION_SRC), itemgetter(*_STATE_VELOCITY_SRC), itemgetter(*_STATE_EFFORT_SRC))
_STATE_ROWS_LIST = list(R.PLANT_STATE_ROWS)
_N_SLEEVES = len(R.SLEEVES)


def plant_state_arrays(state) -> tuple:
    """PlantState -> the ``(position, velocity, effort)`` values of its rows (``rows.PLANT_STATE_ROWS``),
    three tuples of floats."""
    positions, phases = state.sleeve_positions, state.sleeve_phases
    if len(positions) != _N_SLEEVES or len(phases) != _N_SLEEVES:
        raise ValueError(f'plant state: expected {_N_SLEEVES} sleeves {R.SLEEVES}, got positions '
                         f'{positions!r} and phases {phases!r}')
    source = (*_STATE_GETTER(state), *positions, *phases, 0.0)
    return _STATE_POSITIONS(source), _STATE_VELOCITIES(source), _STATE_EFFORTS(source)


def state_arrays_reader(names: tuple):
    """``read(values) -> (position, velocity, effort)``: the values of the rows (``rows.PLANT_STATE_ROWS``) of
    one flat tuple of plant-state values, those named by ``names`` (attribute paths of a plant state, as in
    ``rows.PLANT_STATE_LAYOUT``: ``'engine_speed_radps'``, ``'sleeve_positions[0]'``, ``'energy.stored_j'``),
    in that order. For a plant that hands its state over as such a tuple every step: the same three tuples
    as :func:`plant_state_arrays`, without an object per state. RuntimeError when a path of the layout is
    not among ``names``."""
    index = {name: i for i, name in enumerate(names)}
    missing = sorted({path for _row, *paths in R.PLANT_STATE_LAYOUT for path in paths
                      if path is not None and path not in index})
    if missing:
        raise RuntimeError(f'state_arrays_reader: the layout needs values the names lack: {missing}')
    zero = len(names)                 # the 0.0 appended to the values: the slots no path fills
    positions, velocities, efforts = (
        itemgetter(*[zero if entry[1 + slot] is None else index[entry[1 + slot]] for entry in R.PLANT_STATE_LAYOUT])
        for slot in range(3))

    def read(values) -> tuple:
        source = (*values, 0.0)
        return positions(source), velocities(source), efforts(source)
    return read


def plant_state_to_joint_state(state, stamp_ns: int, msg=None):
    """PlantState -> ``sensor_msgs/JointState`` stamped ``stamp_ns`` (fills ``msg`` when given)."""
    return _joint_state(_STATE_ROWS_LIST, plant_state_arrays(state), stamp_ns, msg)


def _joint_state(names: list, arrays: tuple, stamp_ns: int, msg=None):
    """A ``sensor_msgs/JointState`` (``msg`` filled when given) of these rows, slot arrays and stamp."""
    if msg is None:
        from sensor_msgs.msg import JointState
        msg = JointState()
    _set_names(msg, names)
    msg.position, msg.velocity, msg.effort = arrays
    set_stamp(msg.header.stamp, stamp_ns)
    return msg


# ------------------------------------------------------------------ plant state: decoding
def layout_position(path: str):
    """(layout row number, slot) of a PlantState attribute path of ``rows.PLANT_STATE_LAYOUT``, or None."""
    for number, (_row, *slot_fields) in enumerate(R.PLANT_STATE_LAYOUT):
        for slot, candidate in enumerate(slot_fields):
            if candidate == path:
                return number, slot
    return None


def carried_state_fields() -> set:
    """The PlantState fields (top level) that the layout carries, 'energy' included."""
    carried = set()
    for _row, *slot_fields in R.PLANT_STATE_LAYOUT:
        for path in slot_fields:
            if path is not None:
                carried.add(path.split('[')[0].split('.')[0])
    return carried


def plant_state_row_values(msg, sources) -> list:
    """The values of ``msg`` (a ``/dct/plant/state`` JointState) at ``sources`` -- (slot, layout row
    number, label) triples -- with the rows found by name and every value checked finite (ValueError
    naming the row otherwise). The plant's own decoder (``dct_plant.state_message``) builds its state
    from them."""
    indices = row_indices(msg.name, R.PLANT_STATE_ROWS, _STATE_ROWS_LIST, 'plant state')
    arrays = slot_arrays(msg, 'plant state')
    values = [arrays[slot][indices[number]] for slot, number, _label in sources]
    check_finite(values, [label for _slot, _number, label in sources])
    return values


# ------------------------------------------------------------------------- TCU command
_COMMAND_ROWS_LIST = list(R.TCU_COMMAND_ROWS)
_N_COMMAND = len(R.TCU_COMMAND_ROWS)
_COMMAND_ZEROS = array('d', [0.0] * _N_COMMAND)
_COMMAND_LABELS = tuple(f'TCU command: row {row!r} {R.SLOT_NAMES[slot]} ({field})'
                        for row, slot, field in R.TCU_COMMAND_LAYOUT)


def tcu_command_arrays(command: TcuCommand) -> tuple:
    """TcuCommand -> the ``(position, velocity, effort)`` arrays of its rows (``rows.TCU_COMMAND_ROWS``)."""
    return (array('d', (0.0, 0.0, command.odd_gear_target, command.even_gear_target, 0.0)),
            array('d', _COMMAND_ZEROS),
            array('d', (command.clutch1_pressure_pa, command.clutch2_pressure_pa, 0.0, 0.0,
                        command.torque_reduction_nm)))


def tcu_command_to_joint_state(command: TcuCommand, stamp_ns: int, msg=None):
    """TcuCommand -> ``sensor_msgs/JointState`` stamped ``stamp_ns`` (the state it answers)."""
    return _joint_state(_COMMAND_ROWS_LIST, tcu_command_arrays(command), stamp_ns, msg)


def tcu_command_from_values(values) -> TcuCommand:
    """TcuCommand from the values of ``rows.TCU_COMMAND_LAYOUT``, in its order (ValueError naming a bad row)."""
    check_finite(values, _COMMAND_LABELS)
    return TcuCommand(values[0], values[1], as_int(values[2], _COMMAND_LABELS[2]),
                      as_int(values[3], _COMMAND_LABELS[3]), values[4])


def joint_state_to_tcu_command(msg) -> TcuCommand:
    """``sensor_msgs/JointState`` of ``/dct/tcu/command`` -> TcuCommand (ValueError naming a bad row)."""
    i1, i2, iodd, ieven, ired = row_indices(msg.name, R.TCU_COMMAND_ROWS, _COMMAND_ROWS_LIST, 'TCU command')
    position, _velocity, effort = slot_arrays(msg, 'TCU command', optional=(R.VELOCITY,))
    return tcu_command_from_values((effort[i1], effort[i2], position[iodd], position[ieven], effort[ired]))


# ------------------------------------------------------------------------------- pedals
_N_AXES = len(R.PEDAL_AXES)
_N_BUTTONS = len(R.PEDAL_BUTTONS)
_N_SELECTOR = len(R.SELECTOR_POSITIONS)
_AXIS_LABELS = tuple(f'pedals: axes[{i}] ({name})' for i, name in enumerate(R.PEDAL_AXES))
_SELECTOR_BUTTONS = {position: tuple(int(i == j) for j in range(_N_SELECTOR))
                     for i, position in enumerate(R.SELECTOR_POSITIONS)}
_SELECTOR_OF_BUTTONS = {buttons: position for position, buttons in _SELECTOR_BUTTONS.items()}


def pedals_arrays(pedals: Pedals) -> tuple:
    """Pedals -> the ``(axes, buttons)`` of its ``sensor_msgs/Joy``."""
    try:
        selector = _SELECTOR_BUTTONS[pedals.selector]
    except (KeyError, TypeError):
        raise ValueError(f'pedals: selector {pedals.selector!r} is not one of {R.SELECTOR_POSITIONS}') from None
    return (array('f', (pedals.throttle, pedals.brake, pedals.grade_rad)),
            array('i', (*selector, int(bool(pedals.paddle_up)), int(bool(pedals.paddle_down)))))


def pedals_to_joy(pedals: Pedals, stamp_ns: int, msg=None):
    """Pedals -> ``sensor_msgs/Joy`` stamped ``stamp_ns`` (the state it answers)."""
    axes, buttons = pedals_arrays(pedals)
    if msg is None:
        from sensor_msgs.msg import Joy
        msg = Joy()
    msg.axes, msg.buttons = axes, buttons
    set_stamp(msg.header.stamp, stamp_ns)
    return msg


def joy_to_pedals(msg) -> Pedals:
    """``sensor_msgs/Joy`` of ``/dct/driver/pedals`` -> Pedals (ValueError naming a bad axis/button)."""
    return pedals_from_arrays(msg.axes, msg.buttons)


def pedals_from_arrays(axes, buttons) -> Pedals:
    """Pedals from the axes and buttons of a ``sensor_msgs/Joy`` (ValueError naming a bad axis/button)."""
    if type(buttons) is tuple and len(axes) == _N_AXES and len(buttons) == _N_BUTTONS:
        # What every message of the contract is (read from its bytes): all checks at once, the reasons below.
        throttle, brake, grade = axes
        total = throttle + brake + grade
        selector = _SELECTOR_OF_BUTTONS.get(buttons[:_N_SELECTOR])
        up, down = buttons[R.BUTTON_PADDLE_UP], buttons[R.BUTTON_PADDLE_DOWN]
        if total - total == 0.0 and selector is not None and up in (0, 1) and down in (0, 1):
            return Pedals(throttle, brake, grade, selector, up == 1, down == 1)
    if len(axes) != _N_AXES:
        raise ValueError(f'pedals: expected {_N_AXES} axes {R.PEDAL_AXES}, got {len(axes)}: {list(axes)!r}')
    if len(buttons) != _N_BUTTONS:
        raise ValueError(f'pedals: expected {_N_BUTTONS} buttons {R.PEDAL_BUTTONS}, got {len(buttons)}: '
                         f'{list(buttons)!r}')
    throttle, brake, grade = axes
    check_finite((throttle, brake, grade), _AXIS_LABELS)
    selector = _SELECTOR_OF_BUTTONS.get(tuple(buttons[:_N_SELECTOR]))
    if selector is None:
        raise ValueError(f'pedals: buttons[0:5] (selector {" ".join(R.SELECTOR_POSITIONS)}) must have exactly '
                         f'one 1 and the rest 0, got {list(buttons[:_N_SELECTOR])!r}')
    up, down = buttons[R.BUTTON_PADDLE_UP], buttons[R.BUTTON_PADDLE_DOWN]
    for index, value in ((R.BUTTON_PADDLE_UP, up), (R.BUTTON_PADDLE_DOWN, down)):
        if value not in (0, 1):
            raise ValueError(f'pedals: buttons[{index}] ({R.PEDAL_BUTTONS[index]}): expected 0 or 1, got {value!r}')
    return Pedals(throttle, brake, grade, selector, up == 1, down == 1)


# --------------------------------------------------------------------- the wire (CDR bytes)
STATE_WRITER = cdr.JointStateWriter(R.PLANT_STATE_ROWS)      # encode(ns, *plant_state_arrays(state))
_COMMAND_WRITER = cdr.JointStateWriter(R.TCU_COMMAND_ROWS)
_PEDALS_WRITER = cdr.JoyWriter(_N_AXES, _N_BUTTONS)


_COMMAND_VELOCITIES = (0.0,) * _N_COMMAND


def tcu_command_bytes(command: TcuCommand, stamp_ns: int) -> bytes:
    """TcuCommand -> the serialized ``sensor_msgs/JointState`` of ``/dct/tcu/command``."""
    try:
        # The values packed as they are: struct converts them to doubles as array('d') would.
        return _COMMAND_WRITER.encode(
            stamp_ns, (0.0, 0.0, command.odd_gear_target, command.even_gear_target, 0.0), _COMMAND_VELOCITIES,
            (command.clutch1_pressure_pa, command.clutch2_pressure_pa, 0.0, 0.0, command.torque_reduction_nm))
    except (struct.error, OverflowError):      # what array('d') refuses or converts otherwise: its way
        return _COMMAND_WRITER.encode(stamp_ns, *tcu_command_arrays(command))


def pedals_bytes(pedals: Pedals, stamp_ns: int) -> bytes:
    """Pedals -> the serialized ``sensor_msgs/Joy`` of ``/dct/driver/pedals``."""
    selector = _SELECTOR_BUTTONS.get(pedals.selector) if isinstance(pedals.selector, str) else None
    if selector is not None:
        try:
            # struct rounds each axis to float32 as array('f') does; it refuses (rather than making
            # infinite) a value beyond float32's range, which then goes array('f')'s way below.
            return _PEDALS_WRITER.encode(stamp_ns, (pedals.throttle, pedals.brake, pedals.grade_rad),
                                         (*selector, int(bool(pedals.paddle_up)), int(bool(pedals.paddle_down))))
        except (struct.error, OverflowError):
            pass
    return _PEDALS_WRITER.encode(stamp_ns, *pedals_arrays(pedals))


def pedals_from_bytes(data) -> tuple[int, Pedals]:
    """``(stamp_ns, Pedals)`` of a serialized ``/dct/driver/pedals`` (ValueError naming what is wrong)."""
    ns, axes, buttons = cdr.read_joy(data)
    return ns, pedals_from_arrays(axes, buttons)


class TcuCommandReader:
    """``(stamp_ns, TcuCommand)`` of serialized ``/dct/tcu/command`` messages.

    The contract's layout is read straight from the bytes (:class:`dct_msgs_py.cdr.JointStateFields`);
    a message it cannot use (a row missing or twice, arrays of the wrong length) is deserialized and
    decoded by :func:`joint_state_to_tcu_command`, so the error names the row.
    """

    def __init__(self):
        self._fields = cdr.JointStateFields([(row, slot) for row, slot, _field in R.TCU_COMMAND_LAYOUT],
                                            allow_empty_velocity=True)

    def __call__(self, data) -> tuple[int, TcuCommand]:
        ns = cdr.stamp_ns(data)
        try:
            values = self._fields(data)
        except (KeyError, ValueError):
            return ns, joint_state_to_tcu_command(deserialize(data, 'sensor_msgs/msg/JointState'))
        return ns, tcu_command_from_values(values)


def deserialize(data, type_name: str):
    """A message object of ``type_name`` (``pkg/msg/Type``) from serialized bytes (ValueError if unreadable)."""
    from importlib import import_module

    from rclpy.serialization import deserialize_message

    package, _msg, name = type_name.split('/')
    msg_type = getattr(import_module(f'{package}.msg'), name)
    try:
        return deserialize_message(bytes(data), msg_type)
    except Exception as error:      # noqa: BLE001 -- rclpy raises its own error types for bad CDR
        raise ValueError(f'{type_name}: cannot deserialize {len(data)} bytes ({error})') from None


PEDAL_INPUT_FIELDS = frozenset({'throttle', 'brake', 'grade_rad'})
COMMAND_INPUT_FIELDS = frozenset({'clutch1_pressure_pa', 'clutch2_pressure_pa', 'odd_gear_target',
                                  'even_gear_target', 'torque_reduction_nm'})


# --------------------------------------------------------------------------- diagnostics
def diagnostic_status(name: str, level: int, message: str, values=(), hardware_id: str = ''):
    """A ``diagnostic_msgs/DiagnosticStatus``; ``level`` 0 OK, 1 WARN, 2 ERROR, 3 STALE; ``values``
    a mapping or (key, value) pairs, values turned into strings."""
    from diagnostic_msgs.msg import DiagnosticStatus, KeyValue

    items = values.items() if hasattr(values, 'items') else values
    return DiagnosticStatus(level=bytes((level,)), name=name, message=message, hardware_id=hardware_id,
                            values=[KeyValue(key=str(k), value=str(v)) for k, v in items])


def status_level(status) -> int:
    """The level of a DiagnosticStatus as an int (it is a one-byte ``bytes`` in rclpy)."""
    level = status.level
    return level[0] if isinstance(level, (bytes, bytearray)) else int(level)


def status_values(status) -> dict:
    """The key-values of a DiagnosticStatus as a dict of strings."""
    return {kv.key: kv.value for kv in status.values}
