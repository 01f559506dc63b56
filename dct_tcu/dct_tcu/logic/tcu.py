# Copyright 2026 The DCT SIL testbench authors
# SPDX-License-Identifier: Apache-2.0
"""The TCU: ``Tcu.step(TcuInputs) -> TcuOutput`` once per control step (paper §5).

Drive states (``status().state``):

``neutral``  selector P or N (or a refused R/D, or limp-home 'neutral'): both clutches open (Fig. 3
             "NEUTRAL?"); the idle gears are pre-selected for the present speed.
``engage``   a gear is being engaged by its clutch: launch, creep or hold at standstill, rolling
             engagement (``launch.EngageControl``). Ends when the clutch has locked.
``drive``    a gear drives, its clutch at hold pressure (Fig. 3 "IN GEAR?"); the other shaft holds the
             next gear ready; the gear selection (``shift_schedule``, ``manual_mode``) may start a shift.
``shift``    a clutch-to-clutch gear change (Fig. 3 "CHANGE GEAR?", ``shift_control``).
``safe``     inputs invalid or stale: both clutches open, gear targets kept, no torque request, until the
             inputs have been good for ``protection.recovery_time_s``.

Each step: check the inputs (``protection.InputMonitor``), update the clutch temperature estimates and the
plausibility checks, pick the limp-home mode from the active faults, run the drive state, then apply the
protections to the command (an over-temperature clutch is opened; a derated clutch that slips gets an
engine torque limit). The TCU is deterministic: the output depends only on the sequence of inputs.

The engine torque the TCU works with is the driver demand, estimated as the ECU's actual torque plus the
reduction the TCU had requested for the step that torque belongs to.
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace
from pathlib import Path

from .calibration import MODES, Calibration, CalibrationError, load_calibration
from .clutch_model import ClutchModel
from .decision import decide
from .gears import NEUTRAL, REVERSE, TOP_GEAR, GearRatios, clutch_of, engaged_gears, other_shaft, shaft_of
from .input_plausibility import InputPlausibility
from .launch import EngageControl, EngageSignals, LaunchRecord
from .manual_mode import ManualSelection
from .pressure_profiles import LaunchProfile, ShiftProfile
from .protection import (ClutchThermal, Fault, FaultManager, InputMonitor, Plausibility, pressure_fault,
                         ratio_fault, slip_fault, sync_fault)
from .shift_control import ClutchToClutchShift, ShiftSignals
from .shift_record import ShiftRecord
from .shift_schedule import AutoSelection, GearRequest, ShiftSchedule
from .signals import SELECTOR_POSITIONS, TcuInputs, TcuOutput

NEUTRAL_STATE, ENGAGE, DRIVE, SHIFT, SAFE = 'neutral', 'engage', 'drive', 'shift', 'safe'
_OVERTEMP = {1: Fault.CLUTCH1_OVERTEMP, 2: Fault.CLUTCH2_OVERTEMP}


@dataclass(slots=True)
class TcuStatus:
    """What ``/dct/tcu/status`` carries (keys mode, selector, gear, target_gear, shift_phase, fault)."""

    time_s: float
    mode: str                       # comfort, sport, manual (selector M or the manual mode)
    selector: str
    state: str                      # neutral, engage, drive, shift, safe
    engage_state: str               # launch sub-state while engaging ('' otherwise)
    gear: int                       # gear carrying (or being engaged to carry) the drive, 0 none
    target_gear: int                # gear being shifted to (= gear outside a shift)
    shift_phase: str                # 'none' or preselect, fill, torque, inertia, complete, abort
    shift_kind: str
    fault: str                      # most severe active fault name, or 'none'
    faults: tuple = ()
    limp_home: str = 'none'         # none, odd, even, neutral
    odd_gear_target: int = 0
    even_gear_target: int = 0
    clutch1_temperature_c: float = 0.0
    clutch2_temperature_c: float = 0.0
    clutch1_thermal: str = 'normal'
    clutch2_thermal: str = 'normal'
    kickdown: bool = False
    last_refusal: str = ''
    upshift_profile: str = ''
    launch_profile: str = ''
    input_problems: tuple = field(default_factory=tuple)


class Tcu:
    """Transmission control unit logic core. See the module docstring."""

    def __init__(self, calibration: Calibration | str | Path | None = None, *, mode: str | None = None,
                 upshift_profile: str | None = None, downshift_power_on_profile: str | None = None,
                 downshift_power_off_profile: str | None = None, launch_profile: str | None = None) -> None:
        if not isinstance(calibration, Calibration):
            calibration = load_calibration(calibration)
        self.calibration = cal = calibration
        m = cal.main
        d = m.defaults
        self.ratios = GearRatios(m.vehicle.gear_ratios, m.vehicle.reverse_ratio, m.vehicle.final_drive_ratio,
                                 m.vehicle.rolling_radius_m)
        self.model = ClutchModel(m.clutch_model)
        self.schedules = {name: ShiftSchedule(s, name) for name, s in cal.schedules.items()}
        self.manual = ManualSelection(m.selection, self.ratios)
        self.auto = AutoSelection(self.schedules['comfort'], m.selection, self.ratios)
        self.mode = 'comfort'
        self.set_mode(mode or d.mode)
        self.set_profiles(upshift=upshift_profile or d.upshift_profile,
                          downshift_power_on=downshift_power_on_profile or d.downshift_power_on_profile,
                          downshift_power_off=downshift_power_off_profile or d.downshift_power_off_profile,
                          launch=launch_profile or d.launch_profile)
        self.faults = FaultManager()
        self.monitor = InputMonitor(m.protection, InputPlausibility.from_calibration(m))
        self.plausibility = Plausibility(m.protection)
        self.thermal = {1: ClutchThermal(m.thermal, self.model, 1), 2: ClutchThermal(m.thermal, self.model, 2)}
        self.state = NEUTRAL_STATE
        self.gear = NEUTRAL
        self.odd_target = NEUTRAL
        self.even_target = NEUTRAL
        self.shift: ClutchToClutchShift | None = None
        self.engage: EngageControl | None = None
        self.shift_records: list[ShiftRecord] = []
        self.launch_records: list[LaunchRecord] = []
        self._unread = 0
        self._launches_locked: list[LaunchRecord] = []   # locked up since the last pop_launch_records()
        self._gear_since = 0.0
        self._preselect_candidate = NEUTRAL
        self._preselect_since = 0.0
        self._sync_failures = {'odd': 0, 'even': 0}
        self._last_output = TcuOutput()
        self._last_time: float | None = None
        self._time = 0.0
        self._selector = 'N'

    # -------------------------------------------------------------------------- configuration
    def set_mode(self, mode: str) -> None:
        """'comfort' or 'sport' (schedule) or 'manual' (paddles, also with the selector in D)."""
        if mode not in MODES:
            raise CalibrationError(f'mode: value {mode!r} is not one of {MODES}')
        self.mode = mode
        if mode in self.schedules:
            self.auto.schedule = self.schedules[mode]

    def set_profiles(self, upshift: str | None = None, downshift_power_on: str | None = None,
                     downshift_power_off: str | None = None, launch: str | None = None) -> None:
        """Select named profile sets (``shift_profiles.yaml``, ``launch_profiles.yaml``)."""
        sp, lp = self.calibration.shift_profiles, self.calibration.launch_profiles
        for label, name, table in (('upshift', upshift, sp.upshift),
                                   ('downshift_power_on', downshift_power_on, sp.downshift_power_on),
                                   ('downshift_power_off', downshift_power_off, sp.downshift_power_off),
                                   ('launch', launch, lp.launch)):
            if name is not None and name not in table:
                raise CalibrationError(f'{label}_profile: value {name!r} is not one of {sorted(table)}')
        if upshift is not None:
            self.upshift_profile = ShiftProfile(upshift, sp.upshift[upshift])
        if downshift_power_on is not None:
            self.downshift_power_on_profile = ShiftProfile(downshift_power_on,
                                                           sp.downshift_power_on[downshift_power_on])
        if downshift_power_off is not None:
            self.downshift_power_off_profile = ShiftProfile(downshift_power_off,
                                                            sp.downshift_power_off[downshift_power_off])
        if launch is not None:
            self.launch_profile = LaunchProfile(launch, lp.launch[launch])

    def reset_faults(self) -> None:
        """Clear latched faults (workshop reset); INPUT and OVERTEMP faults clear by themselves."""
        self.faults.reset()
        self._sync_failures = {'odd': 0, 'even': 0}

    # --------------------------------------------------------------------------------- status
    def status(self) -> TcuStatus:
        faults = self.faults
        if faults.active:
            severe = faults.most_severe().name
            fault_names = tuple(f.name for f in sorted(faults.active))
        else:                          # the usual case, read every step by the node
            severe, fault_names = 'none', ()
        shift = self.shift
        thermal1, thermal2 = self.thermal[1], self.thermal[2]
        manual = self.mode == 'manual' or self._selector == 'M'
        # Positional, in TcuStatus's field order: the node asks every step, and 23 keywords cost ~1 us.
        return TcuStatus(
            self._time, 'manual' if manual else self.mode, self._selector, self.state,
            self.engage.state if (self.state == ENGAGE and self.engage) else '',          # engage_state
            self.gear, shift.to_gear if shift else self.gear,                              # gear, target_gear
            shift.phase if shift else 'none', shift.kind if shift else '',                 # shift_phase, shift_kind
            severe, fault_names, faults.limp_home,                                         # fault, faults, limp_home
            self.odd_target, self.even_target,
            thermal1.temperature_c, thermal2.temperature_c, thermal1.state, thermal2.state,
            self.auto.kickdown_latched, self.manual.last_refusal,                          # kickdown, last_refusal
            self.upshift_profile.name, self.launch_profile.name, tuple(self.monitor.problems))

    def status_key(self) -> tuple:
        """A cheap change token of ``status()``: equal keys mean equal statuses in every field but ``time_s``
        and the two temperatures. A caller that publishes the status when it changes can ask for this every
        step and build ``status()`` only when the key differs (a key may change without a visible change,
        e.g. the same faults set in another order)."""
        shift, engage = self.shift, self.engage
        return (self.mode, self._selector, self.state, engage.state if engage is not None else None, self.gear,
                shift.to_gear if shift else None, shift.phase if shift else None, shift.kind if shift else None,
                tuple(self.faults.active), self.odd_target, self.even_target, self.thermal[1].state,
                self.thermal[2].state, self.auto.kickdown_latched, self.manual.last_refusal, self.upshift_profile.name,
                self.launch_profile.name, tuple(self.monitor.problems))

    def pop_shift_records(self) -> list[ShiftRecord]:
        """Shift records finished since the last call (all of them stay in ``shift_records``)."""
        new = self.shift_records[len(self.shift_records) - self._unread:] if self._unread else []
        self._unread = 0
        return new

    def pop_launch_records(self) -> list[LaunchRecord]:
        """Launch records finished -- the launch clutch locked up -- since the last call (all of them stay in
        ``launch_records``). A launch given up before lock-up -- the throttle pressed again after a release
        (a new launch), the selector to N, the safe state -- never finishes; it stays in ``launch_records``
        with ``lockup_s`` None. Launches are recorded when they start, so the finished ones are not simply
        the newest of ``launch_records``."""
        if not self._launches_locked:
            return []
        new, self._launches_locked = self._launches_locked, []
        return new

    # ----------------------------------------------------------------------------------- step
    def step(self, inputs: TcuInputs) -> TcuOutput:
        verdict = self.monitor.check(inputs, self.faults)
        if verdict == 'repeat':
            return self._last_output.copy()
        if inputs.selector in SELECTOR_POSITIONS:
            self._selector = inputs.selector
        if verdict == 'bad':
            return self._safe(inputs)
        now = inputs.time_s
        cal = self.calibration.main
        dt = now - self._last_time if self._last_time is not None else cal.shift.counter_period_s
        self._last_time = self._time = now
        if self.state == SAFE:
            self._enter_neutral(now)
        reduction_in_force = self._last_output.torque_reduction_nm
        demand = inputs.engine_torque_nm + reduction_in_force
        odd_meshed, even_meshed = engaged_gears(inputs.sleeve_positions)
        inputs = self._speed_sensors(inputs, odd_meshed, even_meshed)
        speed = self.ratios.vehicle_speed(inputs.output_speed_radps)
        self.auto.observe_throttle(now, inputs.throttle)
        up_edge, down_edge = self.manual.edges(inputs.paddle_up, inputs.paddle_down)
        self._protect(inputs, dt, odd_meshed, even_meshed)
        limp = self.faults.limp_home
        ctx = _Context(inputs, dt, demand, speed, up_edge, down_edge, limp, odd_meshed, even_meshed)

        p1, p2, reduction = self._run_state(ctx)
        if limp == 'odd':          # the failed half: clutch open, sleeves to neutral
            p2, self.even_target = 0.0, NEUTRAL
        elif limp == 'even':
            p1, self.odd_target = 0.0, NEUTRAL

        # Protections on the command (both clutches 'normal', the usual case, leave it as it is).
        if self.thermal[1].state != 'normal' or self.thermal[2].state != 'normal':
            p1, p2, reduction = self._thermal_limits(inputs, p1, p2, reduction, demand)
        if self.state == SHIFT and inputs.engine_speed_radps > cal.protection.overrev_radps:
            reduction = max(reduction, demand)
        p_max = self.model.max_pressure_pa
        out = TcuOutput(min(max(p1, 0.0), p_max), min(max(p2, 0.0), p_max), self.odd_target, self.even_target,
                        min(max(reduction, 0.0), 2000.0))
        self._last_output = out
        return out.copy()

    def _thermal_limits(self, inputs: TcuInputs, p1: float, p2: float, reduction: float,
                        demand: float) -> tuple[float, float, float]:
        """An over-temperature clutch is opened; a derated clutch that slips limits the engine torque."""
        cal = self.calibration.main
        for clutch in (1, 2):
            thermal = self.thermal[clutch]
            slip = inputs.engine_speed_radps - inputs.shaft_speed('odd' if clutch == 1 else 'even')
            if thermal.state == 'open':
                if clutch == 1:
                    p1 = 0.0
                else:
                    p2 = 0.0
            elif thermal.state == 'derate' and abs(slip) > cal.shift.lock_slip_radps:
                reduction = max(reduction, demand - cal.thermal.derate_engine_torque_nm)
        return p1, p2, reduction

    # ----------------------------------------------------------------------------- protection
    def _protect(self, inputs: TcuInputs, dt: float, odd_meshed: int, even_meshed: int) -> None:
        """Clutch temperature estimates and plausibility checks; sets (and clears) their faults.

        A latched fault's check keeps firing every step: its text is built only when the fault is new."""
        now = inputs.time_s
        faults, plausibility = self.faults, self.plausibility
        active = faults.active
        engine = inputs.engine_speed_radps
        odd_speed, even_speed = inputs.odd_shaft_speed_radps, inputs.even_shaft_speed_radps
        last = self._last_output
        lock_slip = self.calibration.main.shift.lock_slip_radps
        for clutch, slip, applied, commanded in ((1, engine - odd_speed, inputs.clutch1_pressure_pa,
                                                  last.clutch1_pressure_pa),
                                                 (2, engine - even_speed, inputs.clutch2_pressure_pa,
                                                  last.clutch2_pressure_pa)):
            thermal = self.thermal[clutch]
            state = thermal.update(dt, applied, slip, lock_slip)
            overtemp = _OVERTEMP[clutch]
            if state == 'open':
                if overtemp not in active:
                    faults.set(overtemp, now, f'clutch{clutch} estimate {thermal.temperature_c:.0f} degC')
            elif state == 'normal' and overtemp in active:
                faults.clear(overtemp)
            if plausibility.pressure_follow(clutch, commanded, applied, now) and pressure_fault(clutch) not in active:
                faults.set(pressure_fault(clutch), now,
                           f'clutch{clutch} pressure {applied:.0f} Pa for {commanded:.0f} Pa')
        output_speed, wheel_speed = inputs.output_speed_radps, inputs.wheel_speed_radps
        for shaft, gear, speed in (('odd', odd_meshed, odd_speed), ('even', even_meshed, even_speed)):
            expected = self.ratios.shaft_speed(gear, output_speed) if gear else None
            # A shaft that agrees with the wheels -- within the band the output/wheel vote allows them, at
            # the shaft's ratio -- makes the output speed sensor the suspect: that vote decides, not this check
            # (with the bare tolerance here, a stuck or offset output sensor set this half's fault first).
            if expected is not None and plausibility.speeds_agree(speed / self.ratios.shaft_speed(gear, 1.0),
                                                                  wheel_speed):
                expected = None
            if plausibility.shaft_ratio(shaft, speed, expected, now) and ratio_fault(shaft) not in active:
                faults.set(ratio_fault(shaft), now,
                           f'{shaft} shaft {speed:.1f} rad/s, gear {gear} expects {expected:.1f} rad/s')
        holding = clutch_of(self.gear) if self.state == DRIVE and self.gear != NEUTRAL else 0
        for clutch, shaft, speed in ((1, 'odd', odd_speed), (2, 'even', even_speed)):
            slipping = plausibility.clutch_lock(clutch, engine, speed, holding == clutch, now)
            if slipping and slip_fault(clutch) not in active:
                faults.set(slip_fault(clutch), now, f'engine {engine:.1f} rad/s, {shaft} shaft {speed:.1f} rad/s')

    def _speed_sensors(self, inputs: TcuInputs, odd_meshed: int, even_meshed: int) -> TcuInputs:
        """Output against wheel speed; a failed sensor is replaced by the other from then on (OUTPUT_SPEED,
        WHEEL_SPEED). Which one failed: the one a meshed gear's shaft speed disagrees with (a third sensor:
        the input shaft turns at the gear's ratio times the output, clutch locked or not); undecided without
        a meshed gear."""
        faults = self.faults
        active = faults.active
        if active and Fault.OUTPUT_SPEED in active:
            return replace(inputs, output_speed_radps=inputs.wheel_speed_radps)
        if active and Fault.WHEEL_SPEED in active:
            return replace(inputs, wheel_speed_radps=inputs.output_speed_radps)
        output, wheel = inputs.output_speed_radps, inputs.wheel_speed_radps
        if not self.plausibility.speed_pair(output, wheel, inputs.time_s):
            return inputs
        estimate = None
        for shaft, gear in (('odd', odd_meshed), ('even', even_meshed)):
            if gear and estimate is None:
                estimate = inputs.shaft_speed(shaft) / self.ratios.shaft_speed(gear, 1.0)
        if estimate is None:
            return inputs
        # The shaft votes within the band output and wheels are allowed apart (speeds_agree), not within
        # 10 % of its own speed alone: at standstill a shaft creeping at 1e-6 rad/s left the vote undecided
        # for 1.5 s while the output sensor read 15 rad/s and the wheels 0.
        agree = self.plausibility.speeds_agree
        wheel_agrees, output_agrees = agree(estimate, wheel), agree(estimate, output)
        if wheel_agrees and not output_agrees:
            faults.set(Fault.OUTPUT_SPEED, inputs.time_s, f'output {output:.1f} rad/s, wheels {wheel:.1f} rad/s, '
                                                          f'meshed gear {estimate:.1f} rad/s')
            return replace(inputs, output_speed_radps=wheel)
        if output_agrees and not wheel_agrees:
            faults.set(Fault.WHEEL_SPEED, inputs.time_s, f'wheels {wheel:.1f} rad/s, output {output:.1f} rad/s, '
                                                         f'meshed gear {estimate:.1f} rad/s')
            return replace(inputs, wheel_speed_radps=output)
        return inputs

    def _safe(self, inputs: TcuInputs) -> TcuOutput:
        """Invalid or stale inputs: open both clutches, keep the sleeves where they are."""
        if self.shift is not None:
            sig = self._shift_signals_minimal(inputs)
            self.shift.cancel(sig, 'inputs invalid or stale')
            self._finish_shift()
        self.engage = None
        self.state = SAFE
        if self.monitor.last_time is not None:
            self._time = self.monitor.last_time
        out = TcuOutput(odd_gear_target=self.odd_target, even_gear_target=self.even_target)
        self._last_output = out
        return out.copy()

    def _shift_signals_minimal(self, inputs: TcuInputs) -> ShiftSignals:
        return ShiftSignals(time_s=self._time, dt=0.0, engine_speed_radps=0.0, engine_torque_nm=0.0,
                            demand_torque_nm=0.0, offgoing_shaft_speed_radps=0.0, oncoming_shaft_speed_radps=0.0,
                            output_speed_radps=0.0, oncoming_meshed=False, offgoing_pressure_pa=0.0,
                            oncoming_pressure_pa=0.0)

    # ----------------------------------------------------------------------------- drive states
    def _run_state(self, ctx: '_Context') -> tuple[float, float, float]:
        inputs = ctx.inputs
        selector = inputs.selector
        wants_forward = selector in ('D', 'M')
        wants_reverse = selector == 'R'
        limp = ctx.limp
        if limp == 'neutral':
            wants_forward = wants_reverse = False
        if limp == 'odd':
            wants_reverse = False       # reverse is on the failed even half
        cal = self.calibration.main

        # Leaving a gear: neutral asked for, direction change, or limp-home forbidding the present gear.
        if self.state in (ENGAGE, DRIVE, SHIFT):
            forward = self.gear != REVERSE
            if not (wants_forward or wants_reverse) or (forward and wants_reverse) or (not forward and wants_forward):
                self._abandon(ctx, 'neutral selected')
            elif limp in ('odd', 'even'):
                if self.state == SHIFT:
                    self._abandon(ctx, f'limp-home on the {limp} half')
                elif self.gear != self._limp_gear(limp):
                    self._abandon(ctx, f'limp-home on the {limp} half')

        if self.state == NEUTRAL_STATE:
            gear = self._gear_to_engage(ctx, wants_forward, wants_reverse)
            if gear:
                self._start_engage(gear, ctx)
            else:
                self._preselect_neutral(ctx)
                return 0.0, 0.0, 0.0
        if self.state == DRIVE:
            request = self._gear_request(ctx)
            shaft = shaft_of(self.gear)
            shaft_speed = inputs.shaft_speed(shaft)
            low_speed = (abs(shaft_speed) < cal.launch.disengage_engine_speed_radps
                         and inputs.throttle < cal.launch.launch_throttle)
            stalling = inputs.engine_speed_radps < cal.protection.stall_open_radps
            if stalling or (low_speed and self._is_launch_gear()):
                self._start_engage(self.gear, ctx, keep_gear=True, recover_engine_first=stalling)
            elif request is not None and self._can_shift(request.target):
                self._start_shift(request, ctx)
            else:
                self._preselect_drive(ctx)
                hold = self.model.hold_pressure(ctx.demand)
                p1, p2 = decide(self.gear, self.gear).pressures(active_pa=hold)
                return p1, p2, 0.0
        if self.state == SHIFT:
            return self._step_shift(ctx)
        if self.state == ENGAGE:
            return self._step_engage(ctx)
        return 0.0, 0.0, 0.0

    def _is_launch_gear(self) -> bool:
        limp = self.faults.limp_home
        return self.gear in (1, REVERSE) or limp in ('odd', 'even')

    def _gear_to_engage(self, ctx: '_Context', forward: bool, reverse: bool) -> int:
        sel = self.calibration.main.selection
        speed = ctx.speed
        limp = ctx.limp
        if reverse:
            return REVERSE if speed <= sel.reverse_max_speed_mps else NEUTRAL
        if not forward or speed < -sel.reverse_max_speed_mps:
            return NEUTRAL
        if limp in ('odd', 'even'):
            return self._limp_gear(limp)
        schedule = self.auto.schedule
        gear = schedule.gear_for_speed(max(speed, 0.0), ctx.inputs.throttle)
        # Never engage a gear that would lug or over-rev; 1st below the launch speed.
        while gear > 1 and self.ratios.engine_speed_at(gear, speed) < sel.upshift_lug_radps:
            gear -= 1
        return gear

    def _limp_gear(self, limp: str) -> int:
        """The fixed gear of limp-home on one half (``protection.limp_odd_gear`` / ``limp_even_gear``)."""
        p = self.calibration.main.protection
        return p.limp_odd_gear if limp == 'odd' else p.limp_even_gear

    def _abandon(self, ctx: '_Context', reason: str) -> None:
        if self.shift is not None:
            self.shift.cancel(self._shift_signals(ctx), reason)
            self._finish_shift()
        self.engage = None
        self._enter_neutral(ctx.inputs.time_s)

    def _enter_neutral(self, now: float) -> None:
        self.state = NEUTRAL_STATE
        self.gear = NEUTRAL
        self.shift = None
        self.engage = None

    def _preselect_neutral(self, ctx: '_Context') -> None:
        speed = ctx.speed
        sel = self.calibration.main.selection
        if ctx.limp == 'neutral':
            return
        if abs(speed) <= sel.reverse_max_speed_mps and ctx.inputs.selector == 'R':
            self.odd_target, self.even_target = 1, REVERSE
            return
        gear = self.auto.schedule.gear_for_speed(max(speed, 0.0))
        if gear % 2:
            self.odd_target, self.even_target = gear, min(gear + 1, TOP_GEAR)
        else:
            self.odd_target, self.even_target = gear - 1, gear

    def _start_engage(self, gear: int, ctx: '_Context', keep_gear: bool = False,
                      recover_engine_first: bool = False) -> None:
        m = self.calibration.main
        creep = 0.0
        if keep_gear:
            creep = 0.0 if ctx.inputs.brake >= m.launch.hold_brake else m.launch.creep_torque_nm
        self.engage = EngageControl(m.launch, self.launch_profile, self.model, gear, ctx.inputs.time_s,
                                    creep_torque_nm=creep, counter_period_s=m.shift.counter_period_s,
                                    recover_engine_first=recover_engine_first)
        self.state = ENGAGE
        self.gear = gear
        self._set_target(gear)
        # The idle shaft holds the next gear ready (the failed half of a limp-home is cleared in step()).
        if gear == REVERSE:
            self.odd_target = 1
        elif shaft_of(gear) == 'odd':
            if self.even_target in (NEUTRAL, REVERSE):
                self.even_target = min(gear + 1, TOP_GEAR)
        elif self.odd_target == NEUTRAL:
            self.odd_target = max(gear - 1, 1)

    def _set_target(self, gear: int) -> None:
        if shaft_of(gear) == 'odd':
            self.odd_target = gear
            if self.even_target == REVERSE and gear == 5:
                self.even_target = NEUTRAL
        else:
            self.even_target = gear
            if gear == REVERSE and self.odd_target == 5:
                self.odd_target = NEUTRAL

    def _step_engage(self, ctx: '_Context') -> tuple[float, float, float]:
        inputs = ctx.inputs
        engage = self.engage
        shaft = shaft_of(self.gear)
        meshed = (ctx.odd_meshed if shaft == 'odd' else ctx.even_meshed) == self.gear
        sig = EngageSignals(time_s=inputs.time_s, dt=ctx.dt, engine_speed_radps=inputs.engine_speed_radps,
                            shaft_speed_radps=inputs.shaft_speed(shaft), demand_torque_nm=ctx.demand,
                            throttle=inputs.throttle, brake=inputs.brake, speed_mps=abs(ctx.speed),
                            gear_meshed=meshed)
        before = engage.last_launch
        unlocked_before = before is not None and before.lockup_s is None
        pressure = engage.step(sig)
        launch = engage.last_launch
        if launch is not None:
            if launch is not before:
                self.launch_records.append(launch)
            if launch.lockup_s is not None and (launch is not before or unlocked_before):
                self._launches_locked.append(launch)
        if engage.locked:
            self.state = DRIVE
            self._gear_since = inputs.time_s
            self.engage = None
        p1, p2 = decide(NEUTRAL, self.gear).pressures(active_pa=pressure)
        return p1, p2, 0.0

    def _gear_request(self, ctx: '_Context') -> GearRequest | None:
        if ctx.limp != 'none' or self.gear == REVERSE:
            return None
        inputs = ctx.inputs
        time_in_gear = inputs.time_s - self._gear_since
        if self.mode == 'manual' or inputs.selector == 'M':
            return self.manual.decide(self.gear, ctx.up_edge, ctx.down_edge, ctx.speed, inputs.engine_speed_radps)
        return self.auto.decide(self.gear, inputs.throttle, inputs.brake, ctx.speed, inputs.engine_speed_radps,
                                time_in_gear)

    def _can_shift(self, target: int) -> bool:
        return 1 <= target <= TOP_GEAR and shaft_of(target) != shaft_of(self.gear)

    def _preselect_drive(self, ctx: '_Context') -> None:
        if ctx.limp != 'none' or self.gear == REVERSE:
            return
        inputs = ctx.inputs
        idle = other_shaft(shaft_of(self.gear))
        if self.mode == 'manual' or inputs.selector == 'M':
            # Manual: hold ready the gear the driver will most likely ask for next.
            pulling = inputs.throttle > self.calibration.main.selection.lift_off_throttle
            candidate = self.manual.preselect(self.gear, pulling)
        else:
            candidate = self.auto.preselect(self.gear, inputs.throttle, inputs.brake, ctx.speed)
        current = self.odd_target if idle == 'odd' else self.even_target
        if candidate == current:
            self._preselect_candidate = candidate
            return
        now = inputs.time_s
        if candidate != self._preselect_candidate:
            self._preselect_candidate = candidate
            self._preselect_since = now
        sel = self.calibration.main.selection
        braking = inputs.brake >= sel.brake_threshold
        if current == NEUTRAL or braking or now - self._preselect_since >= sel.preselect_persistence_s - 1e-9:
            self._set_target(candidate)

    def _start_shift(self, request: GearRequest, ctx: '_Context') -> None:
        target = request.target
        self._set_target(target)
        if target > self.gear:
            profile = self.upshift_profile
        elif ctx.demand > self.calibration.main.shift.power_on_torque_nm:
            profile = self.downshift_power_on_profile
        else:
            profile = self.downshift_power_off_profile
        m = self.calibration.main
        self.shift = ClutchToClutchShift(m.shift, self.model, self.ratios, m.vehicle.engine_inertia_kgm2, profile,
                                         self.gear, target, request.trigger, self._shift_signals(ctx, target))
        self.state = SHIFT

    def _shift_signals(self, ctx: '_Context', target: int | None = None) -> ShiftSignals:
        inputs = ctx.inputs
        shift = self.shift
        from_gear = self.gear
        to_gear = target if target is not None else (shift.to_gear if shift else self.gear)
        off_shaft = shaft_of(from_gear) if from_gear else 'odd'
        on_shaft = shaft_of(to_gear) if to_gear else 'even'
        meshed = (ctx.odd_meshed if on_shaft == 'odd' else ctx.even_meshed) == to_gear
        wanted = to_gear
        if shift is not None and not shift.done:
            wanted = self._still_wanted(ctx, from_gear, to_gear, shift.record.trigger)
        return ShiftSignals(
            time_s=inputs.time_s, dt=ctx.dt, engine_speed_radps=inputs.engine_speed_radps,
            engine_torque_nm=inputs.engine_torque_nm, demand_torque_nm=ctx.demand,
            offgoing_shaft_speed_radps=inputs.shaft_speed(off_shaft),
            oncoming_shaft_speed_radps=inputs.shaft_speed(on_shaft), output_speed_radps=inputs.output_speed_radps,
            oncoming_meshed=meshed,
            offgoing_pressure_pa=inputs.applied_pressure(1 if off_shaft == 'odd' else 2),
            oncoming_pressure_pa=inputs.applied_pressure(1 if on_shaft == 'odd' else 2),
            throttle=inputs.throttle, speed_mps=ctx.speed, wanted_gear=wanted,
            offgoing_reference_radps=self._wheel_reference(from_gear, inputs),
            oncoming_reference_radps=self._wheel_reference(to_gear, inputs))

    def _wheel_reference(self, gear: int, inputs: TcuInputs) -> float | None:
        """A shaft's speed as the wheels see it (gear ratio x final drive x wheel speed): the shift control's
        reference, free of the ringing of the light output group.

        A wheel speed under suspicion is not used: once ``WHEEL_SPEED`` is set, or while the wheel speed
        disagrees with the output speed *and* with the vehicle speed of the bus (the ESP's vehicle reference)
        before the debounce has decided which sensor failed. Its substitute is the vehicle speed, if that
        agrees with the output speed -- not the output speed itself, which rings with the clutch it would
        control -- else None (the shift control uses the shaft's own speed). A dead wheel sensor read as a
        reference of 0 had slammed the on-coming clutch of a brake downshift."""
        if not gear:
            return None
        wheel, output = inputs.wheel_speed_radps, inputs.output_speed_radps
        agree = self.plausibility.speeds_agree
        from_bus = inputs.vehicle_speed_mps / self.ratios.rolling_radius_m
        failed = self.faults.active and Fault.WHEEL_SPEED in self.faults.active
        if failed or not (agree(output, wheel) or agree(from_bus, wheel)):
            if not agree(output, from_bus):
                return None
            wheel = from_bus
        return self.ratios.shaft_speed(gear, wheel)

    def _still_wanted(self, ctx: '_Context', from_gear: int, to_gear: int, trigger: str) -> int:
        """The target, or ``from_gear`` when the driver has changed their mind (change-of-mind abort)."""
        inputs = ctx.inputs
        if trigger in ('overrev', 'lug'):
            return to_gear
        if trigger == 'manual':
            opposite = ctx.down_edge if to_gear > from_gear else ctx.up_edge
            return from_gear if opposite else to_gear
        step = self.auto.schedule.scheduled_step(from_gear, inputs.throttle, ctx.speed)
        if to_gear > from_gear:
            kickdown = self.auto.kickdown_latched and not self.auto.kickdown_served
            return from_gear if (kickdown or step < 0) else to_gear
        if trigger == 'kickdown':
            released = inputs.throttle < self.calibration.main.selection.kickdown_release_throttle
            return from_gear if released else to_gear
        if trigger == 'brake':
            return to_gear
        return from_gear if step > 0 else to_gear

    def _step_shift(self, ctx: '_Context') -> tuple[float, float, float]:
        shift = self.shift
        sig = self._shift_signals(ctx)
        if shift.phase == 'fill' or shift.phase == 'preselect':
            self._reclassify(shift, sig)
        out = shift.step(sig)
        roles = decide(shift.from_gear, shift.to_gear)
        p1, p2 = roles.pressures(offgoing_pa=out.offgoing_pa, oncoming_pa=out.oncoming_pa)
        reduction = out.torque_reduction_nm
        if shift.done:
            p1, p2, reduction = self._finish_shift(ctx)
        return p1, p2, reduction

    def _reclassify(self, shift: ClutchToClutchShift, sig: ShiftSignals) -> None:
        """Until the torque or speed phase starts, a downshift follows the driver's present torque demand."""
        if shift.upshift:
            return
        power_on = sig.demand_torque_nm > shift.cal.power_on_torque_nm
        if power_on != shift.power_on:
            shift.power_on = power_on
            shift.speed_first = power_on
            shift.kind = shift.record.kind = f'power_{"on" if power_on else "off"}_downshift'
            shift.profile = self.downshift_power_on_profile if power_on else self.downshift_power_off_profile
            shift.record.profile = shift.profile.name

    def _finish_shift(self, ctx: '_Context' | None = None) -> tuple[float, float, float]:
        shift = self.shift
        self.shift = None
        self.shift_records.append(shift.record)
        self._unread += 1
        now = shift.record.end_s if shift.record.end_s is not None else self._time
        on_shaft = shaft_of(shift.to_gear)
        faults = self.faults
        if shift.fault == 'sync':
            self._sync_failures[on_shaft] += 1
            if self._sync_failures[on_shaft] >= self.calibration.main.protection.sync_failures_for_fault:
                faults.set(sync_fault(on_shaft), now, f'gear {shift.to_gear} not confirmed')
        elif 'fill' in shift.record.phase_durations or shift.phase == 'fill':
            self._sync_failures[on_shaft] = 0
        if shift.fault == 'pressure':
            faults.set(pressure_fault(clutch_of(shift.to_gear)), now, shift.record.reason)
        elif shift.fault == 'slip':
            faults.set(slip_fault(clutch_of(shift.to_gear)), now, shift.record.reason)
        elif shift.fault == 'ratio':
            faults.set(ratio_fault(on_shaft), now, shift.record.reason)
        if ctx is None:
            return 0.0, 0.0, 0.0
        if shift.record.result == 'completed':
            self.gear = shift.to_gear
            self.state = DRIVE
            self._gear_since = ctx.inputs.time_s
            hold = self.model.hold_pressure(ctx.demand)
            p1, p2 = decide(self.gear, self.gear).pressures(active_pa=hold)
            return p1, p2, 0.0
        # Cancelled or aborted: back in the old gear.
        self.gear = shift.from_gear
        if shift.relocked:
            self.state = DRIVE
            self._gear_since = ctx.inputs.time_s
            hold = self.model.hold_pressure(ctx.demand)
            p1, p2 = decide(self.gear, self.gear).pressures(active_pa=hold)
            return p1, p2, 0.0
        self._start_engage(self.gear, ctx, keep_gear=True)
        return self._step_engage(ctx)


@dataclass(slots=True)
class _Context:
    """What the drive states of one step read besides the Tcu's own state."""

    inputs: TcuInputs
    dt: float
    demand: float
    speed: float
    up_edge: bool
    down_edge: bool
    limp: str
    odd_meshed: int          # gear meshed on each shaft per the sleeve sensors (0 none), read once a step
    even_meshed: int
