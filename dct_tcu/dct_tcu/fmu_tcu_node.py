# Copyright 2026 The DCT SIL testbench authors
# SPDX-License-Identifier: Apache-2.0
"""The FMU TCU node ``dct_tcu`` (executable ``fmu_tcu_node``): a TCU delivered as an FMI co-simulation FMU
in the TCU's seat. A thin shell around :class:`dct_tcu.fmu_tcu.FmuTcu` (the FMU, its mapping, its checks)::

    ros2 run dct_tcu fmu_tcu_node --ros-args -p fmu:=TCU.fmu [-p fmu_map:=map.yaml]
    dct-sim run paper_wot --tcu-fmu TCU.fmu [--fmu-map map.yaml]

Lockstep, admission by stamp and the end of a communication gap as every node's in the TCU's seat
(:mod:`dct_tcu.lockstep_pairing`, always waiting for the pedals): ``state(t_k)`` and ``pedals(t_k)`` -- header
stamps equal -- make one FMU step at t_k, answered by ``command(t_k)`` stamped t_k; refused inputs are counted
(``refused_<input>_<reason>`` in the heartbeat summary) and change nothing; a re-sent state (the last answered) gets the
same answer again. At the end of a communication gap (a state and pedals stamped alike, later than the next
step, and the plant's ``/clock`` there) the lockstep is taken up -- and since an FMU cannot be stepped across
the lost steps, its time would no longer be in step: the node fails there (below), saying by how much the
state jumped. A state whose mapped rows cannot be read (missing, NaN) is answered with the safe command (both
clutches open, gear targets kept, no torque request); the FMU steps on the last good values then, so its time
stays in step. Rejected pedals (throttle or brake outside 0..1, bad layout): the last valid pedals are used.

The FMU is opened and checked when the node starts (a bad FMU or mapping: the constructor raises
:class:`dct_tcu.fmu_tcu.FmuLoadError`, ``main()`` exits 1, ``dct-sim run`` checks before it starts and exits
2). When the FMU fails at run time (an error or discard status, an unusable output) the command of that
step is the safe state, ``dct_tcu: fmu`` goes ERROR on ``/diagnostics`` with the reason,
:attr:`FmuTcuNode.failure` holds it and ``finished`` is done with ``exit_code`` 1; the node answers no
later state (a failed control unit goes silent, the plant keeps the safe command it has): ``dct-sim run``
ends the run there with exit 1, keeping the recording; under ``ros2 run`` the process exits 1.

The FMU's log messages go to the ROS log (OK -> info, Warning -> warn, Discard and worse -> error).
``/dct/tcu/status`` carries the status ``dct_tcu`` on change and every ``heartbeat_period_s``: ``mode``,
``selector`` (the pedals'), the FMU's status outputs (``gear``, ``target_gear``, ``shift_phase``, ``fault``
... as the mapping names them), and the FMU's counters ``fmu_time_s`` and ``fmu_steps``.
"""

from __future__ import annotations

import math
import sys

from rclpy.node import Node
from rclpy.task import Future

from dct_msgs_py import admission, cdr
from dct_msgs_py import conversions as conv
from dct_msgs_py import fmi_names as N
from dct_msgs_py import qos, rows, topics
from dct_msgs_py.conversions import TcuCommand
from dct_msgs_py.node_support import configure_or_destroy, descriptor, run_main

from .fmu_mapping import FmuMappingError, load_mapping
from .fmu_tcu import FmuLoadError, FmuStepError, FmuTcu
from .lockstep_pairing import LockstepPairing
from .seat_diagnostics import SeatDiagnostics, pairing_values, value_text

NODE_NAME = 'dct_tcu'
OK, WARN, ERROR = 0, 1, 2
FMI_OK, FMI_WARNING, FMI_PENDING = 0, 1, 5      # fmi2Status / fmi3Status codes (Discard 2, Error 3, Fatal 4)


class FmuTcuNode(Node):
    """The FMU TCU node. ``**kwargs`` go to :class:`rclpy.node.Node`; parameters ``fmu`` (required),
    ``fmu_map``, ``control_period_s``, ``profile``, ``mode``, ``heartbeat_period_s``."""

    def __init__(self, **kwargs):
        super().__init__(NODE_NAME, **kwargs)
        configure_or_destroy(self, self._configure)

    def _configure(self):
        declare = self.declare_parameter
        declare('fmu', '', descriptor('The TCU FMU file (FMI 2.0 or 3.0 co-simulation).', read_only=True))
        declare('fmu_map', '', descriptor(
            "Mapping file (YAML) between the FMU's variables and the contract's signals; '' = the default "
            'mapping (the FMU uses the contract\'s own names).', read_only=True))
        declare('control_period_s', 0.01, descriptor(
            "The plant's control period (s): the FMU's communication step. Checked against the FMU's step "
            'size at start and against the state stamps at run time.', read_only=True, float_range=(0.0001, 1.0)))
        declare('profile', '', descriptor(
            "Passed to the FMU's String parameter 'profile' when it has one (the scenario's tcu_profile).",
            read_only=True))
        declare('mode', '', descriptor(
            "Passed to the FMU's String parameter 'mode' when it has one (the scenario's tcu_mode).", read_only=True))
        declare('heartbeat_period_s', 1.0, descriptor(
            'Simulated time (s) between heartbeats of /dct/tcu/status and /diagnostics.', float_range=(0.01, 3600.0)))
        get = self.get_parameter
        path = get('fmu').value
        if not path:
            raise FmuLoadError('parameter fmu: no FMU given (-p fmu:=TCU.fmu)')
        map_path = get('fmu_map').value
        try:
            mapping = load_mapping(map_path) if map_path else None
        except FmuMappingError as error:
            raise FmuLoadError(str(error)) from None
        self.period_ns = conv.seconds_to_ns(get('control_period_s').value)
        self.mode = get('mode').value
        self.profile = get('profile').value
        self.heartbeat_ns = conv.seconds_to_ns(get('heartbeat_period_s').value)
        self.core = FmuTcu(path, mapping, conv.ns_to_seconds(self.period_ns), instance_name=self.get_name(),
                           parameters={'profile': self.profile, 'mode': self.mode})
        # Initialised now, at the plant's first step (one period), not at the first state: the plant re-sends
        # a first state that waits more than 1 s, and an FMU's initialization may take that long.
        try:
            self.core.initialize(conv.ns_to_seconds(self.period_ns))
        except FmuStepError as error:
            self.core.close()
            raise FmuLoadError(f'{self.core.path.name}: initialization failed: {error}') from None
        self._read_state = cdr.JointStateFields([N.row_and_slot(s) for s in self.core.state_signals])
        self._good_state = (0.0,) * len(self.core.state_signals)

        self.failure = None
        self.finished = Future()
        self.exit_code = 0
        self.pairing = LockstepPairing(self.period_ns, self.get_logger(), answer=self._answer,
                                       resend=self._resend, report_pedals=self._report_pedals,
                                       gap_ended=self._lockstep_gap_ended)
        self.last_command = TcuCommand()
        self.states_rejected = 0
        self._status_key = None
        self._heartbeat_bucket = None

        from diagnostic_msgs.msg import DiagnosticArray
        from sensor_msgs.msg import JointState, Joy

        self._DiagnosticArray = DiagnosticArray
        self.command_pub = self.create_publisher(JointState, topics.TCU_COMMAND, qos.TCU_COMMAND_QOS)
        self.status_pub = self.create_publisher(DiagnosticArray, topics.TCU_STATUS, qos.STATUS_QOS)
        self.diagnostics = SeatDiagnostics(self, (*rows.DIAG_TCU_STATUSES, rows.DIAG_TCU_FMU))
        pairing = self.pairing
        self.create_subscription(JointState, topics.PLANT_STATE, pairing.on_state, qos.PLANT_STATE_QOS, raw=True)
        self.create_subscription(Joy, topics.PEDALS, pairing.on_pedals, qos.PEDALS_QOS, raw=True)
        from rosgraph_msgs.msg import Clock
        self.create_subscription(Clock, topics.CLOCK, pairing.on_clock, qos.CLOCK_NEWEST_QOS, raw=True)
        core = self.core
        binding = core.binding
        self._pass_log()
        for variable in binding.unfed_inputs:
            self.get_logger().info(f'FMU input {variable.name!r} is fed by no signal: it keeps its start value '
                                   f'{variable.start!r}')
        for key, value in core.ignored_parameters.items():
            self.get_logger().warning(f'the FMU has no parameter {key!r}: {key} {value!r} is not applied')
        self.get_logger().info(
            f'FMU TCU ready: {core.path.name} (FMI {core.fmi_version}, {core.model_identifier}), '
            f'{len(binding.inputs)} inputs, {len(binding.parameters)} parameters set, status keys '
            f'{[key for key, _v in binding.status]}, control period {conv.ns_to_seconds(self.period_ns)} s')

    def destroy_node(self):
        core = getattr(self, 'core', None)
        if core is not None:
            core.close()
        return super().destroy_node()

    # ------------------------------------------------------------------- the pairing's calls
    def _resend(self, ns):
        """The plant re-sent the state answered last: the same command again."""
        self._publish_command(ns, self.last_command)

    def _report_pedals(self, ns, error):
        """Pedals read for a step: ERROR ``dct_tcu: pedals`` once per distinct text, OK again at the first
        valid pedals after."""
        if error is not None:
            self.diagnostics.report(rows.DIAG_TCU_PEDALS, ns,
                                    f'rejected {topics.PEDALS} stamped {conv.ns_to_seconds(ns):.9f} s: {error}; '
                                    'using the last valid pedals')
        else:
            self.diagnostics.clear(rows.DIAG_TCU_PEDALS, ns, 'pedals valid again')

    def _lockstep_gap_ended(self, ns, since_ns):
        """A gap ended at ``ns``: said here; the FMU is then asked for a step that does not follow its last,
        and the node fails (:meth:`_answer`)."""
        self.get_logger().warning(f'state and pedals stamped {conv.ns_to_seconds(ns):.9f} s after a gap since '
                                  f'{conv.ns_to_seconds(since_ns):.9f} s: taken up')

    # ------------------------------------------------------------------------------ stepping
    def _answer(self, ns, data, pedals, _pedals_ns):
        time_s = conv.ns_to_seconds(ns)
        state_ok = True
        try:
            values = self._read_state(data)
            if not all(math.isfinite(v) for v in values):
                raise ValueError('a mapped value is not finite: ' + ', '.join(
                    f'{s} {v!r}' for s, v in zip(self.core.state_signals, values) if not math.isfinite(v)))
        except (KeyError, ValueError) as error:
            state_ok = False
            self.states_rejected += 1
            self.pairing.admission['state'].counts[admission.INVALID] += 1
            values = self._good_state
            self.diagnostics.report(rows.DIAG_TCU_STATE, ns, f'plant state stamped {time_s:.9f} s: {error}: '
                                    'both clutches open (the FMU steps on the last good values)')
        else:
            self._good_state = values
            self.diagnostics.clear(rows.DIAG_TCU_STATE, ns, 'plant state valid again')
        last_ns = self.pairing.last_ns
        if self.failure is None and last_ns is not None and ns - last_ns != self.period_ns:
            self._fail(ns, f'the plant state stamped {time_s:.9f} s follows the last one by '
                           f'{conv.ns_to_seconds(ns - last_ns)} s, not the control period '
                           f'{conv.ns_to_seconds(self.period_ns)} s (parameter control_period_s)')
        command = self._safe_command()
        if self.failure is None:
            try:
                out = self.core.step(time_s, values, pedals)
            except FmuStepError as error:
                self._pass_log()                 # the FMU's own words first
                self._fail(ns, str(error))
            else:
                command = out if state_ok else TcuCommand(0.0, 0.0, out.odd_gear_target, out.even_gear_target, 0.0)
        self._pass_log()
        self.last_command = command
        self._publish_command(ns, command)
        self._publish_status(ns)

    def _safe_command(self):
        last = self.last_command
        return TcuCommand(0.0, 0.0, last.odd_gear_target, last.even_gear_target, 0.0)

    def _fail(self, ns, reason):
        self.failure = f'{self.core.path.name}: {reason}'
        self.pairing.stop()                      # a failed control unit goes silent
        text = f'TCU FMU failed at t = {conv.ns_to_seconds(ns):.3f} s: {self.failure}; both clutches open from now on'
        self.get_logger().error(text)
        self.diagnostics.set_status(rows.DIAG_TCU_FMU, ERROR, text, {'failure': self.failure}, ns)
        self.exit_code = 1
        if not self.finished.done():
            self.finished.set_result(self.failure)

    def _pass_log(self):
        logger = self.get_logger()
        log = self.core.log
        while log:
            status, category, text = log.popleft()
            line = f'FMU [{category}] {text}'
            # One call site per severity: rclpy refuses a call site whose severity changes.
            if status in (FMI_OK, FMI_PENDING):
                logger.info(line)
            elif status == FMI_WARNING:
                logger.warning(line)
            else:
                logger.error(line)

    def _publish_command(self, ns, command):
        self.command_pub.publish(conv.tcu_command_bytes(command, ns))

    # ------------------------------------------------------------------------------- status
    def status_values(self) -> dict:
        core = self.core
        values = {'mode': self.mode or 'n/a', 'selector': self.pairing.pedals.selector,
                  **{key: value_text(v) for key, v in core.status_values().items()}}
        values.setdefault('fault', 'fmu_failed' if self.failure else 'none')
        return values

    def _publish_status(self, ns):
        values = self.status_values()
        key = tuple(values.items())
        bucket = ns // self.heartbeat_ns
        heartbeat = bucket != self._heartbeat_bucket
        if key != self._status_key or heartbeat:
            self._status_key = key
            core = self.core
            counters = {'fmu': core.path.name, 'fmi_version': core.fmi_version,
                        'fmu_time_s': '' if core.time_s is None else repr(core.time_s), 'fmu_steps': core.steps}
            level = ERROR if self.failure else OK
            text = f'FMU {core.model_identifier}' + (f' failed: {self.failure}' if self.failure else ' stepping')
            array = self._DiagnosticArray()
            conv.set_stamp(array.header.stamp, ns)
            array.status = [conv.diagnostic_status(rows.TCU_STATUS_NAME, level, text,
                                                   [(k, value_text(v)) for k, v in {**values, **counters}.items()],
                                                   hardware_id=rows.TCU_HARDWARE_ID)]
            self.status_pub.publish(array)
        if heartbeat:
            self._heartbeat_bucket = bucket
            self._heartbeat(ns)

    def summary_values(self) -> dict:
        """The key-values of the heartbeat's ``dct_tcu`` summary status."""
        core = self.core
        return {'fmu': str(core.path), 'fmi_version': core.fmi_version, 'model': core.model_identifier,
                'fmu_time_s': '' if core.time_s is None else repr(core.time_s), 'fmu_steps': core.steps,
                **pairing_values(self.pairing, self.states_rejected), 'failure': self.failure or 'none'}

    def _heartbeat(self, ns):
        self.diagnostics.heartbeat(self.summary_values(), ns)


def main(args=None):
    """``ros2 run dct_tcu fmu_tcu_node --ros-args -p fmu:=TCU.fmu``: 0 on Ctrl-C/SIGTERM, 1 when it cannot
    start (a bad FMU or mapping file, named in the log) or when the FMU failed during the run."""
    from rclpy.exceptions import ParameterException

    return run_main(NODE_NAME, lambda context: FmuTcuNode(context=context), (FmuLoadError, ParameterException), args)


if __name__ == '__main__':
    sys.exit(main())
