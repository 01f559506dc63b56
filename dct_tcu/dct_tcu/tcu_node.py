# Copyright 2026 The DCT SIL testbench authors
# SPDX-License-Identifier: Apache-2.0
"""The TCU node ``dct_tcu``: a thin ROS 2 shell around the TCU logic core (:mod:`dct_tcu.logic`).

It decodes the plant state (:mod:`dct_tcu.state_inputs`, the sensed rows only) and the pedals
(``dct_msgs_py.conversions.joy_to_pedals``), calls ``Tcu.step`` once per control step and publishes
the command, the TCU status and ``/diagnostics``; the control decisions are the core's. Topics, rows
and QoS are the contract in :mod:`dct_msgs_py`.

Lockstep, admission by stamp and the end of a communication gap follow the rules of every node in the TCU's
seat, :mod:`dct_tcu.lockstep_pairing` (its parameters: ``wait_for_pedals``, ``control_period_s``). With
``wait_for_pedals: true``, the default, the core steps on ``state(t_k)`` and ``pedals(t_k)`` -- header stamps
equal -- and ``command(t_k)`` goes out stamped ``t_k``; with ``wait_for_pedals: false`` (no scenario node)
each state is answered at once with the last valid pedals received. At the end of a gap (a state and pedals
stamped alike, later than the next step, and the plant's ``/clock`` there) the core sees the jump of its
sample time (``INPUT_STALE``, limp-home neutral until its recovery time has passed); WARN ``dct_tcu:
lockstep`` at that step (OK again at the next one), ``lockstep_gaps`` in the heartbeat summary. A state that
has waited ``long_wait_s`` (wall clock) for its pedals: WARN ``dct_tcu: lockstep`` (OK again at the next
answer).

Bad input never stops the node and every state is answered, so the lockstep cannot deadlock:

* a sensed row missing or duplicated, an array of the wrong length, NaN or infinity: the unreadable
  values go to the core as NaN, which sets ``INPUT_INVALID`` and goes safe (both clutches open, gear
  targets kept, no torque request, until ``protection.recovery_time_s`` of good inputs); the node
  also forces that command for the bad step itself. ERROR ``dct_tcu: state`` names row and value;
* a physically implausible sensed value (outside the ranges the calibration gives,
  :mod:`dct_tcu.logic.input_plausibility`): the core's ``INPUT_INVALID`` as for NaN (no estimate --
  clutch temperature, slip -- is updated from it), ERROR ``dct_tcu: state`` naming field and value,
  ``input_fault`` ``state_implausible``; recovery as above once the values are plausible again;
* a state stamped other than the next step (stale, future, a restarted plant): refused by the lockstep's
  rules, not answered (a restarted plant needs a restarted TCU node), unless it ends a gap;
* rejected pedals (a decoding error, throttle or brake outside 0..1): the last valid pedals are used
  (the plant does the same), ERROR ``dct_tcu: pedals``; the stamp still completes the pairing;
* an exception inside the core or a non-finite command: the safe command, ERROR ``dct_tcu: state``.

``/dct/tcu/status`` (DiagnosticArray, stamped with the step's simulated time) carries the status
``dct_tcu`` whenever one of its keys other than the temperatures changes, and as a heartbeat every
``heartbeat_period_s`` of simulated time; a finished shift adds a status ``dct_tcu: shift`` with
every field of its ``ShiftRecord``, and a launch whose clutch locked up a status ``dct_tcu: launch``
with every field of its ``LaunchRecord`` (and ``time_to_lock_s``), both in the message of that step.
``/diagnostics``: ``dct_tcu: state``, ``dct_tcu: pedals``, ``dct_tcu: faults``, ``dct_tcu: lockstep``
on events, all of them plus the summary ``dct_tcu`` in the heartbeat. The names are the contract's
(:mod:`dct_msgs_py.rows`). Value formats: see :func:`value_text`.
"""

from __future__ import annotations

import math
import sys
import time
from operator import attrgetter

from rclpy.clock import Clock, ClockType
from rclpy.node import Node

from dct_msgs_py import admission
from dct_msgs_py import conversions as conv
from dct_msgs_py import qos, rows, topics
from dct_msgs_py.node_support import configure_or_destroy, descriptor, run_main

from .lockstep_pairing import LockstepPairing
from .logic import CalibrationError, Fault, Tcu, TcuOutput, load_calibration
from .logic.calibration import MODES
from .logic.profile_selection import (PROFILE_FAMILIES, TcuConfigurationError, check_mode, profile_tables,
                                      resolve_profiles)
from .seat_diagnostics import SeatDiagnostics, pairing_values, value_text
from .state_inputs import StateDecoder, to_inputs

NODE_NAME = 'dct_tcu'
OK, WARN, ERROR = 0, 1, 2

SUPERVISION_PERIOD_S = 0.25   # wall clock


# The TcuStatus fields whose change publishes a status at once: all but the temperature estimates,
# which change every step and go out with the heartbeat. Read every step, hence one attrgetter.
_STATUS_CHANGE_FIELDS = attrgetter(
    'mode', 'selector', 'gear', 'target_gear', 'shift_phase', 'fault', 'state', 'engage_state', 'shift_kind',
    'faults', 'limp_home', 'odd_gear_target', 'even_gear_target', 'clutch1_thermal', 'clutch2_thermal',
    'kickdown', 'last_refusal', 'input_problems')


class TcuNode(Node):
    """The ``dct_tcu`` node. ``**kwargs`` go to :class:`rclpy.node.Node` (context, parameter_overrides...).

    Raises ``CalibrationError`` (calibration file: names file, field and value) or
    :class:`TcuConfigurationError` (node parameter) from the constructor when it cannot start; the node
    is destroyed first.
    """

    def __init__(self, **kwargs):
        super().__init__(NODE_NAME, **kwargs)
        configure_or_destroy(self, self._configure)

    # ------------------------------------------------------------------------------ set-up
    def _configure(self):
        self.declare_parameter('calibration_file', '', descriptor(
            "TCU calibration: the main file (tcu.yaml layout; the schedule and profile files it names are "
            "read from its folder). '' = the packaged dct_tcu/config/tcu.yaml.", read_only=True))
        path = self.get_parameter('calibration_file').value
        self.calibration = load_calibration(path or None)        # CalibrationError names file, field, value
        self.calibration_file = self.calibration.source or path or '(packaged default)'
        tables = profile_tables(self.calibration)
        defaults = self.calibration.main.defaults
        all_names = sorted({name for table in tables.values() for name in table})

        self.declare_parameter('mode', defaults.mode, descriptor(
            "Shift mode: 'comfort' or 'sport' (the schedule of that name) or 'manual' (paddles; the selector "
            "in M gives manual too). Default: the calibration's defaults.mode. Live.",
            constraints=f'one of {", ".join(MODES)}'))
        self.declare_parameter('profile', '', descriptor(
            "Profile name applied to every profile family that has a set of this name (the scenario's "
            "tcu_profile), e.g. 'high' -> upshift, 'gentle' -> launch, 'optimal' -> all; a family's own "
            "parameter wins. '' = none. Live (a running shift or launch keeps its profile).",
            constraints=f"'' or one of {', '.join(all_names)}"))
        for family in PROFILE_FAMILIES:
            self.declare_parameter(f'{family}_profile', '', descriptor(
                f"{family.replace('_', ' ').capitalize()} pressure-profile set; '' = from 'profile', else the "
                f"calibration default ({getattr(defaults, family + '_profile')!r}). Live (from the next "
                f"{'launch' if family == 'launch' else 'shift'}).",
                constraints=f"'' or one of {', '.join(sorted(tables[family]))}"))
        self.declare_parameter('wait_for_pedals', True, descriptor(
            'Lockstep: answer a plant state only with the pedals stamped like it (a scenario node answers '
            'every state). false: answer each state at once with the last pedals received.', read_only=True))
        self.declare_parameter('control_period_s', 0.01, descriptor(
            "The plant's control period (s): the step between two plant states. A state is taken only when "
            'stamped one period after the last one (the first: one period).', read_only=True,
            float_range=(0.001, 1.0)))
        self.declare_parameter('heartbeat_period_s', 1.0, descriptor(
            'Simulated time (s) between heartbeats of /dct/tcu/status and /diagnostics (besides the '
            'on-change messages). Live.', float_range=(0.01, 3600.0)))
        self.declare_parameter('long_wait_s', 2.0, descriptor(
            'Lockstep: warn (dct_tcu: lockstep) when a plant state has waited this long (wall clock, s) for '
            'its pedals. Live.', float_range=(0.1, 600.0)))

        get = self.get_parameter
        self.mode_parameter = get('mode').value
        check_mode(self.mode_parameter)
        self.profiles = resolve_profiles(self.calibration, get('profile').value,
                                         {f: get(f'{f}_profile').value for f in PROFILE_FAMILIES})
        self.wait_for_pedals = bool(get('wait_for_pedals').value)
        self.period_ns = conv.seconds_to_ns(get('control_period_s').value)
        self.tcu = Tcu(self.calibration, mode=self.mode_parameter,
                       **{f'{f}_profile': name for f, name in self.profiles.items()})
        self._read_live_parameters()
        self.add_on_set_parameters_callback(self._validate_parameters)
        self.add_post_set_parameters_callback(self._apply_parameters)

        # Lockstep: the pairing of states and pedals (and its counters: answered, refused ...).
        self.pairing = LockstepPairing(self.period_ns, self.get_logger(), answer=self._answer,
                                       resend=self._resend, report_pedals=self._report_pedals,
                                       gap_ended=self._lockstep_gap_ended, wait_for_pedals=self.wait_for_pedals)
        self._decoder = StateDecoder()
        self.last_command = TcuOutput()     # the command of the newest state answered

        # Counters (heartbeat summary), besides the pairing's.
        self.states_rejected = 0            # states with unreadable or implausible sensed values
        self.core_errors = 0
        self.shift_records_published = 0
        self.launch_records_published = 0

        self.input_fault = 'none'           # node-level fault of the last step (status key input_fault)
        self._status_key = None
        self._fault_key = ((), 'none')
        self._status_token = None
        self._heartbeat_bucket = None
        self._long_wait_warned = False
        self._gap_warned_ns = None          # the step whose lockstep status says a gap ended there

        from diagnostic_msgs.msg import DiagnosticArray
        from sensor_msgs.msg import JointState, Joy
        from std_srvs.srv import Trigger

        self._DiagnosticArray = DiagnosticArray
        self.command_pub = self.create_publisher(JointState, topics.TCU_COMMAND, qos.TCU_COMMAND_QOS)
        self.status_pub = self.create_publisher(DiagnosticArray, topics.TCU_STATUS, qos.STATUS_QOS)
        self.diagnostics = SeatDiagnostics(self, rows.DIAG_TCU_STATUSES)
        pairing = self.pairing
        self.state_sub = self.create_subscription(JointState, topics.PLANT_STATE, pairing.on_state,
                                                  qos.PLANT_STATE_QOS, raw=True)
        self.pedals_sub = self.create_subscription(Joy, topics.PEDALS, pairing.on_pedals, qos.PEDALS_QOS, raw=True)
        if self.wait_for_pedals:
            from rosgraph_msgs.msg import Clock as ClockMessage
            self.clock_sub = self.create_subscription(ClockMessage, topics.CLOCK, pairing.on_clock,
                                                      qos.CLOCK_NEWEST_QOS, raw=True)
        self.reset_service = self.create_service(Trigger, '~/reset_faults', self._on_reset_faults)
        self._steady = Clock(clock_type=ClockType.STEADY_TIME)   # timers must not follow /clock
        self._supervision_timer = self.create_timer(SUPERVISION_PERIOD_S, self._supervise, clock=self._steady)
        self.get_logger().info(
            f'TCU ready: calibration {self.calibration_file}, mode {self.tcu.mode}, profiles '
            + ', '.join(f'{f} {n}' for f, n in self.profiles.items())
            + f', wait_for_pedals {str(self.wait_for_pedals).lower()}')

    # -------------------------------------------------------------------------- parameters
    def _read_live_parameters(self):
        self.heartbeat_ns = conv.seconds_to_ns(self.get_parameter('heartbeat_period_s').value)
        self.long_wait_s = self.get_parameter('long_wait_s').value

    def _validate_parameters(self, parameters):
        """Refuse an unknown mode or profile name (with the reason); ranges and read-only are rclpy's."""
        from rcl_interfaces.msg import SetParametersResult

        new = {p.name: p.value for p in parameters}
        try:
            if 'mode' in new:
                check_mode(new['mode'])
            if 'profile' in new or any(f'{f}_profile' in new for f in PROFILE_FAMILIES):
                get = self.get_parameter
                resolve_profiles(self.calibration, new.get('profile', get('profile').value),
                                 {f: new.get(f'{f}_profile', get(f'{f}_profile').value) for f in PROFILE_FAMILIES})
        except TcuConfigurationError as error:
            return SetParametersResult(successful=False, reason=str(error))
        return SetParametersResult(successful=True)

    def _apply_parameters(self, parameters):
        names = {p.name for p in parameters}
        self._read_live_parameters()
        get = self.get_parameter
        changes = []
        if 'mode' in names and get('mode').value != self.mode_parameter:
            self.mode_parameter = get('mode').value
            self.tcu.set_mode(self.mode_parameter)
            changes.append(f'mode {self.mode_parameter}')
        if 'profile' in names or any(f'{f}_profile' in names for f in PROFILE_FAMILIES):
            profiles = resolve_profiles(self.calibration, get('profile').value,
                                        {f: get(f'{f}_profile').value for f in PROFILE_FAMILIES})
            if profiles != self.profiles:
                self.tcu.set_profiles(**profiles)
                changes.extend(f'{f}_profile {n}' for f, n in profiles.items() if n != self.profiles[f])
                self.profiles = profiles
        if changes:
            self.get_logger().info('now ' + ', '.join(changes))
            if self.pairing.last_ns is not None:
                self._publish_status_if_changed(self.pairing.last_ns)

    def _on_reset_faults(self, _request, response):
        before = self.tcu.status().faults
        self.tcu.reset_faults()
        after = self.tcu.status().faults
        response.success = True
        response.message = (f'latched faults cleared: before {list(before)}, active now {list(after)} '
                            '(INPUT_* and OVERTEMP faults clear by themselves)')
        self.get_logger().info(response.message)
        last_ns = self.pairing.last_ns
        if last_ns is not None:
            self._publish_faults_if_changed(last_ns)
            self._publish_status_if_changed(last_ns)
        return response

    # ------------------------------------------------------------------- the pairing's calls
    def _resend(self, ns):
        """The plant re-sent the state answered last: the same command again."""
        self._publish_command(ns, self.last_command)

    def _report_pedals(self, ns, error):
        """Pedals read for a step: ERROR ``dct_tcu: pedals`` once per distinct error, OK again at the first
        valid pedals after."""
        if error is not None:
            self.diagnostics.report(rows.DIAG_TCU_PEDALS, ns,
                                    f'rejected {topics.PEDALS} stamped {conv.ns_to_seconds(ns):.9f} s: {error}; '
                                    'using the last valid pedals', {'rejected': self.pairing.pedals_rejected},
                                    key=str(error))
        elif self.diagnostics.in_error(rows.DIAG_TCU_PEDALS):
            self.diagnostics.clear(rows.DIAG_TCU_PEDALS, ns, 'pedals valid again',
                                   {'rejected': self.pairing.pedals_rejected})

    def _lockstep_gap_ended(self, ns, since_ns):
        """The lockstep taken up again at ``ns`` after a gap: WARN ``dct_tcu: lockstep`` at that step (OK again at
        the next one). The core sees the jump of its sample time (``INPUT_STALE``) and recovers by its own rules."""
        gap_s = conv.ns_to_seconds(ns - since_ns - self.period_ns)
        text = (f'lockstep taken up again at {conv.ns_to_seconds(ns):.9f} s after a gap of {gap_s:.3f} s '
                f'(no state or pedals since {conv.ns_to_seconds(since_ns):.9f} s; state and pedals '
                f'stamped alike came)')
        self.get_logger().warning(text)
        self.diagnostics.set_status(rows.DIAG_TCU_LOCKSTEP, WARN, text,
                                    {'gaps': self.pairing.lockstep_gaps, 'gap_s': gap_s}, ns)
        self._gap_warned_ns = ns

    # ------------------------------------------------------------------------------ stepping
    def _answer(self, ns, data, pedals, pedals_time_ns):
        """One core step on state(t_k) and its pedals; publish command(t_k) and what changed."""
        time_s = conv.ns_to_seconds(ns)
        decoded = self._decoder.decode_bytes(data)
        inputs = to_inputs(decoded, time_s, pedals,
                           None if pedals_time_ns is None else conv.ns_to_seconds(pedals_time_ns))
        fault = 'none'
        if not decoded.ok:
            self.states_rejected += 1
            self.pairing.admission['state'].counts[admission.INVALID] += 1
            fault = f'state_{decoded.kind}'
            self.diagnostics.report(rows.DIAG_TCU_STATE, ns, f'plant state stamped {time_s:.9f} s: ' + '; '.join(
                p.removeprefix('plant state: ') for p in decoded.problems) + ': both clutches open',
                {'rejected': self.states_rejected, 'kind': decoded.kind}, key='; '.join(decoded.problems))
        try:
            out = self.tcu.step(inputs)
        except Exception as error:           # noqa: BLE001 -- the node must keep answering
            self.core_errors += 1
            fault = 'core_error'
            self.diagnostics.report(rows.DIAG_TCU_STATE, ns,
                                    f'TCU core raised {type(error).__name__}: {error} at t = {time_s:.3f} s: '
                                    'both clutches open',
                                    {'core_errors': self.core_errors}, key=f'core raised {type(error).__name__}: {error}')
            out = self._safe_command()
        else:
            isfinite = math.isfinite
            if not (isfinite(out.clutch1_pressure_pa) and isfinite(out.clutch2_pressure_pa)
                    and isfinite(out.torque_reduction_nm)):
                values = (out.clutch1_pressure_pa, out.clutch2_pressure_pa, out.torque_reduction_nm)
                self.core_errors += 1
                fault = 'core_error'
                self.diagnostics.report(rows.DIAG_TCU_STATE, ns,
                                        f'TCU core commanded non-finite values {values} at t = {time_s:.3f} s: '
                                        'both clutches open',
                                        {'core_errors': self.core_errors}, key='core commanded non-finite values')
                out = self._safe_command()
            elif not decoded.ok:
                out = TcuOutput(0.0, 0.0, out.odd_gear_target, out.even_gear_target, 0.0)
            elif self.tcu.monitor.implausible:
                fault = self._implausible_state(ns, time_s, self.tcu.monitor.implausible)
        if fault == 'none' and self.diagnostics.in_error(rows.DIAG_TCU_STATE):
            self.diagnostics.clear(rows.DIAG_TCU_STATE, ns, 'plant state valid again',
                                   {'rejected': self.states_rejected})
        self.input_fault = fault
        self.last_command = out
        self._publish_command(ns, out)
        self._after_step(ns)

    def _implausible_state(self, ns, time_s, problems):
        """A state whose values are finite but physically implausible: the core went safe on it
        (INPUT_INVALID); counted, and reported once per set of fields."""
        self.states_rejected += 1
        self.pairing.admission['state'].counts[admission.IMPLAUSIBLE] += 1
        fields = ' '.join(p.split(':', 1)[0] for p in problems)
        self.diagnostics.report(rows.DIAG_TCU_STATE, ns, f'plant state stamped {time_s:.9f} s: implausible: '
                                + '; '.join(problems) + ': both clutches open',
                                {'rejected': self.states_rejected, 'kind': 'implausible', 'fields': fields},
                                key=f'implausible {fields}')
        return 'state_implausible'

    def _safe_command(self):
        last = self.last_command
        return TcuOutput(0.0, 0.0, last.odd_gear_target, last.even_gear_target, 0.0)

    def _publish_command(self, ns, out):
        self.command_pub.publish(conv.tcu_command_bytes(out, ns))

    def _after_step(self, ns):
        shifts = self.tcu.pop_shift_records()
        launches = self.tcu.pop_launch_records()
        bucket = ns // self.heartbeat_ns
        # The core's cheap change token first: most steps change nothing that is published at once, and
        # building the full status on each of them was a tenth of the node's cost. A finished shift or
        # launch is news of its own, whether or not the token changed with it.
        token = (self.tcu.status_key(), self.input_fault, tuple(self.profiles.values()))
        if shifts or launches or token != self._status_token or bucket != self._heartbeat_bucket:
            self._status_token = token
            status = self.tcu.status()
            self._publish_status_if_changed(ns, status, shifts, launches)
            self._publish_faults_if_changed(ns, status)
        self._clear_long_wait(ns)
        if bucket != self._heartbeat_bucket:
            self._heartbeat_bucket = bucket
            self._heartbeat(ns)

    # ------------------------------------------------------------------------------- status
    def status_values(self, status=None) -> dict:
        """The key-values of the ``dct_tcu`` status (docs/tcu.md, "TCU node")."""
        s = status or self.tcu.status()
        return {
            'mode': s.mode, 'selector': s.selector, 'gear': s.gear, 'target_gear': s.target_gear,
            'shift_phase': s.shift_phase, 'fault': s.fault,
            'state': s.state, 'engage_state': s.engage_state or 'none', 'shift_kind': s.shift_kind or 'none',
            'faults': ' '.join(s.faults) or 'none', 'limp_home': s.limp_home, 'input_fault': self.input_fault,
            'odd_gear_target': s.odd_gear_target, 'even_gear_target': s.even_gear_target,
            'clutch1_temperature_c': f'{s.clutch1_temperature_c:.1f}',
            'clutch2_temperature_c': f'{s.clutch2_temperature_c:.1f}',
            'clutch1_thermal': s.clutch1_thermal, 'clutch2_thermal': s.clutch2_thermal,
            'kickdown': s.kickdown, 'last_refusal': s.last_refusal or 'none',
            **{f'{f}_profile': n for f, n in self.profiles.items()},
            'input_problems': '; '.join(s.input_problems) or 'none',
        }

    def _status_message(self, s, values):
        if self.input_fault != 'none' or s.fault != 'none':
            level = ERROR
        elif s.state == 'safe' or 'derate' in (s.clutch1_thermal, s.clutch2_thermal):
            level = WARN
        else:
            level = OK
        if s.state == 'shift':
            text = f'shift {s.gear}->{s.target_gear} {s.shift_phase}'
        elif s.state == 'engage':
            text = f'engage {s.gear} {s.engage_state}'
        elif s.state == 'drive':
            text = f'drive in {s.gear}'
        else:
            text = s.state
        if s.fault != 'none':
            text += f'; fault {s.fault}, limp-home {s.limp_home}'
        if self.input_fault != 'none':
            text += f'; input {self.input_fault}'
        return conv.diagnostic_status(rows.TCU_STATUS_NAME, level, text,
                                      [(k, value_text(v)) for k, v in values.items()],
                                      hardware_id=rows.TCU_HARDWARE_ID)

    @staticmethod
    def shift_record_status(record):
        """The ``dct_tcu: shift`` DiagnosticStatus of a finished ShiftRecord: every field as key-value."""
        data = record.as_dict()
        level = OK if record.result == 'completed' and not record.timed_out else WARN
        text = f'{record.from_gear}->{record.to_gear} {record.kind} {record.result}'
        if record.completed:
            text += f' in {record.duration_s:.3f} s'
        if record.reason:
            text += f': {record.reason}'
        return conv.diagnostic_status(rows.TCU_SHIFT_STATUS, level, text,
                                      [(k, value_text(v)) for k, v in data.items()],
                                      hardware_id=rows.TCU_HARDWARE_ID)

    @staticmethod
    def launch_record_status(record):
        """The ``dct_tcu: launch`` DiagnosticStatus of a LaunchRecord that locked up: every field as key-value."""
        text = (f'launch in {record.gear} locked up in {record.time_to_lock_s:.3f} s, '
                f'{record.energy_j / 1000.0:.1f} kJ into the clutch')
        return conv.diagnostic_status(rows.TCU_LAUNCH_STATUS, OK, text,
                                      [(k, value_text(v)) for k, v in record.as_dict().items()],
                                      hardware_id=rows.TCU_HARDWARE_ID)

    def _publish_status_if_changed(self, ns, status=None, shifts=(), launches=()):
        """The ``dct_tcu`` status when it changed (or for the heartbeat), with a ``dct_tcu: shift`` per
        finished shift and a ``dct_tcu: launch`` per finished launch in the same message."""
        s = status or self.tcu.status()
        key = (_STATUS_CHANGE_FIELDS(s), self.input_fault, tuple(self.profiles.values()))
        heartbeat = ns // self.heartbeat_ns != self._heartbeat_bucket
        if key == self._status_key and not shifts and not launches and not heartbeat:
            return
        self._status_key = key
        values = self.status_values(s)
        shift_statuses = [self.shift_record_status(r) for r in shifts]
        launch_statuses = [self.launch_record_status(r) for r in launches]
        array = self._DiagnosticArray()
        conv.set_stamp(array.header.stamp, ns)
        array.status = [self._status_message(s, values), *shift_statuses, *launch_statuses]
        self.status_pub.publish(array)
        logger = self.get_logger()
        for record, shift_status in zip(shifts, shift_statuses):
            self.shift_records_published += 1
            log = logger.info if conv.status_level(shift_status) == OK else logger.warning
            log(f'shift {shift_status.message} (started at t = {record.start_s:.2f} s)')
        for record, launch_status in zip(launches, launch_statuses):
            self.launch_records_published += 1
            logger.info(f'{launch_status.message} (started at t = {record.start_s:.2f} s)')

    def _publish_faults_if_changed(self, ns, status=None):
        s = status or self.tcu.status()
        key = (s.faults, s.limp_home)
        if key == self._fault_key:
            return
        before = set(self._fault_key[0])
        self._fault_key = key
        details = {}
        for _t, fault, detail in self.tcu.faults.history:
            details[fault.name] = detail
        values = {'faults': ' '.join(s.faults) or 'none', 'limp_home': s.limp_home,
                  'codes': ' '.join(str(int(Fault[name])) for name in s.faults) or 'none'}
        values.update({name: details.get(name, '') for name in s.faults})
        if s.faults:
            new = [f for f in s.faults if f not in before]
            text = (f'active faults {" ".join(s.faults)}, limp-home {s.limp_home}'
                    + ('; new: ' + '; '.join(f'{f}: {details.get(f, "")}' for f in new) if new else ''))
            self.get_logger().error(text)
            self.diagnostics.set_status(rows.DIAG_TCU_FAULTS, ERROR, text, values, ns)
        else:
            self.get_logger().info(f'faults cleared ({" ".join(sorted(before))})')
            self.diagnostics.set_status(rows.DIAG_TCU_FAULTS, OK, 'no active faults', values, ns)

    # --------------------------------------------------------------------------- diagnostics
    def summary_values(self) -> dict:
        """The key-values of the heartbeat's ``dct_tcu`` summary status (docs/tcu.md, "TCU node")."""
        s = self.tcu.status()
        return {
            'mode': s.mode, **{f'{f}_profile': n for f, n in self.profiles.items()},
            'wait_for_pedals': self.wait_for_pedals, 'calibration_file': self.calibration_file,
            'sim_time_s': f'{conv.ns_to_seconds(self.pairing.time_ns):.3f}',
            **pairing_values(self.pairing, self.states_rejected),
            'core_errors': self.core_errors, 'shift_records': self.shift_records_published,
            'launch_records': self.launch_records_published,
            'fault': s.fault, 'limp_home': s.limp_home,
        }

    def _heartbeat(self, ns):
        self.diagnostics.heartbeat(self.summary_values(), ns)

    # --------------------------------------------------------------------------- supervision
    def _supervise(self):
        pending = self.pairing.pending
        if pending is None or self._long_wait_warned:
            return
        waited = time.monotonic() - pending.since
        if waited >= self.long_wait_s:
            self._long_wait_warned = True
            text = (f'plant state stamped {conv.ns_to_seconds(pending.ns):.9f} s has waited {waited:.1f} s for '
                    f'its pedals ({topics.PEDALS}); is a scenario node running? (wait_for_pedals: false '
                    'answers without)')
            self.get_logger().warning(text)
            self.diagnostics.set_status(rows.DIAG_TCU_LOCKSTEP, WARN, text, {'waiting_for': 'pedals'}, pending.ns)

    def _clear_long_wait(self, ns):
        """The lockstep status back to OK at the first answer after a long wait or after the step that
        ended a gap."""
        gap_reported = self._gap_warned_ns is not None and ns > self._gap_warned_ns
        if self._long_wait_warned or gap_reported:
            self._long_wait_warned = False
            self._gap_warned_ns = None
            self.diagnostics.set_status(rows.DIAG_TCU_LOCKSTEP, OK, 'lockstep running again', {}, ns)


# ---------------------------------------------------------------------------------- main
def main(args=None):
    """``ros2 run dct_tcu tcu_node [--ros-args ...]``: 0 on Ctrl-C/SIGTERM, 1 when it cannot start."""
    from rclpy.exceptions import ParameterException

    return run_main(NODE_NAME, lambda context: TcuNode(context=context),
                    (CalibrationError, TcuConfigurationError, ParameterException), args)


if __name__ == '__main__':
    sys.exit(main())
