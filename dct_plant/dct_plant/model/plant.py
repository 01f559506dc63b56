# Copyright 2026 The DCT SIL testbench authors
# SPDX-License-Identifier: Apache-2.0
"""The DCT vehicle: engine, clutches, synchronizers, shafts and road load stepped together.

``DctPlant`` owns the components and advances them in fixed steps (``integrator.step_s``). Each step:

1. the applied clutch pressures follow their commands, the shift forks move (``GearSelector``);
2. the held torques are evaluated once at the start of the step: engine map (eq 1/10), slipping clutch
   torques C mu(slip) P (eq 3), synchronizer cone torques (eq 4), road load (eqs 5-6), brake;
3. each closed link (locked clutch, held wheels) is checked against its static capacity with the torque
   it must carry; one that cannot hold breaks away in that torque's direction (Modelica ``Clutch``);
4. the linear drivetrain (eqs 7-33, see ``drivetrain``) is advanced exactly over the step
   (``exponential_integrator``), with the exact work of every torque and heat of every damper;
5. a slip that crossed zero closes its link (clutch lock-up, synchronizer meshing, wheels at rest): the
   speeds are projected onto the new constraint conserving momentum, and the kinetic energy the impact
   takes is booked as that element's loss.

Inputs are SI: throttle and brake 0..1, clutch apply pressures in Pa, one target gear per shaft
(0 neutral, 1 3 5 odd, 2 4 6 and -1 for reverse even), torque reduction request in N m, grade in rad.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, fields
from operator import attrgetter

import numpy as np

from .drivetrain import (BLOCK, BLOCK_ANGLE, ENGINE, HOLLOW, INPUT, N_BODIES, N_STATE, OUTPUT, SOLID,
                         SPEED0, TWIST_IN, TWIST_OUT, WHEELS, Topology, drivetrain_for)
from .actuator_faults import ActuatorFaults, faulty_pressure
from .energy_ledger import EnergyLedger
from .engine import Engine
from .friction_clutch import FrictionClutch, sliding_direction
from .gear_selector import EVEN_GEARS, ODD_GEARS, SLEEVE_GEARS, GearSelector
from .parameters import PlantParameters, load_parameters
from .road_load import RoadLoad
from .synchronizer import NO_GEAR

_E, _I, _H, _S, _O, _W, _M = (SPEED0 + b for b in (ENGINE, INPUT, HOLLOW, SOLID, OUTPUT, WHEELS, BLOCK))
_INTEGRAL0 = N_STATE                   # first row of the speed integrals in StepMatrices.stacked
_CONSTRAINT0 = N_STATE + N_BODIES      # first row of the constraint torques
_Z = N_STATE + N_BODIES                # length of z = [x; body torques]
MAX_GRADE_RAD = 0.5
MAX_TORQUE_REDUCTION_NM = 2000.0


class InputError(ValueError):
    """An input the plant refuses; the message names the field and the value."""


@dataclass
class PlantInputs:
    throttle: float = 0.0
    brake: float = 0.0
    clutch1_pressure_pa: float = 0.0
    clutch2_pressure_pa: float = 0.0
    odd_gear_target: int = NO_GEAR
    even_gear_target: int = NO_GEAR
    torque_reduction_nm: float = 0.0
    grade_rad: float = 0.0

    @staticmethod
    def limits(params: PlantParameters) -> dict[str, tuple[float, float]]:
        """The range of each numeric input under a parameter set."""
        return {
            'throttle': (0.0, 1.0), 'brake': (0.0, 1.0),
            'clutch1_pressure_pa': (0.0, params.clutch1.max_pressure_pa),
            'clutch2_pressure_pa': (0.0, params.clutch2.max_pressure_pa),
            'torque_reduction_nm': (0.0, MAX_TORQUE_REDUCTION_NM),
            'grade_rad': (-MAX_GRADE_RAD, MAX_GRADE_RAD),
        }

    def validate(self, limits: dict[str, tuple[float, float]]) -> None:
        """Raise ``InputError`` naming the first field that is not finite or out of its range."""
        check_input_fields(self, input_check_plan(INPUT_FIELDS, limits))


# The order in which a check names the first bad field: the ranges, then the gears.
INPUT_FIELDS = ('throttle', 'brake', 'clutch1_pressure_pa', 'clutch2_pressure_pa', 'torque_reduction_nm', 'grade_rad',
                'odd_gear_target', 'even_gear_target')
_ALLOWED_GEARS = {'odd_gear_target': (NO_GEAR,) + ODD_GEARS, 'even_gear_target': (NO_GEAR,) + EVEN_GEARS}


def input_check_plan(names: tuple[str, ...], limits: dict[str, tuple[float, float]]) -> tuple:
    """What :func:`check_input_fields` checks for the ``PlantInputs`` fields ``names``: ``(ranges, gears)``,
    ``(name, low, high)`` of each numeric field (``limits``, :meth:`PlantInputs.limits`) and ``(name,
    allowed)`` of each gear target, in the order of :data:`INPUT_FIELDS`."""
    ordered = [name for name in INPUT_FIELDS if name in names]
    return (tuple((name, *limits[name]) for name in ordered if name in limits),
            tuple((name, _ALLOWED_GEARS[name]) for name in ordered if name not in limits))


def check_input_fields(source, plan: tuple) -> None:
    """Raise ``InputError`` naming the first field of ``plan`` (:func:`input_check_plan`) whose value on
    ``source`` -- a ``PlantInputs`` or any object with those attributes, such as one decoded message -- is not
    finite, out of its range or not an allowed gear. Each field's range is its own, so inputs merged from
    checked parts are checked."""
    ranges, gears = plan
    for name, low, high in ranges:
        value = getattr(source, name)
        if type(value) is float and low <= value <= high and math.isfinite(value):
            continue                  # what every decoded message is: the checks below give the reason
        if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
            raise InputError(f'{name}: expected a finite number, got {value!r}')
        if not low <= value <= high:
            raise InputError(f'{name}: value {value!r} is outside [{low}, {high}]')
    for name, allowed in gears:
        value = getattr(source, name)
        if type(value) is bool or value not in allowed:
            raise InputError(f'{name}: value {value!r} is not one of {allowed}')


@dataclass(slots=True)
class PlantState:
    """One sample of the plant, SI units. Speeds are of each body in its own frame (rad/s)."""

    time_s: float
    engine_speed_radps: float
    input_shaft_speed_radps: float
    hollow_shaft_speed_radps: float
    solid_shaft_speed_radps: float
    output_speed_radps: float
    wheel_speed_radps: float
    block_speed_radps: float
    block_angle_rad: float
    input_shaft_twist_rad: float
    output_shaft_twist_rad: float
    engine_torque_nm: float
    input_shaft_torque_nm: float
    output_torque_nm: float
    mount_torque_nm: float
    clutch1_pressure_pa: float
    clutch2_pressure_pa: float
    clutch1_slip_radps: float
    clutch2_slip_radps: float
    clutch1_torque_nm: float
    clutch2_torque_nm: float
    clutch1_state: int
    clutch2_state: int
    odd_gear_engaged: int
    even_gear_engaged: int
    sleeve_positions: tuple[float, ...]
    sleeve_phases: tuple[int, ...]
    vehicle_speed_mps: float
    vehicle_accel_mps2: float
    distance_m: float
    tractive_force_n: float
    wheels_held: bool
    effective_throttle: float
    fuel_cut: bool
    engine_stalled: bool
    energy: EnergyLedger = field(repr=False)

    @classmethod
    def from_values(cls, values: tuple) -> 'PlantState':
        """The state of a flat tuple of :data:`STATE_VALUE_NAMES` (``DctPlant.state_values``)."""
        sleeves = values[_SLEEVES_AT:_SLEEVES_AT + 2 * _N_SLEEVES]
        return cls(*values[:_SLEEVES_AT], sleeves[:_N_SLEEVES], sleeves[_N_SLEEVES:],
                   *values[_SLEEVES_AT + 2 * _N_SLEEVES:_LEDGER_AT], EnergyLedger(*values[_LEDGER_AT:]))

    @property
    def engaged_gear(self) -> int:
        """The gear carrying the drive: the meshed gear of the locked clutch's shaft, else 0."""
        if self.clutch1_state == 2 and self.odd_gear_engaged:
            return self.odd_gear_engaged
        if self.clutch2_state == 2 and self.even_gear_engaged:
            return self.even_gear_engaged
        return NO_GEAR


# A link torque below this is the rounding of the constraint solution, not a torque: the link torques are
# sums of terms up to ~1e4 N m (rounding ~1e-12 N m), and a link locked at zero capacity (a clutch locked at
# the start before any pressure is commanded) carries "0" as 0.0 or as 1e-14 N m depending on the order the
# BLAS kernels of the CPU add in. Without it the second case opened the clutch.
ROUNDOFF_TORQUE_NM = 1e-9


@dataclass(frozen=True)
class InitialConditions:
    speed_mps: float = 0.0
    odd_gear: int = NO_GEAR
    even_gear: int = NO_GEAR
    clutch1_locked: bool = False
    clutch2_locked: bool = False
    engine_speed_radps: float | None = None    # None: idle speed, or the locked clutch's shaft speed


def _sign(value: float) -> float:
    return 1.0 if value > 0.0 else -1.0 if value < 0.0 else 0.0


class DctPlant:
    """The plant's physics core. ``inputs`` is read at every step; ``advance(seconds)`` steps it."""

    def __init__(self, params: PlantParameters | None = None, initial: InitialConditions | None = None,
                 engine: Engine | None = None) -> None:
        self.params = params if params is not None else load_parameters()
        p = self.params
        self.step_s = p.integrator.step_s
        self._steps_in = {}                 # the last duration advanced by: its number of physics steps
        self._refinement = p.integrator.lock_refinement
        self.drivetrain = drivetrain_for(p)
        self.engine = engine if engine is not None else Engine(p.engine)
        self.clutch1 = FrictionClutch(p.clutch1, 'clutch1')
        self.clutch2 = FrictionClutch(p.clutch2, 'clutch2')
        self.selector = GearSelector(p.synchronizer)
        self.road = RoadLoad(p.vehicle)
        self._rd = p.vehicle.rolling_radius_m
        self._cone_torque = p.synchronizer.cone_torque_nm
        self._final_drive = p.gearbox.final_drive_ratio
        self._inertia = self.drivetrain.inertia.tolist()
        self._limits = PlantInputs.limits(p)
        self._check_plans = {INPUT_FIELDS: input_check_plan(INPUT_FIELDS, self._limits)}
        self.inputs = PlantInputs()
        self.faults = ActuatorFaults()
        self.reset(initial or InitialConditions())

    # ----------------------------------------------------------------------------------------- faults
    def set_faults(self, faults: ActuatorFaults) -> None:
        """The actuator faults this plant can have (``actuator_faults``); none active yet."""
        self.faults = faults
        self.selector.faults = faults

    def set_fault_active(self, name: str, active: bool) -> None:
        """Switch one actuator fault on or off before the next step; a gear that pops out leaves at once."""
        faults = self.faults
        if not faults.set_active(name, active):
            return
        fault = faults.faults[name]
        if active and fault.kind == 'pop_out' and self.selector.pop_out(fault.gear):
            self._topology = self._current_topology()

    # ----------------------------------------------------------------------------------------- set-up
    def reset(self, initial: InitialConditions) -> None:
        """Start again from ``initial``; an impossible start (a locked clutch without a gear, a gear on the
        wrong shaft, 5th with reverse) raises ``ValueError``."""
        if initial.clutch1_locked and initial.clutch2_locked:
            raise ValueError('both clutches cannot start locked')
        for locked, gear, name in ((initial.clutch1_locked, initial.odd_gear, 'clutch1'),
                                   (initial.clutch2_locked, initial.even_gear, 'clutch2')):
            if locked and gear == NO_GEAR:
                raise ValueError(f'{name} cannot start locked with no gear meshed on its shaft')
        dt = self.drivetrain
        self.engine.reset()
        self.clutch1.reset()
        self.clutch2.reset()
        self.selector.reset(initial.odd_gear, initial.even_gear)
        self._take(PlantInputs(odd_gear_target=initial.odd_gear, even_gear_target=initial.even_gear), fresh=True)
        output = initial.speed_mps / self._rd
        hollow = dt.shaft_ratio(initial.odd_gear) * output if initial.odd_gear else 0.0
        solid = dt.shaft_ratio(initial.even_gear) * output if initial.even_gear else 0.0
        idle = self.params.engine.idle_speed_radps
        if initial.clutch1_locked:
            engine_speed = hollow
        elif initial.clutch2_locked:
            engine_speed = solid
        else:
            engine_speed = idle if initial.engine_speed_radps is None else initial.engine_speed_radps
        self.clutch1.locked = initial.clutch1_locked
        self.clutch2.locked = initial.clutch2_locked
        x = [0.0] * N_STATE
        x[_E] = x[_I] = engine_speed
        x[_H], x[_S], x[_O], x[_W] = hollow, solid, output, output
        self._x = x
        self._wheels_held = initial.speed_mps == 0.0
        self._wheel_direction = 0.0
        self._ticks = 0
        self._distance = 0.0
        self._accel = 0.0
        self._torques = [0.0] * N_BODIES
        self._links_at_end = (None, [])
        self.ledger = EnergyLedger()
        self.ledger.initial_stored_j = self.ledger.stored_j = self.stored_energy()
        self._topology = self._current_topology()

    def check_inputs(self, inputs: PlantInputs) -> None:
        """Raise ``InputError`` naming the field and value if ``set_inputs`` would refuse ``inputs``."""
        check_input_fields(inputs, self._check_plans[INPUT_FIELDS])

    def check_input_fields(self, source, names: tuple[str, ...]) -> None:
        """:meth:`check_inputs` of the fields ``names`` only, read from ``source`` (see
        :func:`check_input_fields`): a part of the inputs that arrives on its own."""
        plan = self._check_plans.get(names)
        if plan is None:
            plan = self._check_plans[names] = input_check_plan(names, self._limits)
        check_input_fields(source, plan)

    def set_inputs(self, inputs: PlantInputs) -> None:
        """Validate and take new inputs; on an error the previous inputs stay in force."""
        self.check_inputs(inputs)
        self._take(inputs)

    def set_checked_inputs(self, inputs: PlantInputs) -> None:
        """Take inputs whose every field has passed :meth:`check_inputs` (each field's range is its own,
        so a merge of checked parts is checked): the plant node validates each message as it arrives and
        need not validate the merge again on every step."""
        self._take(inputs)

    def _take(self, inputs: PlantInputs, fresh: bool = False) -> None:
        previous = self.inputs
        self.inputs = inputs
        if (inputs.odd_gear_target, inputs.even_gear_target) != self.selector.targets:
            self.selector.set_targets(inputs.odd_gear_target, inputs.even_gear_target)
        if fresh or (inputs.brake, inputs.grade_rad) != (previous.brake, previous.grade_rad):
            self._wheel_capacity = self.road.friction_capacity(inputs.brake, inputs.grade_rad)
            self._rolling_share = self.road.rolling_torque_share(inputs.brake, inputs.grade_rad)
            self._grade_torque = self.road.grade_torque(inputs.grade_rad)

    # ------------------------------------------------------------------------------------ stepping
    @property
    def time_s(self) -> float:
        return self._ticks * self.step_s / self._refinement

    def advance(self, duration_s: float) -> None:
        """Advance by ``duration_s``, a whole number of physics steps."""
        steps = self._steps_in.get(duration_s)     # a loop advances by the same duration every time
        if steps is None:
            steps = round(duration_s / self.step_s)
            if steps < 1 or abs(steps * self.step_s - duration_s) > 1e-9 * max(duration_s, 1.0):
                raise ValueError(f'duration_s: value {duration_s!r} is not a whole number of {self.step_s} s steps')
            self._steps_in = {duration_s: steps}
        for _ in range(steps):
            self._step(self.step_s, self._refinement)

    def _current_topology(self) -> Topology:
        return Topology(self.selector.engaged['odd'], self.selector.engaged['even'],
                        self.clutch1.locked, self.clutch2.locked, self._wheels_held)

    def _friction_torques(self, x: list[float], topology: Topology) -> tuple[float, float, float, float]:
        """Slipping clutch torques (to their shafts), wheel friction torque and its capacity."""
        t1 = 0.0 if topology.clutch1_locked else self.clutch1.slip_torque(x[_I] - x[_H])
        t2 = 0.0 if topology.clutch2_locked else self.clutch2.slip_torque(x[_I] - x[_S])
        capacity = self._wheel_capacity
        if topology.wheels_held:
            return t1, t2, 0.0, capacity
        direction = sliding_direction(x[_W], self._wheel_direction)
        return t1, t2, -direction * capacity, capacity

    def _cone(self, shaft_body: int, shaft: str, x: list[float]) -> tuple[float, float, float]:
        """Synchronizer cone torque in the layshaft frame, its gear ratio, and the slip it acts on."""
        sleeve = self.selector.synchronizing[shaft]
        if sleeve is None:
            return 0.0, 1.0, 0.0
        ratio = self.drivetrain.gear_ratio[sleeve.gear]
        slip = x[shaft_body] / ratio - self._final_drive * x[_O]
        return self._cone_torque * _sign(slip), ratio, slip

    def _step(self, h: float, ticks: int) -> None:
        """One step of ``h``; split into ``ticks`` sub-steps when a link would close inside it."""
        inputs = self.inputs
        x = self._x
        pressures = self.clutch1.pressure_pa, self.clutch2.pressure_pa
        faults = self.faults
        if faults.any_active:
            self._faulty_pressures(inputs, h)
        else:
            self.clutch1.apply_pressure(inputs.clutch1_pressure_pa, h)
            self.clutch2.apply_pressure(inputs.clutch2_pressure_pa, h)
        topology = self._topology
        engine_torque = self.engine.torque(inputs.throttle, x[_E], self._torque_reduction(inputs))
        road = self.road.aero_torque(x[_W] * self._rd) + self._grade_torque
        cone_odd, ratio_odd, slip_odd = self._cone(_H, 'odd', x)
        cone_even, ratio_even, slip_even = self._cone(_S, 'even', x)
        base = [engine_torque, 0.0, -cone_odd / ratio_odd, -cone_even / ratio_even,
                (cone_odd + cone_even) * self._final_drive, road, 0.0]
        for _ in range(4):
            t1, t2, t_wheel, wheel_capacity = self._friction_torques(x, topology)
            tau = base[:]
            tau[INPUT] -= t1 + t2
            tau[HOLLOW] += t1
            tau[SOLID] += t2
            tau[WHEELS] += t_wheel
            mats = self.drivetrain.step_matrices(topology, h)
            z = np.array(x + tau)
            # ndarray.dot, not @: the same BLAS call (the same bits) with less dispatch, ~0.7 us a call.
            out_array = mats.stacked.dot(z)
            out = out_array.tolist()
            broken = self._break_away(out[_CONSTRAINT0:mats.constraints_end], mats.constraint_names,
                                      wheel_capacity)
            if broken is None:
                break
            topology = broken
        self._topology = topology
        x_new = out[:N_STATE]
        closing = self._closing_links(x, x_new, slip_odd, slip_even)
        if closing and ticks > 1:
            # A slip reverses inside the step: resolve the lock-up instant on a finer grid.
            self.clutch1.pressure_pa, self.clutch2.pressure_pa = pressures
            for _ in range(ticks):
                self._step(h / ticks, 1)
            return
        end = mats.constraints_end
        quadratics = mats.quadratics_start
        damping, reaction = out_array[quadratics:quadratics + 2 * _Z].reshape(2, _Z).dot(z).tolist()
        self._links_at_end = (topology, out[end:quadratics])
        speed_integral = out[_INTEGRAL0:_INTEGRAL0 + N_BODIES]
        self._book(engine_torque, t1, t2, t_wheel, road, (cone_odd, ratio_odd), (cone_even, ratio_even),
                   speed_integral, damping, reaction)
        self._accel = (x_new[_W] - x[_W]) * self._rd / h
        self._distance += speed_integral[WHEELS] * self._rd
        self._torques = tau
        self._x = x_new
        for link in closing:
            self._close(link)
        self.engine.update(self._x[_E], h)
        forks_moving = self.selector.moving
        self.selector.advance(h)
        if closing or forks_moving:
            self._topology = self._current_topology()
        self._ticks += ticks

    def _faulty_pressures(self, inputs: PlantInputs, h: float) -> None:
        for clutch, command in ((self.clutch1, inputs.clutch1_pressure_pa), (self.clutch2, inputs.clutch2_pressure_pa)):
            fault = self.faults.clutch_fault(1 if clutch is self.clutch1 else 2)
            if fault is None:
                clutch.apply_pressure(command, h)
            else:
                clutch.pressure_pa = faulty_pressure(fault, clutch.pressure_pa, command,
                                                     clutch.params.pressure_time_constant_s, h)

    def _torque_reduction(self, inputs: PlantInputs) -> float:
        """The reduction the engine applies: the TCU's request, none while the ECU ignores it (a fault)."""
        faults = self.faults
        return 0.0 if faults.any_active and faults.ignore_torque_reduction else inputs.torque_reduction_nm

    def _break_away(self, link_torques: list[float], names: tuple[str, ...],
                    wheel_capacity: float) -> Topology | None:
        """Open the first closed link whose torque exceeds its static capacity by more than the rounding of
        the constraint solution (:data:`ROUNDOFF_TORQUE_NM`); the new topology or None."""
        for name, torque in zip(names, link_torques):
            if name == 'clutch1' or name == 'clutch2':
                clutch = self.clutch1 if name == 'clutch1' else self.clutch2
                if abs(torque) > clutch.static_capacity() + ROUNDOFF_TORQUE_NM:
                    clutch.locked = False
                    clutch.slip_direction = _sign(torque)
                    return self._current_topology()
            elif name == 'wheels' and abs(torque) > wheel_capacity + ROUNDOFF_TORQUE_NM:
                self._wheels_held = False
                self._wheel_direction = -_sign(torque)
                return self._current_topology()
        return None

    def _closing_links(self, x_old: list[float], x: list[float], slip_odd: float, slip_even: float) -> list[str]:
        """Links whose slip reached or crossed zero between ``x_old`` and ``x``."""
        closing = []
        for clutch, shaft in ((self.clutch1, _H), (self.clutch2, _S)):
            if clutch.locked or clutch.static_capacity() <= 0.0:
                continue
            before = sliding_direction(x_old[_I] - x_old[shaft], clutch.slip_direction)
            if before * (x[_I] - x[shaft]) <= 0.0:
                closing.append(clutch.name)
        for shaft, body, slip_before in (('odd', _H, slip_odd), ('even', _S, slip_even)):
            sleeve = self.selector.synchronizing[shaft]
            if sleeve is not None:
                slip_after = x[body] / self.drivetrain.gear_ratio[sleeve.gear] - self._final_drive * x[_O]
                if slip_before * slip_after <= 0.0:
                    closing.append(shaft)
        if not self._wheels_held and sliding_direction(x_old[_W], self._wheel_direction) * x[_W] <= 0.0:
            closing.append('wheels')
        return closing

    def _close(self, link: str) -> None:
        """Close one link with a momentum-conserving impact and book the energy it takes."""
        if link in ('clutch1', 'clutch2'):
            clutch = self.clutch1 if link == 'clutch1' else self.clutch2
            clutch.locked = True
            if not self.drivetrain.is_consistent(self._current_topology()):
                clutch.locked = False  # a second lock would tie both meshed gears up: keep slipping
                return
            clutch.slip_direction = 0.0
            self._impact(f'{link}_loss_j')
        elif link == 'wheels':
            self._wheels_held = True
            share = self._rolling_share
            lost = self._impact(None)
            self.ledger.rolling_loss_j += share * lost
            self.ledger.brake_loss_j += (1.0 - share) * lost
        else:
            self.selector.engage(link)
            self._impact('synchronizer_loss_j')

    def _impact(self, loss_field: str | None) -> float:
        """Project the speeds onto the current topology's links; book and return the energy it takes."""
        self._topology = self._current_topology()
        before = self.kinetic_energy()
        projection = self.drivetrain.step_matrices(self._topology, self.step_s).projection
        self._x = (projection @ np.array(self._x)).tolist()
        lost = before - self.kinetic_energy()
        if loss_field is not None:
            setattr(self.ledger, loss_field, getattr(self.ledger, loss_field) + lost)
        return lost

    def _book(self, engine_torque: float, t1: float, t2: float, t_wheel: float, road: float,
              cone_odd: tuple[float, float], cone_even: tuple[float, float], w: list[float],
              damping: float, reaction: float) -> None:
        ledger = self.ledger
        engine_work = engine_torque * w[ENGINE]
        ledger.engine_work_j += engine_work
        if engine_work > 0.0:
            ledger.engine_positive_work_j += engine_work
        ledger.clutch1_loss_j += t1 * (w[INPUT] - w[HOLLOW])
        ledger.clutch2_loss_j += t2 * (w[INPUT] - w[SOLID])
        fd = self._final_drive
        for (cone, ratio), body in ((cone_odd, HOLLOW), (cone_even, SOLID)):
            if cone:
                ledger.synchronizer_loss_j += cone * (w[body] / ratio - fd * w[OUTPUT])
        wheel_travel = w[WHEELS]
        if t_wheel:
            share = self._rolling_share
            lost = -t_wheel * wheel_travel
            ledger.rolling_loss_j += share * lost
            ledger.brake_loss_j += (1.0 - share) * lost
        ledger.grade_potential_j -= self._grade_torque * wheel_travel
        ledger.aero_loss_j -= (road - self._grade_torque) * wheel_travel
        ledger.damping_loss_j += damping
        ledger.block_reaction_work_j += reaction

    # ------------------------------------------------------------------------------------ read-out
    def kinetic_energy(self) -> float:
        x, i = self._x, self._inertia
        return 0.5 * (i[0] * x[_E] * x[_E] + i[1] * x[_I] * x[_I] + i[2] * x[_H] * x[_H] + i[3] * x[_S] * x[_S]
                      + i[4] * x[_O] * x[_O] + i[5] * x[_W] * x[_W] + i[6] * x[_M] * x[_M])

    def stored_energy(self) -> float:
        """Kinetic energy of all bodies plus the energy in the three springs (J)."""
        dt, x = self.drivetrain, self._x
        return (self.kinetic_energy() + dt.input_shaft.energy(x[TWIST_IN]) + dt.output_shaft.energy(x[TWIST_OUT])
                + dt.mount.energy(x[BLOCK_ANGLE]))

    def link_torques(self) -> dict[str, float]:
        """Torque each closed link carries now (locked clutch to its shaft, ground on the wheels)."""
        mats = self.drivetrain.step_matrices(self._topology, self.step_s)
        topology, torques = self._links_at_end
        if topology != self._topology:   # a link closed at the end of the step: evaluate afresh
            z = np.array(self._x + self._torques)
            torques = (mats.stacked[_CONSTRAINT0:mats.constraints_end] @ z).tolist()
        return dict(zip(mats.constraint_names, torques))

    def state(self) -> PlantState:
        """The present sample of the plant (:meth:`state_values` as a :class:`PlantState`)."""
        return PlantState.from_values(self.state_values())

    def state_values(self) -> tuple:
        """The present sample of the plant as one flat tuple, the values named by :data:`STATE_VALUE_NAMES`
        in that order: what a node that publishes the state every step reads, without building the objects
        of a :class:`PlantState` (``PlantState.from_values`` makes one of it)."""
        x, dt = self._x, self.drivetrain
        links = self.link_torques()
        slip1, slip2 = x[_I] - x[_H], x[_I] - x[_S]
        t1 = links['clutch1'] if self.clutch1.locked else self.clutch1.slip_torque(slip1)
        t2 = links['clutch2'] if self.clutch2.locked else self.clutch2.slip_torque(slip2)
        inputs = self.inputs
        engine_torque = self.engine.torque(inputs.throttle, x[_E], self._torque_reduction(inputs))
        output_torque = dt.output_shaft.torque(x[TWIST_OUT], x[_O], x[_W])
        selector, engine = self.selector, self.engine
        return (
            self.time_s,
            x[_E], x[_I], x[_H], x[_S], x[_O], x[_W], x[_M],       # the body speeds: engine .. block
            x[BLOCK_ANGLE], x[TWIST_IN], x[TWIST_OUT],
            engine_torque, dt.input_shaft.torque(x[TWIST_IN], x[_E], x[_I]), output_torque,
            dt.mount.torque(x[BLOCK_ANGLE], x[_M], 0.0),
            self.clutch1.pressure_pa, self.clutch2.pressure_pa, slip1, slip2, t1, t2,
            int(self.clutch1.state), int(self.clutch2.state), selector.engaged['odd'], selector.engaged['even'],
            *selector.positions, *selector.phases,
            x[_W] * self._rd, self._accel, self._distance, output_torque / self._rd, self._wheels_held,
            engine.effective_throttle, engine.fuel_cut, engine.stalled,
            *_LEDGER_BOOKED(self.ledger), self.stored_energy(),
        )


STATE_FIELDS = tuple(f.name for f in fields(PlantState) if f.name != 'energy')
_LEDGER_FIELDS = tuple(f.name for f in fields(EnergyLedger))
_LEDGER_BOOKED = attrgetter(*_LEDGER_FIELDS[:-1])      # all but stored_j, which a sample takes afresh
_N_SLEEVES = len(SLEEVE_GEARS)
# The names of state_values(), as attribute paths of a PlantState.
STATE_VALUE_NAMES = (
    *STATE_FIELDS[:STATE_FIELDS.index('sleeve_positions')],
    *(f'sleeve_positions[{i}]' for i in range(_N_SLEEVES)), *(f'sleeve_phases[{i}]' for i in range(_N_SLEEVES)),
    *STATE_FIELDS[STATE_FIELDS.index('sleeve_phases') + 1:],
    *(f'energy.{name}' for name in _LEDGER_FIELDS),
)
_SLEEVES_AT = STATE_FIELDS.index('sleeve_positions')
_LEDGER_AT = len(STATE_VALUE_NAMES) - len(_LEDGER_FIELDS)
