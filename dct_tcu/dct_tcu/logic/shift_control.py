# Copyright 2026 The DCT SIL testbench authors
# SPDX-License-Identifier: Apache-2.0
"""Clutch-to-clutch shift state machine (paper §5, Figs. 3, 5, 8-12; phases after real TCU firmware).

One ``ClutchToClutchShift`` runs one gear change between the two shafts. Its phases:

``preselect``  the target gear is pre-selected on the idle shaft; wait until the sleeve position sensor
               shows it meshed (usually it already is) and, for a gear that meshes only now, another
               ``mesh_settle_s`` for the driveline to settle. Off-going at hold pressure.
``fill``       the on-coming clutch is filled to its kiss level (``fill_level`` x critical pressure for
               ``fill_time_s``, confirmed by its pressure sensor); the off-going pressure drops sharply to
               its release level (``release_level`` x critical -- still above its critical capacity).
``torque``     the crossover (paper §6 rules): rising curve on the on-coming, falling curve on the
               off-going, both as multiples of the critical pressure, so the off-going is released just as
               the on-coming reaches its critical capacity (no tie-up) and is held above its own critical
               capacity before that (no flare). The speed ratio does not change yet (Fig. 5).
``inertia``    the speed change, closed loop on slip: the controlling clutch's torque is the feed-forward
               T_e - I_e (d(slip_target)/dt + d(shaft speed)/dt) (times the profile's ``multiplier``
               curve) plus a PI correction on the slip error, with limited authority. The planned slip
               falls from its value at the phase start to zero over ``inertia_time_per_slip_s`` x slip,
               with a soft onset and a parabolic landing (``slip_trajectory``). Upshifts under power also
               request an engine torque reduction (Fig. 5) from the profile's ``torque_reduction`` curve,
               ramped out over the landing so the engine torque is back at lock-up.
``complete``   lock-up detected: the on-coming slip stayed within ``lock_slip_radps`` for ``lock_count``
               samples, or crossed zero (the paper's counter, Fig. 5 "end of shift"). The on-coming ramps to
               its hold pressure and the torque reduction ramps out; then the ratio is checked (engine and
               shaft speeds against the new gear, +- ``ratio_check_tolerance``).
``abort``      back to the old gear: on-coming ramps to zero, off-going back to hold, until it has
               re-locked.

Order: upshifts (power-on and power-off) and power-off downshifts run torque phase first, then inertia
(the on-coming clutch pulls the engine to the new speed). Power-on downshifts run speed first: the
off-going clutch slips under closed-loop control so that the engine's own torque raises it to the new
gear's speed (inertia phase), then the torque phase hands the torque to the on-coming clutch, which locks.

Timeouts and abort paths (``shift`` calibration):

=========== ===================== ==============================================================
phase       timeout               on timeout / abort condition
=========== ===================== ==============================================================
preselect   preselect_timeout_s   timeout: cancelled, fault 'sync' (the Tcu counts failures per shaft);
                                  the target no longer wanted: cancelled (nothing has moved yet)
fill        fill_timeout_s        timeout (pressure sensor never confirmed): abort, fault 'pressure';
                                  target no longer wanted: abort
torque      torque_timeout_s      timeout (on-coming pressure never reached): abort, fault 'pressure';
                                  target no longer wanted before the point of no return: abort
inertia     inertia_timeout_s     torque-first: the completion ramp forces lock-up (recorded as timed
                                  out); speed-first: abort. Speed-first also aborts when the driver
                                  lifts off (no engine torque left to raise the speed) or the target is
                                  no longer wanted
complete    complete_timeout_s    the clutch did not hold: completed with fault 'slip'
abort       abort_timeout_s       the old clutch did not re-lock: aborted, ``relocked`` False (the Tcu
                                  re-engages through the launch controller)
=========== ===================== ==============================================================

Lift-off during an upshift needs no abort: the critical pressures and the feed-forward follow the engine
torque every step, so the shift carries on as a power-off upshift (``power_changed`` in the record).

Speeds: the slip of a clutch is engine speed minus its input-shaft speed (both sensed); the engine-side
inertia ``vehicle.engine_inertia_kgm2`` is the crank plus the input shaft, which the slipping clutch
decelerates as one body (the input-shaft spring is stiff against the shift's time scale). The input-shaft
sensors ring with the light output group (~35 Hz on the lightly damped output shaft), so the slip
controllers and the crossing test of the lock-up detection use each shaft's speed as the wheels see it
(gear ratio x final drive x wheel speed); the "slip within the band for N samples" test uses the sensors.
A speed-first shift cuts the off-going torque to (1 - KICK) T_e for KICK_S at the start of the speed
phase so the clutch breaks away cleanly; at lock-up the on-coming starts the completion ramp at no less
than COMPLETE_MARGIN x its static critical pressure (the off-going has just been released).
"""

from __future__ import annotations

from dataclasses import dataclass

from .calibration import ShiftCalibration
from .clutch_model import ClutchModel
from .gears import GearRatios, clutch_of, shaft_of
from .pressure_profiles import ShiftProfile, slip_trajectory
from .shift_record import ShiftRecord

PRESELECT, FILL, TORQUE, INERTIA, COMPLETE, ABORT, DONE = (
    'preselect', 'fill', 'torque', 'inertia', 'complete', 'abort', 'done')
PHASES = (PRESELECT, FILL, TORQUE, INERTIA, COMPLETE, ABORT)
REFERENCE_FILTER_S = 0.04   # time constant of the reference-speed acceleration filter
ONSET_FRACTION = 0.15       # first part of the planned speed change: the slip rate builds up
KICK, KICK_S = 0.5, 0.03       # speed first: off-going torque cut to (1 - KICK) T_e for KICK_S
COMPLETE_MARGIN = 1.2          # on-coming at lock-up: at least this x its static critical pressure
SPEED_FIRST_ONSET = 0.3     # speed-first: a slower onset lets the off-going clutch break away smoothly
LANDING_FRACTION = 0.25     # last quarter of the planned speed change: slip rate and torque cut go to zero
RATIO_CHECK_MIN_RADPS = 20.0  # the end-of-shift ratio check judges only shaft speeds above this


@dataclass
class ShiftSignals:
    """What the shift controller reads each step (prepared by the Tcu from ``TcuInputs``)."""

    time_s: float
    dt: float
    engine_speed_radps: float
    engine_torque_nm: float          # actual torque from the ECU (after the reduction in force)
    demand_torque_nm: float          # driver-demanded torque: actual + the reduction in force
    offgoing_shaft_speed_radps: float
    oncoming_shaft_speed_radps: float
    output_speed_radps: float
    oncoming_meshed: bool
    offgoing_pressure_pa: float      # measured
    oncoming_pressure_pa: float      # measured
    # Each shaft's speed as the wheels see it (gear ratio x final drive x wheel speed): free of the ~30 Hz
    # ringing of the light output group, which the shaft sensors see; the slip controllers use these.
    offgoing_reference_radps: float | None = None
    oncoming_reference_radps: float | None = None
    throttle: float = 0.0
    speed_mps: float = 0.0
    wanted_gear: int = 0             # what the gear selection wants now (for change of mind)


@dataclass
class ShiftOutputs:
    offgoing_pa: float = 0.0
    oncoming_pa: float = 0.0
    torque_reduction_nm: float = 0.0


class LockDetector:
    """Lock-up from speeds: |slip| <= threshold for ``count`` samples in a row, or the slip crossed zero.

    A crossing counts only while the reference slip (against the wheel-based shaft speed) is also near zero
    (within ``band``), so the ringing of the shaft sensor alone cannot fake one.
    """

    def __init__(self, threshold_radps: float, count: int, reference_sign: float, band_radps: float) -> None:
        self.threshold = threshold_radps
        self.count = count
        self.sign = reference_sign
        self.band = band_radps
        self.run = 0

    def update(self, slip: float, reference_slip: float | None = None) -> bool:
        near = reference_slip is None or abs(reference_slip) <= self.band
        if self.sign and near and slip * self.sign < -self.threshold:
            return True      # crossed zero: the plant has locked it or will at once
        self.run = self.run + 1 if abs(slip) <= self.threshold else 0
        return self.run >= self.count


def _sign(x: float) -> float:
    return 1.0 if x > 0.0 else -1.0 if x < 0.0 else 0.0


class ClutchToClutchShift:
    """One gear change from ``from_gear`` to ``to_gear`` on the other shaft; ``step`` once per control step."""

    def __init__(self, cal: ShiftCalibration, model: ClutchModel, ratios: GearRatios, engine_inertia_kgm2: float,
                 profile: ShiftProfile, from_gear: int, to_gear: int, trigger: str, sig: ShiftSignals) -> None:
        if shaft_of(from_gear) == shaft_of(to_gear):
            raise ValueError(f'shift {from_gear} -> {to_gear} stays on one shaft')
        self.cal = cal
        self.model = model
        self.ratios = ratios
        self.inertia = engine_inertia_kgm2
        self.profile = profile
        self.from_gear, self.to_gear = from_gear, to_gear
        self.offgoing_clutch, self.oncoming_clutch = clutch_of(from_gear), clutch_of(to_gear)
        self.upshift = abs(ratios.gear[to_gear]) < abs(ratios.gear[from_gear])
        self.power_on = sig.demand_torque_nm > cal.power_on_torque_nm
        self.speed_first = (not self.upshift) and self.power_on
        self.kind = f'power_{"on" if self.power_on else "off"}_{"upshift" if self.upshift else "downshift"}'
        self.phase = PRESELECT
        self.phase_start_s = sig.time_s
        self.record = ShiftRecord(kind=self.kind, trigger=trigger, from_gear=from_gear, to_gear=to_gear,
                                  profile=profile.name, start_s=sig.time_s, start_speed_mps=sig.speed_mps,
                                  start_throttle=sig.throttle)
        self.relocked = True
        self.fault = ''             # '', 'sync', 'pressure', 'slip', 'ratio'
        self._lock: LockDetector | None = None
        self._entry_on = self._entry_off = self._entry_reduction = 0.0
        self._last = ShiftOutputs()
        self._slip0 = 0.0
        self._inertia_time = 0.0
        self._integral = 0.0
        self._ref_prev: float | None = None
        self._meshed_since: float | None = None
        self._ref_accel = 0.0

    # ------------------------------------------------------------------------------ helpers
    @property
    def done(self) -> bool:
        return self.phase == DONE

    @property
    def result(self) -> str:
        return self.record.result

    def _enter(self, phase: str, sig: ShiftSignals) -> None:
        durations = self.record.phase_durations
        durations[self.phase] = durations.get(self.phase, 0.0) + (sig.time_s - self.phase_start_s)
        self.phase = phase
        self.phase_start_s = sig.time_s
        self._entry_on, self._entry_off = self._last.oncoming_pa, self._last.offgoing_pa
        self._entry_reduction = self._last.torque_reduction_nm
        slip_on = sig.engine_speed_radps - sig.oncoming_shaft_speed_radps
        band = self.cal.sync_slip_radps
        ref_on = self._reference_slip(sig, True)
        ref_off = self._reference_slip(sig, False)
        if phase in (COMPLETE,):
            self._lock = LockDetector(2.0 * self.cal.lock_slip_radps, self.cal.lock_count, 0.0, band)
        elif phase == ABORT:
            self._lock = LockDetector(self.cal.lock_slip_radps, self.cal.lock_count, _sign(ref_off), band)
        elif phase == TORQUE and self.speed_first:
            # The speed phase leaves the engine at (about) the new gear's speed, from either side: lock-up is
            # the slip staying inside the band, not a crossing.
            self._lock = LockDetector(self.cal.lock_slip_radps, self.cal.lock_count, 0.0, band)
        elif phase in (TORQUE, INERTIA):
            self._lock = LockDetector(self.cal.lock_slip_radps, self.cal.lock_count, _sign(ref_on), band)
        if phase == INERTIA:
            slip_on = ref_on
            self._slip0 = slip_on
            self._integral = 0.0
            if self.speed_first:
                span = slip_on - self.cal.speed_first_offset_radps
            else:
                span = slip_on
            self._inertia_time = self.profile.inertia_time_s(span)

    def _finish(self, sig: ShiftSignals, result: str, reason: str = '') -> None:
        self._enter(DONE, sig)
        self.record.end_s = sig.time_s
        self.record.result = result
        if reason and not self.record.reason:
            self.record.reason = reason

    @staticmethod
    def _reference_slip(sig: ShiftSignals, oncoming: bool) -> float:
        reference = sig.oncoming_reference_radps if oncoming else sig.offgoing_reference_radps
        if reference is None:
            reference = sig.oncoming_shaft_speed_radps if oncoming else sig.offgoing_shaft_speed_radps
        return sig.engine_speed_radps - reference

    def _track_reference(self, sig: ShiftSignals) -> None:
        """Filtered acceleration of the on-coming shaft's reference speed (the vehicle's acceleration)."""
        reference = sig.oncoming_reference_radps
        if reference is None:
            reference = sig.oncoming_shaft_speed_radps
        if self._ref_prev is not None and sig.dt > 0.0:
            raw = (reference - self._ref_prev) / sig.dt
            alpha = sig.dt / (REFERENCE_FILTER_S + sig.dt)
            self._ref_accel += alpha * (raw - self._ref_accel)
        self._ref_prev = reference

    def _timed_out(self, sig: ShiftSignals, limit: float) -> bool:
        if sig.time_s - self.phase_start_s >= limit - 1e-9:
            self.record.timed_out.append(self.phase)
            return True
        return False

    def _counter(self, sig: ShiftSignals) -> float:
        return (sig.time_s - self.phase_start_s) / self.cal.counter_period_s

    def _ramp(self, sig: ShiftSignals, start: float, end: float, duration: float) -> float:
        x = min((sig.time_s - self.phase_start_s) / duration, 1.0) if duration > 0.0 else 1.0
        return start + (end - start) * x

    def _follows(self, commanded: float, measured: float) -> bool:
        return commanded <= 1e3 or measured >= self.cal.pressure_follow_ratio * commanded

    def cancel(self, sig: ShiftSignals, reason: str) -> None:
        """Stop at once (neutral selected, fault): the Tcu takes over the clutches."""
        if not self.done:
            self._finish(sig, 'aborted', reason)
            self.relocked = False

    # --------------------------------------------------------------------------------- step
    def step(self, sig: ShiftSignals) -> ShiftOutputs:
        cal, model, prof = self.cal, self.model, self.profile
        slip_on = sig.engine_speed_radps - sig.oncoming_shaft_speed_radps
        slip_off = sig.engine_speed_radps - sig.offgoing_shaft_speed_radps
        demand = sig.demand_torque_nm
        power_on = demand > cal.power_on_torque_nm
        if power_on != self.power_on:
            self.record.power_changed = True
        crit_on = model.critical_pressure(demand, slip_on)
        crit_off = model.critical_pressure(demand, 0.0)
        hold_off = model.hold_pressure(demand)
        wanted = sig.wanted_gear
        out = ShiftOutputs()
        self._book(sig, slip_on, slip_off)
        self._track_reference(sig)

        if self.phase == PRESELECT:
            out.offgoing_pa = hold_off
            if wanted != self.to_gear:
                self._finish(sig, 'cancelled', 'target no longer wanted')
            elif sig.oncoming_meshed:
                # A gear that has just meshed rings the light output group: let it settle first.
                if self._meshed_since is None:
                    self._meshed_since = sig.time_s
                if sig.time_s == self.record.start_s or sig.time_s - self._meshed_since >= cal.mesh_settle_s - 1e-9:
                    self._enter(FILL, sig)
            elif self._timed_out(sig, cal.preselect_timeout_s):
                self.fault = 'sync'
                self._finish(sig, 'cancelled', 'synchronizer did not confirm the target gear')
        if self.phase == FILL:
            out.offgoing_pa = prof.release_level * crit_off
            out.oncoming_pa = prof.fill_level * crit_on
            elapsed = sig.time_s - self.phase_start_s
            if wanted != self.to_gear:
                self._enter(ABORT, sig)
                self.record.reason = 'target no longer wanted'
            elif elapsed >= prof.fill_time_s - 1e-9 and self._follows(self._last.oncoming_pa, sig.oncoming_pressure_pa):
                self._enter(INERTIA if self.speed_first else TORQUE, sig)
            elif self._timed_out(sig, cal.fill_timeout_s):
                self.fault = 'pressure'
                self.record.reason = 'on-coming pressure did not follow the fill'
                self._enter(ABORT, sig)
        if self.phase == TORQUE:
            out = self._torque_phase(sig, slip_on, slip_off, crit_on, crit_off, wanted)
        if self.phase == INERTIA:
            out = self._inertia_phase(sig, slip_on, slip_off, demand, crit_on, wanted)
        if self.phase == COMPLETE:
            out = self._complete_phase(sig, slip_on, demand)
        if self.phase == ABORT:
            out = ShiftOutputs(offgoing_pa=self._ramp(sig, self._entry_off, hold_off, cal.abort_ramp_s),
                               oncoming_pa=self._ramp(sig, self._entry_on, 0.0, cal.abort_ramp_s))
            ramped = sig.time_s - self.phase_start_s >= cal.abort_ramp_s - 1e-9
            locked = self._lock.update(slip_off, self._reference_slip(sig, False))
            if ramped and locked:
                self._finish(sig, 'aborted')
            elif self._timed_out(sig, cal.abort_timeout_s):
                self.relocked = False
                self._finish(sig, 'aborted')
        if self.phase == DONE:
            out = ShiftOutputs()
        cap = model.max_pressure_pa
        out.offgoing_pa = min(max(out.offgoing_pa, 0.0), cap)
        out.oncoming_pa = min(max(out.oncoming_pa, 0.0), cap)
        out.torque_reduction_nm = max(out.torque_reduction_nm, 0.0)
        self._last = out
        return out

    def _book(self, sig: ShiftSignals, slip_on: float, slip_off: float) -> None:
        rec = self.record
        if self.phase not in (PRESELECT, DONE):
            rec.peak_slip_radps = max(rec.peak_slip_radps, abs(slip_on))
            direction = 1.0 if self.upshift else -1.0
            rec.peak_flare_radps = max(rec.peak_flare_radps, direction * slip_off)
        model = self.model
        e_on = model.torque_at(sig.oncoming_pressure_pa, slip_on) * abs(slip_on) * sig.dt
        e_off = model.torque_at(sig.offgoing_pressure_pa, slip_off) * abs(slip_off) * sig.dt
        if abs(slip_off) <= self.cal.lock_slip_radps:
            e_off = 0.0
        if abs(slip_on) <= self.cal.lock_slip_radps:
            e_on = 0.0
        for clutch, energy in ((self.oncoming_clutch, e_on), (self.offgoing_clutch, e_off)):
            if clutch == 1:
                rec.clutch1_energy_j += energy
            else:
                rec.clutch2_energy_j += energy

    # ------------------------------------------------------------------------------ phases
    def _torque_phase(self, sig, slip_on, slip_off, crit_on, crit_off, wanted) -> ShiftOutputs:
        cal, prof = self.cal, self.profile
        k = self._counter(sig)
        out = ShiftOutputs()
        if self.speed_first:
            # Hand the torque from the slipping off-going clutch to the on-coming one at (nearly) zero slip.
            start = prof.falling.ys[0] or 1.0
            out.offgoing_pa = prof.falling(k) / start * self._entry_off
            extra = max(k - prof.torque_phase_counts, 0.0) * cal.counter_period_s / cal.complete_ramp_s
            out.oncoming_pa = (prof.rising(k) + extra) * crit_on
            if self._lock.update(slip_on, self._reference_slip(sig, True)):
                self._mark_lockup(sig)
                self._enter(COMPLETE, sig)
            elif self._timed_out(sig, cal.torque_timeout_s):
                self._mark_lockup(sig)
                self._enter(COMPLETE, sig)
            return out
        out.oncoming_pa = prof.rising(k) * crit_on
        out.offgoing_pa = prof.falling(k) * crit_off
        before_ponr = k < cal.point_of_no_return * prof.torque_phase_counts
        direction = 1.0 if self.upshift else -1.0
        ref_off = self._reference_slip(sig, False)
        if wanted != self.to_gear and before_ponr:
            self.record.reason = 'target no longer wanted'
            self._enter(ABORT, sig)
        elif self._lock.update(slip_on, self._reference_slip(sig, True)):
            self._mark_lockup(sig)
            self._enter(COMPLETE, sig)
        elif k >= prof.torque_phase_counts and self._follows(self._last.oncoming_pa, sig.oncoming_pressure_pa):
            self._enter(INERTIA, sig)
        elif direction * ref_off < -cal.sync_slip_radps and k >= 0.5 * prof.torque_phase_counts:
            # The engine already moves towards the new gear's speed: the off-going has let go.
            self._enter(INERTIA, sig)
        elif self._timed_out(sig, cal.torque_timeout_s):
            self.fault = 'pressure'
            self.record.reason = 'on-coming pressure did not reach its critical level'
            self._enter(ABORT, sig)
        return out

    def _inertia_phase(self, sig, slip_on, slip_off, demand, crit_on, wanted) -> ShiftOutputs:
        cal, prof, model = self.cal, self.profile, self.model
        k = self._counter(sig)
        t = sig.time_s - self.phase_start_s
        tau = t / self._inertia_time
        # Speed first: no soft onset, so the off-going clutch breaks away at once instead of sticking and
        # slipping around zero slip.
        s, ds = slip_trajectory(tau, start_fraction=SPEED_FIRST_ONSET if self.speed_first else ONSET_FRACTION,
                                end_fraction=LANDING_FRACTION)
        out = ShiftOutputs()
        ref_slip = self._reference_slip(sig, True)
        # The engine must follow the planned slip plus the new gear's own speed change (vehicle acceleration).
        engine_accel_extra = self._ref_accel
        if self.speed_first:
            offset = cal.speed_first_offset_radps
            span = self._slip0 - offset
            target = offset + span * s
            rate = span * ds / self._inertia_time          # > 0: the engine speeds up
            feed_forward = (sig.engine_torque_nm - self.inertia * (rate + engine_accel_extra)) * prof.multiplier(k)
            error = ref_slip - target                         # engine ahead of plan -> more off-going torque
            torque = max(feed_forward + self._feedback(error, feed_forward, sig.dt), 0.0)
            if t < KICK_S:
                torque = min(torque, (1.0 - KICK) * max(sig.engine_torque_nm, 0.0))
            out.offgoing_pa = model.pressure_for(torque, slip_off)
            out.oncoming_pa = prof.fill_level * crit_on
            if ref_slip >= -cal.sync_slip_radps:
                self._enter(TORQUE, sig)
            elif demand <= cal.power_on_torque_nm:
                self.record.reason = 'driver lifted off during a power-on downshift'
                self._enter(ABORT, sig)
            elif wanted != self.to_gear:
                self.record.reason = 'target no longer wanted'
                self._enter(ABORT, sig)
            elif self._timed_out(sig, cal.inertia_timeout_s):
                self.record.reason = 'speed phase timed out'
                self._enter(ABORT, sig)
            return out
        direction = _sign(self._slip0) or (1.0 if self.upshift else -1.0)
        target = self._slip0 * s
        rate = self._slip0 * ds / self._inertia_time          # d(slip)/dt planned
        feed_forward = (sig.engine_torque_nm - self.inertia * (rate + engine_accel_extra)) * prof.multiplier(k)
        error = (ref_slip - target) * direction              # behind plan -> more on-coming torque
        magnitude = max(direction * feed_forward + self._feedback(error, feed_forward, sig.dt), 0.0)
        out.oncoming_pa = model.pressure_for(magnitude, slip_on)
        out.offgoing_pa = 0.0
        if self.upshift and self.power_on and demand > cal.power_on_torque_nm:
            # The reduction ramps out over the landing of the slip trajectory, so that the engine torque is
            # back when the clutch locks (no torque step at lock-up).
            landing = min(max((1.0 - tau) / LANDING_FRACTION, 0.0), 1.0)
            out.torque_reduction_nm = prof.torque_reduction(k) * demand * landing
        if self._lock.update(slip_on, ref_slip):
            self._mark_lockup(sig)
            self._enter(COMPLETE, sig)
        elif self._timed_out(sig, cal.inertia_timeout_s):
            self.record.reason = 'inertia phase timed out: lock-up forced'
            self._mark_lockup(sig)
            self._enter(COMPLETE, sig)
        return out

    def _feedback(self, error: float, feed_forward: float, dt: float) -> float:
        c = self.profile.cal
        limit = c.feedback_authority * max(abs(feed_forward), self.model.cal.torque_floor_nm)
        self._integral += error * dt
        if c.feedback_ki_nm_per_rad > 0.0:   # anti-windup: the integral alone never exceeds the authority
            bound = limit / c.feedback_ki_nm_per_rad
            self._integral = min(max(self._integral, -bound), bound)
        correction = c.feedback_kp_nm_per_radps * error + c.feedback_ki_nm_per_rad * self._integral
        return min(max(correction, -limit), limit)

    def _mark_lockup(self, sig: ShiftSignals) -> None:
        if self.record.lockup_s is None:
            self.record.lockup_s = sig.time_s

    def _complete_phase(self, sig, slip_on, demand) -> ShiftOutputs:
        cal, model = self.cal, self.model
        hold = model.hold_pressure(demand)
        # The off-going is out now: the on-coming takes the whole torque at once (with margin), then ramps
        # to its hold pressure.
        start = max(self._entry_on, COMPLETE_MARGIN * model.critical_pressure(demand, 0.0))
        out = ShiftOutputs(oncoming_pa=self._ramp(sig, start, max(hold, start), cal.complete_ramp_s),
                           offgoing_pa=0.0,
                           torque_reduction_nm=self._ramp(sig, self._entry_reduction, 0.0, cal.complete_ramp_s))
        ramped = sig.time_s - self.phase_start_s >= cal.complete_ramp_s - 1e-9
        locked = self._lock.update(slip_on)
        if ramped and locked:
            ok = self._ratio_matches(sig)
            self.record.ratio_ok = ok
            if not ok:
                self.fault = 'ratio'
                self.record.reason = 'speeds do not match the new gear ratio'
            self._finish(sig, 'completed')
        elif self._timed_out(sig, cal.complete_timeout_s):
            self.fault = 'slip'
            self.record.ratio_ok = False
            self._finish(sig, 'completed', 'on-coming clutch did not hold after lock-up')
        return out

    def _ratio_matches(self, sig: ShiftSignals) -> bool:
        """After the shift: engine ~ on-coming shaft ~ gear ratio x output, each within the tolerance.

        A shaft that misses gear x output but matches the wheels' reference (``oncoming_reference_radps``)
        is not a ratio fault of its half: the output speed sensor is then the suspect, and the TCU's
        output/wheel vote names it (OUTPUT_SPEED) -- a stuck output sensor had set the on-coming half's
        ratio fault and sent the TCU to limp-home on the other half."""
        tol = self.cal.ratio_check_tolerance
        expected_shaft = self.ratios.shaft_speed(self.to_gear, sig.output_speed_radps)
        shaft = sig.oncoming_shaft_speed_radps
        if abs(expected_shaft) < RATIO_CHECK_MIN_RADPS:
            return True      # too slow to judge

        def near(reference):
            return abs(reference) >= RATIO_CHECK_MIN_RADPS and abs(shaft - reference) <= tol * abs(reference)

        wheels = sig.oncoming_reference_radps
        on_ratio = near(expected_shaft) or (wheels is not None and near(wheels))
        return on_ratio and abs(sig.engine_speed_radps - shaft) <= tol * abs(shaft)
