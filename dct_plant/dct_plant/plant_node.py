# Copyright 2026 The DCT SIL testbench authors
# SPDX-License-Identifier: Apache-2.0
"""The plant node ``dct_plant``: a thin ROS 2 shell around the physics core (:mod:`dct_plant.model`).

It converts messages (:mod:`dct_msgs_py.conversions`) and calls the core; the physics is the core's and
the control is the TCU's. Topics, rows and QoS are the contract in :mod:`dct_msgs_py`. The lockstep
messages travel serialized both ways (``publish(bytes)``, ``raw=True`` subscriptions, the codecs of
:mod:`dct_msgs_py.cdr`): no rclpy message object is built on the hot path.

Time. The plant owns simulated time, published on ``/clock``. Step k is at ``t_k = k * control_period_s``
(integer nanoseconds), k = 1, 2, ...: the plant first integrates ``[0, t_1]`` with its initial inputs
(pedals released, clutch pressures zero, synchronizer targets = the initial gears), so the first
``/clock`` is one control period, never 0 (0 means "uninitialised" to ROS), and ROS time equals the
plant's own time. Every state message is stamped ``t_k``; ``/clock(t_k)`` is published just before it.

Lockstep (``mode: lockstep``, the default), a data barrier, not timers: after publishing ``state(t_k)``
the node waits until it holds ``pedals(t_k)`` and ``command(t_k)`` (header stamps equal to ``t_k``; the
inputs listed in ``lockstep_inputs``), then passes the merged inputs to the core, advances one control
period and publishes step k+1. Admission (:mod:`dct_msgs_py.admission`): only the message stamped ``t_k``
is taken, the first one for that stamp; one stamped earlier (``stale``), later (``future``), 0
(``zero_stamp``), a second one for ``t_k`` (``duplicate``) or bytes without a stamp (``undecodable``) is
refused, counted per reason (``refused_<input>_<reason>`` in the heartbeat summary) and logged at most
once a second per reason; it changes nothing the node takes next. An answer stamped ``t_k`` that is
rejected (a NaN or a missing row: ``invalid``; a value outside the parameter set's range:
``implausible``) still completes the barrier -- its sender has answered -- and the last valid value of
that input is used. The
result depends only on the messages, never on machine speed. The first state is published once the
state publisher has ``wait_for_subscribers`` matched subscriptions and every barrier input has a matched
publisher. A state whose answers have not all come within 1 s (wall clock) is sent again, with its
``/clock``, once a second until they have: an answer or the state itself was lost -- a peer whose reader
matched after the first state, or a reader's history overrun (KEEP_LAST, shared by every publisher of
the topic) by a flood of other messages on the topic. The peers answer a state they have already answered
with the same answer again; a re-sent state changes nothing but the wall time, and a run that loses
nothing never re-sends one. With ``lockstep_inputs: []`` nothing is awaited: the
plant steps back to back on the latest inputs (free run).

Real time (``mode: real_time``): a wall-clock timer at ``control_period_s`` advances one period per tick
on the latest valid inputs (the same admission against the plant's own clock: an input is taken when its
stamp is on the step grid, after the last one taken of that input and not after the plant's time; inputs
outside the barrier in lockstep mode follow the same rule) (a tick that the executor misses is skipped, so simulated time then lags
the wall clock; the heartbeat reports it). Watchdog: when no valid TCU command has arrived for longer
than ``command_timeout_s`` of simulated time (paced to the wall clock in this mode; a stall of the
plant's own executor, which also stops simulated time, does not count as TCU silence), the commanded
clutch pressures ramp linearly from their last
values to zero over ``pressure_decay_time_s`` of simulated time -- the clutches are normally open, so
zero pressure is the safe state -- the torque-reduction request drops to zero, the synchronizer
targets stay, and ``dct_plant: watchdog`` goes ERROR on ``/diagnostics``; it returns to OK with the
next valid command.

Bad input: a message with a missing row, NaN, infinity, an out-of-range throttle/brake/grade/pressure or
an unknown gear is rejected with a logged error naming the field and value and an ERROR status
(``dct_plant: pedals`` / ``dct_plant: command``); the last valid value stays; OK again after the next
valid message. ``/diagnostics`` is published only when something happens (rejection, out-of-order input,
watchdog, engine stall, long lockstep wait, end of run) plus a heartbeat every 1 s of simulated time.
"""

from __future__ import annotations

import math
import os
import sys
import time
from dataclasses import replace

from rclpy.clock import Clock, ClockType
from rclpy.exceptions import ParameterUninitializedException
from rclpy.node import Node
from rclpy.task import Future

from dct_msgs_py import admission, cdr
from dct_msgs_py import conversions as conv
from dct_msgs_py.admission import InputAdmission
from dct_msgs_py import qos, rows, topics
from dct_msgs_py.conversions import Pedals, TcuCommand
from dct_msgs_py.node_support import configure_or_destroy, declare_parameters, run_main

from .blas_kernel import unpinned_kernels
from .model.parameters import ParameterError, load_parameters
from .model.plant import INPUT_FIELDS, STATE_VALUE_NAMES, DctPlant, InitialConditions, InputError, PlantState
from .state_message import plant_inputs, state_arrays

NODE_NAME = 'dct_plant'
MODES = ('lockstep', 'real_time')
LOCKSTEP_INPUT_NAMES = ('pedals', 'command')
_STALLED, _ENGINE_SPEED = STATE_VALUE_NAMES.index('engine_stalled'), STATE_VALUE_NAMES.index('engine_speed_radps')
# The plant inputs each message carries, checked on its own as it arrives (each field's range is its own).
PEDAL_FIELDS = tuple(name for name in INPUT_FIELDS if name in conv.PEDAL_INPUT_FIELDS)
COMMAND_FIELDS = tuple(name for name in INPUT_FIELDS if name in conv.COMMAND_INPUT_FIELDS)
OK, WARN, ERROR, STALE = 0, 1, 2, 3
RESEND_S = 1.0              # lockstep: re-send a state whose answers have not all come this long (wall)
LONG_WAIT_S = 2.0           # lockstep: warn when a step waits this long for its answers (wall)
SUPERVISION_PERIOD_S = 0.05
HEARTBEAT_SIM_S = 1.0


class PlantConfigurationError(ValueError):
    """A node parameter that cannot be used; the message names it and its value."""


# name: (default, descriptor keyword arguments)
PARAMETERS = {
    'parameter_file': ('', dict(
        description="Plant physics parameter file (YAML, see dct_plant/config); '' = the packaged default "
                    '(the paper\'s Table 1).', read_only=True)),
    'control_period_s': (0.01, dict(
        description='Control period (s): the TCU loop period and the step of /clock and the plant state. '
                    'A whole multiple of the physics step (integrator.step_s).',
        read_only=True, float_range=(0.001, 1.0))),
    'mode': ('lockstep', dict(
        description="'lockstep': a data barrier on the lockstep inputs (deterministic, as fast as the "
                    "peers answer); 'real_time': wall-clock paced with a command watchdog.",
        read_only=True, constraints="one of 'lockstep', 'real_time'")),
    'command_timeout_s': (0.1, dict(
        description='Real-time mode watchdog: with no valid TCU command for longer than this (simulated '
                    'time, paced to the wall clock) '
                    'the clutch pressures decay to zero and /diagnostics reports ERROR.',
        float_range=(0.001, 60.0))),
    'pressure_decay_time_s': (0.2, dict(
        description='Real-time mode watchdog: time (s, simulated) over which the commanded clutch pressures '
                    'ramp from their last values to zero once the TCU is silent; 0 = at once.',
        float_range=(0.0, 10.0))),
    'initial_speed_mps': (0.0, dict(
        description='Initial vehicle speed (m/s).', read_only=True, float_range=(0.0, 100.0))),
    'initial_odd_gear': (0, dict(
        description='Gear engaged on the odd (hollow, clutch 1) shaft at start: 0, 1, 3 or 5.',
        read_only=True, int_range=(0, 5), constraints='0, 1, 3 or 5')),
    'initial_even_gear': (0, dict(
        description='Gear engaged on the even (solid, clutch 2) shaft at start: 0, 2, 4, 6 or -1 (reverse).',
        read_only=True, int_range=(-1, 6), constraints='0, 2, 4, 6 or -1')),
    'initial_locked_clutch': (0, dict(
        description='Clutch locked at start, carrying the drive in its shaft\'s initial gear: 0 none, 1, 2. '
                    'The engine then starts at that shaft\'s speed.',
        read_only=True, int_range=(0, 2))),
    'end_time_s': (0.0, dict(
        description='Simulated time (s) at which the run ends (the node stops stepping and main() '
                    'returns 0); 0 = run until shut down.', float_range=(0.0, 1.0e7))),
    'lockstep_inputs': (list(LOCKSTEP_INPUT_NAMES), dict(
        description="Lockstep mode: the inputs the barrier waits for each step, a subset of "
                    "['pedals', 'command']; the others are used as they come. [] = free run.",
        read_only=True, constraints="subset of ['pedals', 'command']")),
    'wait_for_subscribers': (1, dict(
        description='Lockstep mode: publish the first state only once the state topic has at least this '
                    'many matched subscriptions (and every lockstep input a matched publisher).',
        read_only=True, int_range=(0, 1000))),
}


def _level_of(status):
    return conv.status_level(status)


class PlantNode(Node):
    """The ``dct_plant`` node. ``**kwargs`` go to :class:`rclpy.node.Node` (context, parameter_overrides...).

    Raises ``ParameterError`` (plant physics file) or :class:`PlantConfigurationError` (node parameter)
    from the constructor when it cannot start; the node is destroyed first.
    """

    def __init__(self, **kwargs):
        super().__init__(NODE_NAME, **kwargs)
        configure_or_destroy(self, self._configure)

    # ------------------------------------------------------------------------------ set-up
    def _configure(self):
        declare_parameters(self, PARAMETERS)
        get = self.get_parameter
        self.mode = get('mode').value
        if self.mode not in MODES:
            raise PlantConfigurationError(f'parameter mode: value {self.mode!r} is not one of {MODES}')
        try:
            barrier = get('lockstep_inputs').value or []
        except ParameterUninitializedException:               # '[]' (YAML or -p) has no element type
            barrier = []
        unknown = [name for name in barrier if name not in LOCKSTEP_INPUT_NAMES]
        if unknown or len(set(barrier)) != len(barrier):
            raise PlantConfigurationError(
                f'parameter lockstep_inputs: value {list(barrier)!r} must be a subset of {list(LOCKSTEP_INPUT_NAMES)}')
        self._wait_pedals = self.mode == 'lockstep' and 'pedals' in barrier
        self._wait_command = self.mode == 'lockstep' and 'command' in barrier
        self.lockstep_inputs = tuple(barrier)

        path = get('parameter_file').value
        self.params = load_parameters(path or None)              # ParameterError names field + value
        self.parameter_file = path or '(packaged default)'

        period = get('control_period_s').value
        substeps = period / self.params.integrator.step_s
        if abs(substeps - round(substeps)) > 1e-6 * max(1.0, substeps):
            raise PlantConfigurationError(
                f'parameter control_period_s: value {period!r} is not a whole multiple of the physics step '
                f'integrator.step_s = {self.params.integrator.step_s!r}')
        self.period_s = period
        self.period_ns = conv.seconds_to_ns(period)
        locked = get('initial_locked_clutch').value
        initial = InitialConditions(speed_mps=get('initial_speed_mps').value,
                                    odd_gear=get('initial_odd_gear').value,
                                    even_gear=get('initial_even_gear').value,
                                    clutch1_locked=locked == 1, clutch2_locked=locked == 2)
        for name, value, allowed in (('initial_odd_gear', initial.odd_gear, (0, 1, 3, 5)),
                                     ('initial_even_gear', initial.even_gear, (0, 2, 4, 6, -1))):
            if value not in allowed:
                raise PlantConfigurationError(f'parameter {name}: value {value!r} is not one of {allowed}')
        try:
            self.plant = DctPlant(self.params, initial)
        except ValueError as error:
            raise PlantConfigurationError(f'initial conditions {initial}: {error}') from None
        self._read_live_parameters()
        self.add_post_set_parameters_callback(lambda _params: self._read_live_parameters())

        # Called as before_step(plant core, state just published) before each control step is integrated:
        # the actuator faults of a fault-injection run (dct_scenarios.faults.actuator) switch on and off here.
        self.before_step = None

        # Inputs: the last valid value of each, and the stamp of the last answer (valid or not).
        self.pedals = Pedals()
        self.command = TcuCommand(odd_gear_target=initial.odd_gear, even_gear_target=initial.even_gear)
        self._pedals_ns = -1
        self._command_ns = -1

        # Counters (reported by the heartbeat).
        self.steps = 0                      # k: index of the last published step
        self.rejected = {'pedals': 0, 'command': 0}
        logger = self.get_logger()
        self.admission = {'pedals': InputAdmission('pedals', topics.PEDALS, logger),
                          'command': InputAdmission('command', topics.TCU_COMMAND, logger)}
        self.finished = Future()
        self.exit_code = 0
        self._done = False
        self._started = False

        # Diagnostics: current status per component.
        self._statuses = {name: conv.diagnostic_status(name, OK, 'ok', hardware_id=rows.PLANT_HARDWARE_ID)
                          for name in rows.DIAG_PLANT_STATUSES}
        self._error_text = {'pedals': None, 'command': None}
        self._suppressed = {'pedals': 0, 'command': 0}
        self._stalled = False
        self._heartbeat_steps = max(1, round(HEARTBEAT_SIM_S / self.period_s))

        # Watchdog (real-time mode).
        self._last_command_step = self.steps
        self._watchdog_tripped = False
        self._commands_seen = False
        self._no_tcu_warned = False
        self._decay_elapsed_s = 0.0
        self._decay_from = (0.0, 0.0)

        # Lockstep supervision.
        self._published_wall = None
        self.published_ns = 0              # the stamp of the last step published (/clock and state)
        self._lockstep_observer = None     # observe_lockstep
        self._last_resend_wall = None
        self._long_wait_warned = False
        self._peers_wait_logged = False
        self._start_wall = time.monotonic()

        from diagnostic_msgs.msg import DiagnosticArray
        from rosgraph_msgs.msg import Clock as ClockMsg
        from sensor_msgs.msg import JointState, Joy

        self._DiagnosticArray = DiagnosticArray
        self._clock_bytes = self._state_bytes = b''
        self._read_command = conv.TcuCommandReader()
        self.clock_pub = self.create_publisher(ClockMsg, topics.CLOCK, qos.CLOCK_QOS)
        self.state_pub = self.create_publisher(JointState, topics.PLANT_STATE, qos.PLANT_STATE_QOS)
        self.diagnostics_pub = self.create_publisher(DiagnosticArray, topics.DIAGNOSTICS, qos.DIAGNOSTICS_QOS)
        self.pedals_sub = self.create_subscription(Joy, topics.PEDALS, self._on_pedals, qos.PEDALS_QOS, raw=True)
        self.command_sub = self.create_subscription(JointState, topics.TCU_COMMAND, self._on_command,
                                                    qos.TCU_COMMAND_QOS, raw=True)
        self._steady = Clock(clock_type=ClockType.STEADY_TIME)   # timers must not follow /clock

        # Step 0 -> 1 with the initial inputs: the first published time is one period, never 0.
        self._set_plant_inputs()
        self.plant.advance(self.period_s)
        self.steps = 1
        self._values = self.plant.state_values()

        self._tick_timer = None
        if self.mode == 'real_time':
            self._tick_timer = self.create_timer(self.period_s, self._on_tick, clock=self._steady)
            self._supervision_timer = None
        else:
            self._supervision_timer = self.create_timer(SUPERVISION_PERIOD_S, self._supervise, clock=self._steady)
            self._supervise()
        self.get_logger().info(
            f'plant ready: mode {self.mode}, control period {self.period_s} s, parameter file '
            f'{self.parameter_file}, lockstep inputs {list(self.lockstep_inputs)}, initial speed '
            f'{initial.speed_mps} m/s, gears {initial.odd_gear}/{initial.even_gear}, '
            f'end time {self.end_time_s or "none"}')
        unpinned = unpinned_kernels()
        if unpinned:
            self.get_logger().warning(
                'OpenBLAS runs the kernels of this CPU, not the pinned generic ones ('
                + ', '.join(f'{package} {name}' for package, name in unpinned.items())
                + f'; OPENBLAS_CORETYPE {os.environ.get("OPENBLAS_CORETYPE")!r}): numpy was imported before '
                'dct_plant, or another value was set. The run is valid, but its recorded bytes may differ '
                'in the last bits from the same run on another CPU (see dct_plant.blas_kernel)')

    def _read_live_parameters(self):
        from rcl_interfaces.msg import SetParametersResult

        self.command_timeout_s = self.get_parameter('command_timeout_s').value
        self.pressure_decay_time_s = self.get_parameter('pressure_decay_time_s').value
        self.end_time_s = self.get_parameter('end_time_s').value
        self._end_ns = conv.seconds_to_ns(self.end_time_s) if self.end_time_s > 0.0 else None
        return SetParametersResult(successful=True)

    # --------------------------------------------------------------------------- properties
    @property
    def time_ns(self) -> int:
        """Simulated time of the last published (or about to be published) step."""
        return self.steps * self.period_ns

    @property
    def started(self) -> bool:
        return self._started

    @property
    def done(self) -> bool:
        return self._done

    @property
    def watchdog_tripped(self) -> bool:
        """Real-time mode: the TCU has been silent for longer than command_timeout_s."""
        return self._watchdog_tripped

    def effective_command(self) -> TcuCommand:
        """The TCU command the core gets now: the last valid one, or its watchdog decay."""
        return self._effective_command()

    @property
    def state(self) -> PlantState:
        """The PlantState of the current step."""
        return PlantState.from_values(self._values)

    # ------------------------------------------------------------------------------ inputs
    def observe_lockstep(self, observer) -> None:
        """Call ``observer(topic, stamp_ns, data)`` with each lockstep message this node uses from now on -- ``/clock``
        and the state as it publishes them, the pedals and the command as it takes them -- starting with the
        step already published (the constructor publishes the first when its peers are there). The runner's
        check that the recording holds them all."""
        self._lockstep_observer = observer
        if self.published_ns:
            observer(topics.CLOCK, self.published_ns, self._clock_bytes)
            observer(topics.PLANT_STATE, self.published_ns, self._state_bytes)

    def _on_pedals(self, data):
        if self._done:
            return
        admit = self.admission['pedals']
        ns = admit.stamp(data)
        if ns is None or not self._admit(admit, ns, self._wait_pedals, self._pedals_ns):
            return
        if self._lockstep_observer is not None:
            self._lockstep_observer(topics.PEDALS, ns, data)
        try:
            _ns, pedals = conv.pedals_from_bytes(data)
            if pedals != self.pedals:       # the last valid value needs no second check
                self.plant.check_input_fields(pedals, PEDAL_FIELDS)
        except ValueError as error:
            self._reject('pedals', topics.PEDALS, ns, error)
        else:
            self.pedals = pedals
            if self._error_text['pedals'] is not None:
                self._accepted('pedals')
        self._pedals_ns = ns
        if self._wait_pedals and self._barrier_complete():
            self._step()

    def _on_command(self, data):
        if self._done:
            return
        admit = self.admission['command']
        ns = admit.stamp(data)
        if ns is None or not self._admit(admit, ns, self._wait_command, self._command_ns):
            return
        if self._lockstep_observer is not None:
            self._lockstep_observer(topics.TCU_COMMAND, ns, data)
        try:
            _ns, command = self._read_command(data)
            if command != self.command:
                self.plant.check_input_fields(command, COMMAND_FIELDS)
        except ValueError as error:
            self._reject('command', topics.TCU_COMMAND, ns, error)
        else:
            self.command = command
            self._last_command_step = self.steps
            self._commands_seen = True
            if self._error_text['command'] is not None:
                self._accepted('command')
        self._command_ns = ns
        if self._wait_command and self._barrier_complete():
            self._step()

    def _admit(self, admit, ns, in_barrier, last_ns):
        """Barrier inputs: only the first message stamped with the current step. Others (real-time mode,
        inputs outside the barrier): on the step grid, newer than the last one taken, not after the plant's
        time. A refusal is counted and logged (throttled) by ``admit``; nothing else changes."""
        expected = self.time_ns
        if in_barrier:
            if ns == expected and self._started and last_ns != expected:
                return True
            if ns != expected:
                reason = admission.lockstep_reason(ns, expected)
            else:
                reason = admission.DUPLICATE if self._started else admission.FUTURE
        else:
            reason = admission.clock_reason(ns, last_ns, expected if self._started else 0, self.period_ns)
            if reason is None:
                return True
        admit.refuse(reason, ns, expected if self._started else None)
        return False

    def _reject(self, which, topic, ns, error):
        self.rejected[which] += 1
        reason = admission.IMPLAUSIBLE if isinstance(error, InputError) else admission.INVALID
        self.admission[which].counts[reason] += 1
        kept = 'pedals' if which == 'pedals' else 'TCU command'
        text = f'rejected {topic} stamped {conv.ns_to_seconds(ns):.9f} s: {error}; keeping the last valid {kept}'
        status_name = rows.DIAG_PLANT_PEDALS if which == 'pedals' else rows.DIAG_PLANT_COMMAND
        if str(error) != self._error_text[which]:
            self._error_text[which] = str(error)
            self.get_logger().error(text)
            self._set_status(status_name, ERROR, text, {'rejected': self.rejected[which], 'topic': topic})
        else:
            self._suppressed[which] += 1      # the same fault again: counted, reported by the heartbeat

    def _accepted(self, which):
        if self._error_text[which] is not None:
            self._error_text[which] = None
            status_name = rows.DIAG_PLANT_PEDALS if which == 'pedals' else rows.DIAG_PLANT_COMMAND
            self.get_logger().info(f'{which} valid again')
            self._set_status(status_name, OK, f'{which} valid again', {'rejected': self.rejected[which]})

    def _barrier_complete(self):
        t = self.time_ns
        return ((not self._wait_pedals or self._pedals_ns == t)
                and (not self._wait_command or self._command_ns == t))

    def _effective_command(self):
        """The command passed to the core: the last valid one, or its watchdog decay."""
        if not self._watchdog_tripped:
            return self.command
        if self.pressure_decay_time_s > 0.0:
            factor = max(0.0, 1.0 - self._decay_elapsed_s / self.pressure_decay_time_s)
        else:
            factor = 0.0
        p1, p2 = self._decay_from
        return replace(self.command, clutch1_pressure_pa=p1 * factor, clutch2_pressure_pa=p2 * factor,
                       torque_reduction_nm=0.0)

    def _set_plant_inputs(self):
        # Pedals and command were each checked on arrival with the other part in force, and the watchdog
        # only scales checked pressures towards zero.
        self.plant.set_checked_inputs(plant_inputs(self.pedals, self._effective_command()))

    # ------------------------------------------------------------------------------ stepping
    def _step(self):
        """Advance one control period on the current inputs and publish the new step."""
        self._set_plant_inputs()
        if self.before_step is not None:
            self.before_step(self.plant, self.state)
        self.plant.advance(self.period_s)
        self.steps += 1
        self._values = self.plant.state_values()
        self._publish_step()

    def _publish_step(self):
        ns = self.time_ns
        values = self._values
        arrays = state_arrays(values)
        if not self._finite(arrays):
            return
        self._clock_bytes = cdr.clock_bytes(ns)
        self._state_bytes = conv.STATE_WRITER.encode(ns, *arrays)
        if self._lockstep_observer is not None:
            self._lockstep_observer(topics.CLOCK, ns, self._clock_bytes)
            self._lockstep_observer(topics.PLANT_STATE, ns, self._state_bytes)
        self.clock_pub.publish(self._clock_bytes)
        self.state_pub.publish(self._state_bytes)
        self.published_ns = ns
        self._published_wall = time.monotonic()
        if self._long_wait_warned:
            self._clear_long_wait()
        if values[_STALLED] != self._stalled:
            self._stalled = values[_STALLED]
            if self._stalled:
                speed = values[_ENGINE_SPEED]
                text = f'engine stalled at t = {conv.ns_to_seconds(ns):.3f} s ({speed:.1f} rad/s)'
                self.get_logger().error(text)
                self._set_status(rows.DIAG_PLANT_ENGINE, ERROR, text, {'engine_speed_radps': speed})
            else:
                self._set_status(rows.DIAG_PLANT_ENGINE, OK, 'engine running')
        if self.steps % self._heartbeat_steps == 0:
            self._heartbeat()
        if self._end_ns is not None and ns >= self._end_ns:
            self._finish(f'end time {self.end_time_s} s reached at t = {conv.ns_to_seconds(ns):.3f} s')

    def _finite(self, arrays):
        for slot in arrays:
            total = sum(slot)
            if total - total != 0.0:
                bad = [(name, value) for name, value in zip(rows.PLANT_STATE_ROWS, slot)
                       if not math.isfinite(value)]
                if bad:
                    text = f'plant state is not finite at t = {conv.ns_to_seconds(self.time_ns):.3f} s: {bad}; stopping'
                    self.get_logger().fatal(text)
                    self._set_status(rows.DIAG_PLANT_ENGINE, ERROR, text)
                    self._finish(text, level=ERROR)
                    return False
        return True

    def _on_tick(self):
        """Real-time mode: one control period per wall-clock tick."""
        if self._done:
            return
        if not self._started:
            self._started = True
            self._start_wall = time.monotonic()
            self._publish_step()          # step 1 (integrated in the constructor)
            return
        self._update_watchdog()
        self._step()
        if self._watchdog_tripped:
            self._decay_elapsed_s += self.period_s

    def _on_free_run(self):
        if not self._done:
            self._step()

    def _update_watchdog(self):
        silent_s = (self.steps - self._last_command_step) * self.period_s
        if not self._commands_seen:
            # Not armed before the first command: the clutches are open (zero pressure) until then.
            if silent_s > self.command_timeout_s and not self._no_tcu_warned:
                self._no_tcu_warned = True
                text = (f'no TCU command received yet after {silent_s:.3f} s; clutch pressures stay zero')
                self.get_logger().warning(text)
                self._set_status(rows.DIAG_PLANT_WATCHDOG, WARN, text)
            return
        if self._no_tcu_warned:
            self._no_tcu_warned = False
            self._set_status(rows.DIAG_PLANT_WATCHDOG, OK, 'TCU commands received')
        if not self._watchdog_tripped and silent_s > self.command_timeout_s:
            self._watchdog_tripped = True
            self._decay_elapsed_s = 0.0
            self._decay_from = (self.command.clutch1_pressure_pa, self.command.clutch2_pressure_pa)
            text = (f'no valid TCU command for {silent_s:.3f} s (timeout {self.command_timeout_s} s): clutch '
                    f'pressures decay to zero over {self.pressure_decay_time_s} s')
            self.get_logger().error(text)
            self._set_status(rows.DIAG_PLANT_WATCHDOG, ERROR, text,
                             {'silent_s': f'{silent_s:.3f}', 'command_timeout_s': self.command_timeout_s})
        elif self._watchdog_tripped and silent_s <= self.command_timeout_s:
            self._watchdog_tripped = False
            self.get_logger().info('TCU commands are back: watchdog cleared')
            self._set_status(rows.DIAG_PLANT_WATCHDOG, OK, 'TCU commands received')

    # --------------------------------------------------------------------------- supervision
    def _supervise(self):
        """Lockstep: start once the peers are matched; re-send an unanswered first state; warn on a long wait."""
        if self._done:
            return
        now = time.monotonic()
        if not self._started:
            if not self._peers_matched():
                if not self._peers_wait_logged and now - self._start_wall >= LONG_WAIT_S:
                    self._peers_wait_logged = True
                    self.get_logger().info(
                        f'waiting for peers before the first step: {self.state_pub.get_subscription_count()} of '
                        f'{self.get_parameter("wait_for_subscribers").value} state subscribers'
                        + (f', {self.pedals_sub.get_publisher_count()} pedals publishers' if self._wait_pedals else '')
                        + (f', {self.command_sub.get_publisher_count()} command publishers'
                           if self._wait_command else ''))
            else:
                self._started = True
                self._publish_step()
                if not (self._wait_pedals or self._wait_command):
                    self._free_run_timer = self.create_timer(0.0, self._on_free_run, clock=self._steady)
            return
        if not (self._wait_pedals or self._wait_command) or self._published_wall is None:
            return
        waited = now - self._published_wall
        since = self._published_wall if self._last_resend_wall is None else max(self._published_wall,
                                                                                   self._last_resend_wall)
        if not self._barrier_complete() and now - since >= RESEND_S:
            self._last_resend_wall = now
            which = 'the first state' if self.steps == 1 else \
                f'the state stamped {conv.ns_to_seconds(self.time_ns):.9f} s'
            self.get_logger().info(f'no complete answer to {which} after {waited:.1f} s: sending it again')
            self.clock_pub.publish(self._clock_bytes)
            self.state_pub.publish(self._state_bytes)
        if waited >= LONG_WAIT_S and not self._long_wait_warned:
            self._long_wait_warned = True
            missing = [name for name, wait, ns in (('pedals', self._wait_pedals, self._pedals_ns),
                                                   ('command', self._wait_command, self._command_ns))
                       if wait and ns != self.time_ns]
            text = (f'lockstep waiting {waited:.1f} s for {" and ".join(missing)} stamped '
                    f'{conv.ns_to_seconds(self.time_ns):.9f} s')
            self.get_logger().warning(text)
            self._set_status(rows.DIAG_PLANT_LOCKSTEP, WARN, text, {'waiting_for': ' '.join(missing)})

    def _clear_long_wait(self):
        if self._long_wait_warned:
            self._long_wait_warned = False
            self._set_status(rows.DIAG_PLANT_LOCKSTEP, OK, 'lockstep running again')

    def _peers_matched(self):
        wanted = self.get_parameter('wait_for_subscribers').value
        if self.state_pub.get_subscription_count() < wanted:
            return False
        if self._wait_pedals and self.pedals_sub.get_publisher_count() < 1:
            return False
        if self._wait_command and self.command_sub.get_publisher_count() < 1:
            return False
        return True

    # --------------------------------------------------------------------------- diagnostics
    def _set_status(self, name, level, message, values=()):
        status = conv.diagnostic_status(name, level, message, values, hardware_id=rows.PLANT_HARDWARE_ID)
        self._statuses[name] = status
        self._publish_diagnostics([status])

    def _publish_diagnostics(self, statuses):
        array = self._DiagnosticArray()
        conv.set_stamp(array.header.stamp, self.time_ns)
        array.status = statuses
        self.diagnostics_pub.publish(array)

    def _summary(self, level=None, message=None):
        worst = max(_level_of(s) for s in self._statuses.values())
        level = worst if level is None else level
        sim = conv.ns_to_seconds(self.time_ns)
        values = {'mode': self.mode, 'sim_time_s': f'{sim:.3f}', 'steps': self.steps}
        if self.mode == 'real_time':
            # Only where it means something (lag behind the wall clock): in lockstep the diagnostics
            # stay a function of the messages alone, byte for byte.
            wall = time.monotonic() - self._start_wall
            values['real_time_factor'] = f'{sim / wall:.2f}' if wall > 0 else 'inf'
        values.update({
            'rejected_pedals': self.rejected['pedals'], 'rejected_command': self.rejected['command'],
            **dict(self.admission['pedals'].key_values()), **dict(self.admission['command'].key_values()),
            'watchdog_tripped': self._watchdog_tripped, 'engine_stalled': self._stalled,
            'energy_residual_ratio': f'{self.state.energy.residual_ratio:.3e}',
        })
        text = message or ('ok' if level == OK else 'see the dct_plant: statuses')
        return conv.diagnostic_status(rows.DIAG_PLANT, level, text, values, hardware_id=rows.PLANT_HARDWARE_ID)

    def _heartbeat(self):
        for which in ('pedals', 'command'):
            if self._suppressed[which]:
                self.get_logger().error(f'{self._suppressed[which]} more {which} messages rejected for the same '
                                        f'reason: {self._error_text[which]}')
                self._suppressed[which] = 0
        self._publish_diagnostics([self._summary(), *self._statuses.values()])

    def _finish(self, message, level=OK):
        if self._done:
            return
        self._done = True
        self.exit_code = 0 if level == OK else 1
        for timer in (self._tick_timer, self._supervision_timer, getattr(self, '_free_run_timer', None)):
            if timer is not None:
                timer.cancel()
        self.get_logger().info(message)
        self._publish_diagnostics([self._summary(level, message), *self._statuses.values()])
        if not self.finished.done():
            self.finished.set_result(message)


# ---------------------------------------------------------------------------------- main
def main(args=None):
    """``ros2 run dct_plant plant_node [--ros-args ...]``: 0 on a clean end or Ctrl-C, 1 when it cannot start."""
    from rclpy.exceptions import ParameterException   # e.g. an integer in a YAML file for a float parameter

    return run_main(NODE_NAME, lambda context: PlantNode(context=context),
                    (ParameterError, PlantConfigurationError, ParameterException), args)


if __name__ == '__main__':
    sys.exit(main())
