# Copyright 2026 The DCT SIL testbench authors
# SPDX-License-Identifier: Apache-2.0
"""The in-process closed loop: plant, scenario, TCU and recorder in one context, until the end time.

:func:`run_scenario` is what the tests and ``dct-sim run`` use::

    from dct_scenarios.loop.runner import run_scenario
    summary = run_scenario('paper_wot', 'runs/paper_wot.mcap')             # TCU: dct_tcu.tcu_node.TcuNode
    summary = run_scenario('paper_wot', None, tcu_factory=MyTcuNode)       # another TCU, no recording
    summary = run_scenario('paper_wot', 'runs/heavy.mcap',                  # a calibration, a setting
                           inputs=RunInputs('my_tcu/tcu.yaml', None, (parse_setting('plant.vehicle.mass_kg=2000'),)))
    print(summary.real_time_factor, summary.messages)

One rclpy context (made here, or the caller's), one ``EventsExecutor`` (single thread) spinning the
four nodes, their messages carried by the middleware or, with ``transport='loopback'``, handed over in
the process (:mod:`.transport`); the MCAP writing runs in a process of its own (:mod:`dct_scenarios.recording.mcap_writer`). The plant is created last and waits until every
state subscriber is matched, so the recorder sees the first step. The run ends when the plant reaches
the scenario's end time (or on Ctrl-C); the answers to the last state are let in, the recording is
finished (also on an error: the file is always closed cleanly), the nodes are destroyed and a
:class:`RunSummary` returned.

The TCU node comes from a factory: any callable taking the keyword arguments of a ``rclpy`` Node
(``context``, ``parameter_overrides``) and returning a node -- a node class is one. The default is
``dct_tcu.tcu_node.TcuNode``; when it cannot be imported the run fails with
:class:`TcuUnavailableError` (nothing stands in for the TCU). The scenario's ``tcu_profile`` and
``tcu_mode`` become the TCU node's parameters ``profile`` and ``mode``; a TCU node that does not
declare a parameter the scenario sets is refused, rather than silently run with its defaults.

A TCU node with a ``failure`` attribute (the FMU TCU node, :mod:`dct_tcu.fmu_tcu_node`) ends the run when
that is set: the answers to the step are let in, the recording is finished and :class:`TcuFailedError`
raised with the reason. With ``external_tcu`` no TCU is created here: the plant waits (up to
``external_wait_s``) for a TCU in another process on the contract's topics -- LOCALHOST discovery (or
the caller's range), the run's ``ROS_DOMAIN_ID`` -- and :class:`RunError` names what is missing when none
appears (see docs/protocol.md).

``inputs`` (a :class:`~dct_scenarios.loop.run_inputs.RunInputs`: a TCU calibration file, a plant parameter
file, single ``tcu.…`` / ``plant.…`` settings) are written, validated, into a temporary folder that lives as
long as the run; the nodes get them as their ``calibration_file`` / ``parameter_file`` parameters, and the
recording gets the :data:`~dct_scenarios.loop.run_inputs.INPUTS_METADATA` record (original paths, settings,
the text of every file used), from which ``dct-sim resim`` rebuilds the same files.

Determinism: the lockstep is a data barrier, so a scenario run twice with the same TCU records
identical bytes on every lockstep topic (``/clock``, state, pedals, command). ``/diagnostics`` differs
in the wall-clock figures of the plant's heartbeat (its real-time factor).
"""

from __future__ import annotations

import importlib
import importlib.util
import json
import os
import tempfile
import time
from dataclasses import dataclass, field
from pathlib import Path

from dct_msgs_py import topics
from dct_msgs_py.node_support import InterruptFlag

from dct_scenarios.loop.preflight import check_run
from dct_scenarios.recording import completeness
from dct_scenarios.scenario.loader import KMH_PER_MPS, Scenario, ScenarioError, load_scenario

from .run_inputs import INPUTS_METADATA, InputError

DEFAULT_TCU = 'dct_tcu.tcu_node:TcuNode'
RUN_METADATA = 'dct_run'
# MCAP metadata holds strings: the plant and TCU parameters of dct_run again, as JSON, so that a
# re-simulation gets their types back
RUN_PARAMETERS_METADATA = 'dct_run_parameters'
TCU_PARAMETERS = ('profile', 'mode')
PROGRESS_PERIOD_S = 0.5
TICK_S = 0.1                     # the runner looks at progress, stalls and Ctrl-C this often (wall)
STALL_TIMEOUT_S = 10.0           # no step and no stray message refused for this long (wall): a stall
FLOODED_STALL_FACTOR = 6         # no step while the nodes keep refusing strays: a flood, given this many times as long
DRAIN_QUIET_S = 0.1
DRAIN_MAX_S = 3.0
LOCKED, SLIPPING = 2, 1


class RunError(RuntimeError):
    """The closed loop cannot run; the message says why and what to do."""


class TcuUnavailableError(RunError):
    """No TCU node: the default ``dct_tcu.tcu_node.TcuNode`` cannot be imported, or a factory spec fails."""


class TcuFailedError(RunError):
    """The TCU under test failed during the run (its ``failure``); the recording was finished."""


EXTERNAL_TCU = 'external process'
EXTERNAL_WAIT_S = 30.0


@dataclass
class RunSummary:
    """What a run did. Times in s, speeds in m/s, distance in m; ``messages`` = recorded per topic."""

    scenario: str
    output: Path | None
    sim_time_s: float
    wall_time_s: float
    real_time_factor: float
    steps: int
    distance_m: float
    max_speed_mps: float
    final_speed_mps: float
    final_gear: int
    tcu: str
    tcu_profile: str | None = None
    tcu_mode: str | None = None
    messages: dict = field(default_factory=dict)
    interrupted: bool = False
    trace: object = None            # a trace_tolerance.TraceTolerance when the scenario has a speed trace

    @property
    def steps_per_s(self) -> float:
        return self.steps / self.wall_time_s if self.wall_time_s > 0 else float('inf')

    def lines(self) -> list[str]:
        text = [
            f'scenario {self.scenario}: {self.sim_time_s:.2f} s simulated in {self.wall_time_s:.2f} s wall '
            f'({self.real_time_factor:.1f}x real time, {self.steps} steps, {self.steps_per_s:.0f} steps/s)'
            + (' -- interrupted' if self.interrupted else ''),
            f'  TCU {self.tcu}, profile {self.tcu_profile or "(default)"}, mode {self.tcu_mode or "(default)"}',
            f'  distance {self.distance_m:.1f} m, max speed {self.max_speed_mps * KMH_PER_MPS:.1f} km/h, final speed '
            f'{self.final_speed_mps * KMH_PER_MPS:.1f} km/h in gear {self.final_gear}',
        ]
        if self.output is not None:
            counts = ', '.join(f'{topic} {n}' for topic, n in self.messages.items())
            text.append(f'  recorded {sum(self.messages.values())} messages to {self.output}: {counts}')
        if self.trace is not None:
            text.append(f'  {self.trace.line()}')
        return text


# ------------------------------------------------------------------------------ TCU factories
def load_factory(spec: str):
    """A factory from ``'package.module:Name'`` or ``'path/to/file.py:Name'``."""
    module_name, sep, attribute = spec.rpartition(':')
    if not sep or not module_name or not attribute:
        raise TcuUnavailableError(f'TCU factory {spec!r}: expected MODULE:NAME or FILE.py:NAME')
    try:
        if module_name.endswith('.py'):
            path = Path(module_name)
            if not path.is_file():
                raise TcuUnavailableError(f'TCU factory {spec!r}: no file {module_name}')
            module_spec = importlib.util.spec_from_file_location(path.stem, path)
            module = importlib.util.module_from_spec(module_spec)
            module_spec.loader.exec_module(module)
        else:
            module = importlib.import_module(module_name)
    except ImportError as error:
        raise TcuUnavailableError(f'TCU factory {spec!r}: cannot import {module_name} ({error})') from None
    try:
        return getattr(module, attribute)
    except AttributeError:
        raise TcuUnavailableError(f'TCU factory {spec!r}: {module_name} has no {attribute!r}') from None


def default_tcu_factory():
    """``dct_tcu.tcu_node.TcuNode``, or :class:`TcuUnavailableError` saying that it is not there."""
    try:
        return load_factory(DEFAULT_TCU)
    except TcuUnavailableError as error:
        raise TcuUnavailableError(
            f'no TCU node: {error}. The closed loop needs a TCU under test; none is faked. Install dct_tcu '
            f'with its tcu_node, or give one: run_scenario(..., tcu_factory=NodeClass) or '
            f'dct-sim run SCENARIO --tcu MODULE:CLASS') from None


def _factory_name(factory) -> str:
    module = getattr(factory, '__module__', '')
    name = getattr(factory, '__qualname__', None) or repr(factory)
    return f'{module}.{name}' if module else name


# ------------------------------------------------------------------------------ helpers
def drive_gear(state) -> int:
    """The gear carrying the drive in a plant state: that of the locked clutch, else of the slipping
    one (the one carrying more torque when both slip), else 0."""
    c1, c2 = state.clutch1_state, state.clutch2_state
    odd, even = state.odd_gear_engaged, state.even_gear_engaged
    if c1 == LOCKED:
        return odd
    if c2 == LOCKED:
        return even
    if c1 == SLIPPING and c2 == SLIPPING:
        return odd if abs(state.clutch1_torque_nm) >= abs(state.clutch2_torque_nm) else even
    if c1 == SLIPPING:
        return odd
    if c2 == SLIPPING:
        return even
    return 0


# ------------------------------------------------------------------------------ the run
def run_scenario(scenario, output=None, *, tcu_factory=None, profile: str | None = None, mode: str | None = None,
                 context=None, progress=None, compression: str = 'zstd', plant_overrides=None,
                 tcu_parameters=None, stall_timeout_s: float = STALL_TIMEOUT_S,
                 log_level: str | None = None, external_tcu: bool = False,
                 external_wait_s: float = EXTERNAL_WAIT_S, faults=None, observe=None,
                 transport: str = 'dds', inputs=None) -> RunSummary:
    """Run ``scenario`` (a name, a path or a :class:`Scenario`) closed loop to its end time.

    ``output``: the MCAP file (``None``: no recorder). ``tcu_factory``: see the module docstring.
    ``profile`` / ``mode`` override the scenario's ``tcu_profile`` / ``tcu_mode``. ``context``: an
    initialised rclpy context to use (left running), else one is made and shut down here.
    ``progress(sim_s, end_s, wall_s)`` is called about every 0.5 s of wall time. ``plant_overrides``:
    extra plant node parameters (name -> value). ``tcu_parameters``: extra TCU node parameters (name ->
    value, e.g. ``{'calibration_file': 'my.yaml'}``), applied like ``profile`` and ``mode``: a TCU node
    that does not declare one is refused. ``inputs``: a ``RunInputs`` (see the module doc); its calibration or
    parameter file cannot be combined with a ``calibration_file`` / ``parameter_file`` given here
    (:class:`~dct_scenarios.loop.run_inputs.InputError`, also for a file or setting that cannot be used).
    ``log_level`` (e.g. ``'warn'``): the nodes' ROS log
    level, for a context made here. Raises :class:`ScenarioError` (malformed scenario),
    :class:`TcuUnavailableError`, :class:`RunError` (stalled lockstep, a node that cannot start); before any
    node starts, :class:`PreflightError`, ``ParameterError``, ``CalibrationError`` or ``TcuConfigurationError``
    for parameter sets that cannot be used or do not fit together (:mod:`preflight`; with the run inputs
    applied). A recording of a run that fails stays as ``OUTPUT.partial``; ``output`` itself is only replaced
    by a finished run.
    Ctrl-C or SIGTERM (from the main thread: handled as a flag during the run) and a
    ``KeyboardInterrupt`` end the run early: the recording is finished as ``OUTPUT.partial`` (``output`` left
    as it was; ``summary.output`` names the partial file) and the summary, with ``interrupted`` set,
    returned. ``external_tcu``: no TCU node here, wait ``external_wait_s`` for one in another process (the
    module docstring); ``profile`` and ``mode`` cannot reach it and are not passed.
    ``faults``: fault specs (``faults.spec.FaultSpec``) injected instead of
    the scenario's ``faults:`` section (None: the scenario's). A run with faults adds the fault node
    between the plant and the TCU (the TCU's lockstep topics remapped), the plant's actuator-fault hook
    and the fault topics to the recording (docs/fault-injection.md); a run without is exactly as before.
    ``observe(nodes)``: called once every node is up, before the lockstep is spun, with the run's nodes by
    role (``plant``, ``scenario``, ``tcu``, ``recorder``, ``faults``; those the run has), for instruments
    that must not change what the nodes do (``dct-sim bench``'s step breakdown).
    ``transport``: how the messages go from publisher to subscriber (:mod:`.transport`): ``'dds'`` (the
    middleware, the default) or ``'loopback'`` (in this process, without the middleware; the same nodes,
    callbacks and serialized messages, the same recording; not with ``external_tcu``).
    """
    if not isinstance(scenario, Scenario):
        scenario = load_scenario(scenario)
    if scenario.path is None:
        raise ScenarioError(f'scenario {scenario.name}: the scenario node loads a file; this one has no path')
    if external_tcu:
        factory = None
    else:
        factory = tcu_factory if tcu_factory is not None else default_tcu_factory()
    tcu_wanted = {} if external_tcu else scenario.tcu_parameters()
    tcu_wanted.update(tcu_parameters or {})
    if external_tcu and (profile is not None or mode is not None or tcu_parameters):
        raise RunError('an external TCU takes no profile, mode or parameters from the run; set them in its process')
    if profile is not None:
        tcu_wanted['profile'] = profile
    if mode is not None:
        tcu_wanted['mode'] = mode
    output = Path(output) if output is not None else None
    from .transport import make_transport

    try:
        carrier = make_transport(transport)
    except ValueError as error:
        raise RunError(str(error)) from None
    if external_tcu and carrier.name != 'dds':
        raise RunError(f'an external TCU needs the middleware: transport {carrier.name!r} stays in this process '
                       "(use transport 'dds')")
    with tempfile.TemporaryDirectory(prefix='dct_run_inputs_') as scratch:
        written = None
        if inputs is not None and not inputs.empty:
            written = inputs.write(scratch)
            if external_tcu and written.tcu_parameters():
                raise RunError('an external TCU takes no calibration or tcu. settings from the run; '
                               'give them to its process')
            for given, extra, name in ((tcu_wanted, written.tcu_parameters(), 'calibration_file'),
                                       (plant_overrides or {}, written.plant_parameters(), 'parameter_file')):
                if name in extra and name in given:
                    raise InputError(f'{name} {given[name]!r} given twice: also by the run inputs')
            tcu_wanted.update(written.tcu_parameters())
            plant_overrides = {**(plant_overrides or {}), **written.plant_parameters()}
        check_run({**scenario.plant_parameters(), **(plant_overrides or {})}, tcu_wanted,
                  default_tcu=tcu_factory is None and not external_tcu)
        return _run(scenario, output, factory, tcu_wanted, context, progress, compression, plant_overrides,
                    stall_timeout_s, log_level, external_tcu, external_wait_s, faults, observe, carrier, written)


def _run(scenario, output, factory, tcu_wanted, context, progress, compression, plant_overrides, stall_timeout_s,
         log_level, external_tcu, external_wait_s, faults, observe, carrier, written):
    import rclpy
    import rclpy.logging
    from rclpy.context import Context
    from rclpy.parameter import Parameter

    from dct_plant.model.parameters import ParameterError
    from dct_plant.plant_node import PARAMETERS as PLANT_PARAMETERS
    from dct_plant.plant_node import PlantConfigurationError, PlantNode

    from dct_scenarios.recording.recorder import RecorderError
    from dct_scenarios.recording.recorder_node import RecorderConfigurationError, RecorderNode
    from dct_msgs_py.node_support import make_executor
    from dct_scenarios.scenario.scenario_node import ScenarioConfigurationError, ScenarioNode

    own_context = context is None
    default_log_level = rclpy.logging.get_logger_level('')
    if own_context:
        os.environ.setdefault('ROS_AUTOMATIC_DISCOVERY_RANGE', 'OFF')   # all nodes are in this process
        if external_tcu and os.environ['ROS_AUTOMATIC_DISCOVERY_RANGE'] == 'OFF':
            raise RunError('an external TCU needs discovery beyond this process: ROS_AUTOMATIC_DISCOVERY_RANGE '
                           'is OFF (use LOCALHOST)')
        context = Context()
        rclpy.init(context=context)
    if log_level:
        # Set here, on the given context too: rcl reads --log-level only at the process's first init.
        rclpy.logging.set_logger_level('', rclpy.logging.get_logging_severity_from_string(log_level))
    nodes, recorder, executor = [], None, None
    # The step every node admits states and answers by (dct_msgs_py.admission): the plant's period.
    period_s = {**scenario.plant_parameters(), **(plant_overrides or {})}.get(
        'control_period_s', PLANT_PARAMETERS['control_period_s'][0])
    specs = faults if faults is not None else scenario.faults
    try:
        from ..faults import fault_run
        injection = fault_run(specs, context)
        if injection is not None:
            nodes.append(carrier.adopt(injection.node))
        try:
            if output is not None:
                extra = [Parameter('topics', value=[*topics.TOPIC_TYPES, *injection.topics])] if injection else []
                recorder = carrier.node_factory(RecorderNode)(context=context, parameter_overrides=[
                    Parameter('output', value=str(output)), Parameter('compression', value=compression), *extra])
                nodes.append(recorder)
            driver = carrier.node_factory(ScenarioNode)(context=context,
                                  parameter_overrides=[Parameter('scenario', value=str(scenario.path)),
                                                       Parameter('control_period_s', value=float(period_s))])
            nodes.append(driver)
        except (RecorderConfigurationError, ScenarioConfigurationError) as error:
            raise RunError(str(error)) from None
        remaps = {'cli_args': injection.tcu_cli_args} if injection is not None else {}
        tcu = None if external_tcu else _start_tcu(carrier.node_factory(factory), context, tcu_wanted,
                                                   name=_factory_name(factory), **remaps)
        if tcu is not None:
            nodes.append(tcu)
        if tcu is not None and tcu.has_parameter('control_period_s') and \
                tcu.get_parameter('control_period_s').value != period_s:
            raise RunError(f'TCU node {tcu.get_name()}: parameter control_period_s '
                           f'{tcu.get_parameter("control_period_s").value!r} is not the plant\'s control period '
                           f'{period_s!r}: give it the same (run_scenario(tcu_parameters=...))')
        plant_parameters = scenario.plant_parameters()
        if external_tcu:
            # The graph may show the external TCU already: count this process's subscribers (the scenario
            # node and the recorder), plus the TCU's.
            plant_parameters['wait_for_subscribers'] = 1 + (recorder is not None) + 1
        else:
            plant_parameters['wait_for_subscribers'] = max(1, driver.count_subscribers(topics.PLANT_STATE))
        plant_parameters.update(plant_overrides or {})
        try:
            plant = carrier.node_factory(PlantNode)(context=context,
                              parameter_overrides=[Parameter(k, value=v) for k, v in plant_parameters.items()])
        except (ParameterError, PlantConfigurationError) as error:
            raise RunError(f'plant: {error}') from None
        nodes.append(plant)
        if injection is not None:
            plant.before_step = injection.plant_hook
        ledgers = _step_ledgers(recorder, plant)
        tcu_name = EXTERNAL_TCU if external_tcu else _factory_name(factory)
        if recorder is not None:
            recorder.add_metadata(RUN_METADATA, {
                'scenario': scenario.name, 'scenario_file': scenario.path, 'end_time_s': scenario.end_time_s,
                'tcu': tcu_name, **{f'tcu_{k}': v for k, v in tcu_wanted.items()},
                **({'faults': json.dumps([spec.to_dict() for spec in specs])} if injection is not None else {}),
                **{f'plant_{k}': v for k, v in plant_parameters.items()}})
            recorder.add_metadata(RUN_PARAMETERS_METADATA, {'plant': json.dumps(plant_parameters),
                                                            'tcu': json.dumps(tcu_wanted)})
            if written is not None:
                recorder.add_metadata(INPUTS_METADATA, written.metadata)

        if observe is not None:
            observe({role: node for role, node in (('plant', plant), ('scenario', driver), ('tcu', tcu),
                                                   ('recorder', recorder),
                                                   ('faults', injection.node if injection else None))
                     if node is not None})
        waker = Waker(context, plant, TICK_S)
        if getattr(tcu, 'finished', None) is not None:
            waker.wake_on(tcu.finished)      # a TCU that fails (its failure) ends the run at that step
        nodes.append(waker.node)
        executor = make_executor(context)
        for node in nodes:
            executor.add_node(node)
        start = time.monotonic()
        interrupted = False
        try:
            with InterruptFlag() as interrupt:
                _spin_to_end(executor, carrier, waker, plant, driver, scenario, start, progress, stall_timeout_s,
                             lambda: interrupt.requested or not context.ok() or _failure(tcu) is not None,
                             external_wait_s if external_tcu else None, 1 + (recorder is not None))
                interrupted = not plant.done and _failure(tcu) is None
        except KeyboardInterrupt:
            interrupted = True
        wall = time.monotonic() - start
        if not interrupted:
            _drain(executor, carrier, recorder, driver)
        messages = {}
        failure = _failure(tcu)
        finished = failure is None and not interrupted
        lost = _recording_losses(ledgers, plant) if finished else {}
        if lost:
            recorder.add_metadata(completeness.LOSSES_METADATA, completeness.losses_metadata(lost, plant.period_ns))
            finished = False
        recorded = output
        if recorder is not None:
            # Only a run that reached its end replaces the target; a failed or interrupted run's recording is
            # finished all the same, as OUTPUT.partial beside it.
            recorder.close(commit=finished)
            recorded = output if finished else recorder.recorder.partial
            counts = recorder.recorder.counts
            messages = {topic: counts[topic] for topic in topics.TOPIC_TYPES if topic in counts}
            messages.update(counts)
        sim = plant.time_ns / 1e9
        state = plant.state
        summary = RunSummary(
            scenario=scenario.name, output=recorded, sim_time_s=sim, wall_time_s=wall,
            real_time_factor=sim / wall if wall > 0 else float('inf'), steps=plant.steps,
            distance_m=state.distance_m, max_speed_mps=max(driver.max_speed_mps, state.vehicle_speed_mps),
            final_speed_mps=state.vehicle_speed_mps, final_gear=drive_gear(state), tcu=tcu_name,
            tcu_profile=tcu_wanted.get('profile'), tcu_mode=tcu_wanted.get('mode'), messages=messages,
            interrupted=interrupted, trace=driver.trace_tolerance)
        if failure is not None:
            kept = f'; what was recorded: {recorder.recorder.partial}' if recorder is not None else ''
            raise TcuFailedError(f'the TCU failed at t = {summary.sim_time_s:.3f} s: {failure}{kept}')
        if lost:
            raise RunError(f'{completeness.describe(lost, plant.period_ns)}; the recording is kept as '
                           f'{recorder.recorder.partial} (marked incomplete)')
        return summary
    except BaseException as error:
        if recorder is not None:               # the target stays as it was; what was recorded, as .partial
            try:
                recorder.close(commit=False)
            except RecorderError:
                pass                           # the first error is what matters
        if isinstance(error, RecorderError):
            raise RunError(str(error)) from None
        raise
    finally:
        if executor is not None:
            executor.shutdown()
        for node in reversed(nodes):
            try:
                node.destroy_node()        # the recorder's finishes its file if still open
            except Exception:              # noqa: BLE001 -- cleaning up; the first error is what matters
                pass
        if own_context:
            context.try_shutdown()
        # The level is the process-wide default, which outlives the context.
        rclpy.logging.set_logger_level('', default_log_level)


def _step_ledgers(recorder, plant) -> dict:
    """The step ledgers of the lockstep topics (:mod:`..recording.completeness`) up to the plant's end time,
    noted by the plant and marked by the recorder; none without a recorder or an end time."""
    if recorder is None or not plant.end_time_s > 0.0:
        return {}
    last_step = round(plant.end_time_s * 1e9) // plant.period_ns + 1
    ledgers = completeness.lockstep_ledgers(plant.period_ns, last_step)
    recorder.keep_step_ledgers(ledgers)
    plant.observe_lockstep(completeness.noting(ledgers))
    return ledgers


def _recording_losses(ledgers, plant) -> dict:
    """The steps of the loop's own lockstep messages that the recording lacks (``{}``: none)."""
    if not ledgers:
        return {}
    lockstep = plant.mode == 'lockstep'
    last = min(plant.published_ns // plant.period_ns, ledgers[topics.CLOCK].last_step)
    wanted = completeness.expected_steps(last, lockstep and 'pedals' in plant.lockstep_inputs,
                                         lockstep and 'command' in plant.lockstep_inputs)
    return completeness.losses(ledgers, wanted)


class Waker:
    """Ends each spin of the executor at the next tick of a wall-clock timer, or when the plant finishes.

    (The events executor's ``spin_until_future_complete(timeout_sec=...)`` does not return at its timeout
    while events keep coming -- and in the lockstep they always do.)
    """

    def __init__(self, context, plant, period_s):
        import rclpy
        from rclpy.clock import Clock, ClockType
        from rclpy.task import Future

        self._Future = Future
        self.future = Future()
        self.node = rclpy.create_node('dct_runner', context=context, start_parameter_services=False,
                                      enable_rosout=False)
        self.node.create_timer(period_s, self._wake, clock=Clock(clock_type=ClockType.STEADY_TIME))
        self.period_s = period_s
        self.wake_on(plant.finished)

    def wake_on(self, future):
        """End the current spin as soon as ``future`` is done (the plant's end, a TCU's failure)."""
        future.add_done_callback(lambda _future: self._wake())

    def _wake(self):
        if not self.future.done():
            self.future.set_result(None)

    def arm(self):
        """The future of the next tick (a new one once the last is done)."""
        if self.future.done():
            self.future = self._Future()
        return self.future

    def spin(self, executor):
        executor.spin_until_future_complete(self.arm(), timeout_sec=4 * self.period_s)




def _start_tcu(factory, context, tcu_wanted, name=None, **node_kwargs):
    """The TCU node from ``factory`` with the parameters the run wants (and ``node_kwargs``, e.g. the fault
    layer's remaps), or RunError saying why not (naming the factory as ``name``, default its own name)."""
    from rclpy.parameter import Parameter

    name = name or _factory_name(factory)
    try:
        tcu = factory(context=context, parameter_overrides=[Parameter(k, value=v) for k, v in tcu_wanted.items()],
                      **node_kwargs)
    except Exception as error:                  # noqa: BLE001 -- any TCU under test: say which and why
        raise RunError(f'the TCU node ({name}) cannot start: {error}') from error
    missing = [name for name in tcu_wanted if not tcu.has_parameter(name)]
    if missing:
        text = (f'TCU node {tcu.get_name()} ({name}) declares no parameter '
                f'{" or ".join(map(repr, missing))}: cannot apply '
                + ', '.join(f'{k} {tcu_wanted[k]!r}' for k in missing))
        tcu.destroy_node()
        raise RunError(text)
    return tcu


def _failure(tcu):
    """What a TCU node reports as its failure (``failure``, e.g. a TCU FMU that returned an error), or None."""
    return getattr(tcu, 'failure', None) if tcu is not None else None


def missing_external_tcu(plant, driver, local_pedals_subscribers) -> list[str]:
    """What of an external TCU the graph does not show yet: its subscriptions and its command publisher
    (``local_pedals_subscribers``: this process's pedals subscriptions, the plant's and the recorder's)."""
    wanted = plant.get_parameter('wait_for_subscribers').value
    missing = []
    if plant.state_pub.get_subscription_count() < wanted:
        missing.append(f'a subscriber on {topics.PLANT_STATE}')
    if driver.count_subscribers(topics.PEDALS) < local_pedals_subscribers + 1:
        missing.append(f'a subscriber on {topics.PEDALS}')
    if plant.command_sub.get_publisher_count() < 1:
        missing.append(f'a publisher on {topics.TCU_COMMAND}')
    return missing


class StallWatch:
    """When a lockstep that makes no step counts as stalled.

    A peer that has died leaves the loop quiet: after ``timeout_s`` (wall) with no step and no message
    refused, it is a stall. A flood is not quiet: its strays are refused by the nodes, but with them the
    nodes' readers may drop the loop's own messages, and the plant re-sends its state once a second until
    one gets through -- the loop goes on when the flood stops. While stray messages keep being refused
    (any reason but ``duplicate``, which the loop's own re-sent answers give), the stall is declared only
    after :data:`FLOODED_STALL_FACTOR` times ``timeout_s``. ``update`` returns None, or how many strays were
    refused since the last step once it is a stall.
    """

    def __init__(self, timeout_s: float, now: float, steps: int, refused: int):
        self.timeout_s = timeout_s
        self._steps, self._refused = steps, refused
        self._last_step = self._last_refusal = now
        self.refused_since_step = 0

    def update(self, now: float, steps: int, refused: int):
        if steps != self._steps:
            self._steps, self._last_step = steps, now
            self.refused_since_step = 0
        if refused != self._refused:
            self.refused_since_step += refused - self._refused
            self._refused, self._last_refusal = refused, now
        quiet_for = now - max(self._last_step, self._last_refusal)
        if quiet_for > self.timeout_s or now - self._last_step > FLOODED_STALL_FACTOR * self.timeout_s:
            return self.refused_since_step
        return None

    def stalled_for(self, now: float) -> float:
        return now - self._last_step


def _strays_refused(plant, driver) -> int:
    """The messages the plant (pedals, command) and the scenario node (state) have refused for a reason a
    stray gives: every reason but ``duplicate``."""
    from dct_msgs_py.admission import DUPLICATE

    counters = [admit.counts for admit in plant.admission.values()] + [driver.admission.counts]
    return sum(count for counts in counters for reason, count in counts.items() if reason != DUPLICATE)


def _spin_to_end(executor, carrier, waker, plant, driver, scenario, start, progress, stall_timeout_s,
                 stop_requested, external_wait_s=None, external_pedals=0):
    watch = StallWatch(stall_timeout_s, start, plant.steps, _strays_refused(plant, driver))
    next_progress = start + PROGRESS_PERIOD_S
    while not plant.done and not stop_requested():
        carrier.spin(executor, waker)
        now = time.monotonic()
        strays = watch.update(now, plant.steps, _strays_refused(plant, driver))
        if external_wait_s is not None and not plant.started:
            if now - start > external_wait_s:
                raise RunError(
                    f'no external TCU within {external_wait_s:.1f} s on ROS_DOMAIN_ID '
                    f'{os.environ.get("ROS_DOMAIN_ID", "0")} (ROS_AUTOMATIC_DISCOVERY_RANGE '
                    f'{os.environ.get("ROS_AUTOMATIC_DISCOVERY_RANGE", "")}): missing '
                    + ', '.join(missing_external_tcu(plant, driver, external_pedals))
                    + ' (RELIABLE, VOLATILE; see docs/protocol.md)')
        elif strays is not None:
            t = plant.time_ns / 1e9
            if not plant.started:
                what = 'the plant never started: its peers (state subscribers, pedals and command publishers) ' \
                       'did not all match'
            elif driver.last_ns != plant.time_ns:
                what = 'no pedals from the scenario node'
            else:
                what = 'no command from the TCU' + (' process' if external_wait_s is not None else ' node')
            flooded = f' while its nodes refused {strays} stray messages' if strays else ''
            raise RunError(f'lockstep stalled at t = {t:.3f} s for {watch.stalled_for(now):.1f} s{flooded}: {what}')
        if progress is not None and now >= next_progress and not plant.done:
            progress(plant.time_ns / 1e9, scenario.end_time_s, now - start)
            next_progress = now + PROGRESS_PERIOD_S
    if progress is not None:
        progress(plant.time_ns / 1e9, scenario.end_time_s, time.monotonic() - start)


def _drain(executor, carrier, recorder, driver):
    """After the last step: let the answers to it and the last diagnostics reach the recorder."""
    deadline = time.monotonic() + DRAIN_MAX_S
    quiet_since, last = time.monotonic(), None
    while time.monotonic() < deadline:
        carrier.spin_once(executor, 0.01)
        counts = recorder.received if recorder is not None else driver.answered
        now = time.monotonic()
        if counts != last:
            last, quiet_since = counts, now
        elif now - quiet_since >= DRAIN_QUIET_S:
            return
