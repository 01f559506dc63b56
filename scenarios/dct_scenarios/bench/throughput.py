# Copyright 2026 The DCT SIL testbench authors
# SPDX-License-Identifier: Apache-2.0
"""``dct-sim bench``: how fast the closed loop runs, and how close it comes to the messaging limit.

Every figure is measured in this one command, on this machine, side by side:

``plant_rtf``
    The physics core alone (:func:`dct_scenarios.loop.plant_drive.plant_only_result`): 1800 s of driving,
    no ROS, simulated seconds per wall second.
``messaging_limit_rtf``
    The closed loop's messaging with no physics and no control logic: stand-ins for the plant, the
    scenario driver and the TCU (:class:`MirrorPlant`, :class:`MirrorDriver`, :class:`MirrorTcu`) exchange
    the same topics, with the same QoS, message types and sizes, serialized by the same codecs and read
    back by the same readers, in the same lockstep, on the same executor, with the real recorder writing
    every message to MCAP -- over as many 10 ms steps as the WLTC class 3b cycle has.
``sil_rtf``
    The full closed loop on WLTC class 3b (plant, TCU, driver model, recorder to MCAP):
    :func:`dct_scenarios.loop.runner.run_scenario` as ``dct-sim run wltc_class3b`` does it.
``sil_to_limit_ratio``
    ``sil_rtf / messaging_limit_rtf``, the medians; also per pair of runs made one after the other.
``loopback_rtf``
    The same closed loop with the loopback transport (:mod:`dct_scenarios.loop.transport`: the same nodes,
    callbacks and serialized messages handed over in the process, without the middleware; the same
    recorder), and ``loopback_to_sil_ratio``, ``loopback_rtf / sil_rtf`` (the medians; per pair too).
``peak_rss_mb``
    Peak resident memory of the closed loop on the full cycle: its process plus the recorder's writer
    process (the sum of the two peaks).
``scaling``
    Wall seconds per simulated second and peak memory for the first quarter, half and all of the cycle.
``step_cost_us``
    Wall microseconds per control step of the messaging limit and of the closed loop (medians).
``step_breakdown_us``
    Where a step of the closed loop goes (:mod:`.step_breakdown`): the messaging, each core call, each
    node's own code around them (``node_shells``, ``node_shells_total``, ``node_shells_share``), from one
    more closed-loop run per repeat with its calls timed (the run of the median step is reported, the
    others' steps under ``runs``). Its recording is byte for byte an untimed run's; the timing itself
    costs a little, so its ``step`` is a little more than ``step_cost_us['closed_loop']``.
``step_breakdown_loopback_us``, ``work_slowdown_over_dds``
    The same breakdown of the closed loop over the loopback transport (one more timed run per repeat), and
    the time of the same core calls and node shells over DDS divided by theirs over the loopback: how much
    slower the very same Python runs next to the middleware.
``against``
    With ``--against REV``: another git revision's ``plant_rtf``, ``messaging_limit_rtf`` and ``sil_rtf``
    measured by its own code, its runs alternating with the current code's, both and their ratios
    (:mod:`.against`).
``work_budget``
    The messaging loop again with a fixed amount of busy work in the TCU stand-in's answer to each step
    (25, 50 and 100 us, holding the GIL as Python logic does), over 300 s of steps: the real-time factor and
    the ratio to the messaging limit that a closed loop doing only that much physics and control work per
    step would reach: what a ratio goal asks of the work per step.
``shell_budget_us``
    What the goals leave the node shells, from this run's own figures (:func:`shell_budget`): the node
    shells' time now (over DDS and over the loopback); what the <= 15 % goal allows them with the rest of the
    step as it is; what ``loopback_to_sil_ratio`` >= 2 allows them (:func:`_loopback_ratio_allowance`);
    what ``sil_to_limit_ratio`` >= 0.55 allows them, and with ``--against`` what the
    ``sil_rtf`` goal against the revision allows them: the step that goal asks for (the messaging limit's
    step over 0.55; the revision's closed-loop step over 1.55), less the messaging limit's step (the same
    topics, codecs, lockstep and recorder, with stand-ins that decode and encode but do no work), less the
    core calls the stand-ins do not make (plant, TCU, driver; timed over the loopback, where the same Python
    runs fastest). A negative allowance means that goal cannot be met even by shells that cost nothing.

Each closed-loop and messaging run is a fresh process (``python -m dct_scenarios.bench.throughput --child ...``)
so that its peak memory is its own and no run inherits another's caches or garbage; the step matrices
come from the on-disk cache, warmed first. The machines are noisy: messaging and closed-loop runs
alternate, and the medians and the per-pair ratios are reported.
"""

from __future__ import annotations

import argparse
import json
import os
import resource
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from dct_msgs_py import cdr, qos, rows, topics
from dct_msgs_py import conversions as conv

from .step_breakdown import report_line

CYCLE = 'wltc_class3b'
CONTROL_PERIOD_NS = 10_000_000
SCALING_FRACTIONS = (0.25, 0.5, 1.0)
WORK_BUDGET_US = (25.0, 50.0, 100.0)
WORK_BUDGET_SIM_S = 300.0
GOALS = {'sil_rtf': 30.0, 'sil_to_limit_ratio': 0.55, 'plant_rtf': 300.0, 'peak_rss_mb': 400.0,
         'node_shells_share': 0.15, 'loopback_to_sil_ratio': 2.0}


# ------------------------------------------------------------------- the messaging limit
class MirrorPlant:
    """The plant's messaging without the plant: ``/clock`` and a full-size state out per step, the pedals
    and command read back with the plant node's readers, the next step once both are in."""

    def __init__(self, context, steps: int, subscribers: int):
        import rclpy
        from rclpy.task import Future
        from rosgraph_msgs.msg import Clock
        from sensor_msgs.msg import JointState, Joy

        self.node = rclpy.create_node('dct_plant', context=context, start_parameter_services=False)
        self.steps, self.subscribers = steps, subscribers
        self.step = 0
        self.finished = Future()
        self._arrays = conv.plant_state_arrays(_sample_state())
        self._read_command = conv.TcuCommandReader()
        self._answers = {}
        self.clock_pub = self.node.create_publisher(Clock, topics.CLOCK, qos.CLOCK_QOS)
        self.state_pub = self.node.create_publisher(JointState, topics.PLANT_STATE, qos.PLANT_STATE_QOS)
        self.pedals_sub = self.node.create_subscription(Joy, topics.PEDALS, self._on_pedals, qos.PEDALS_QOS,
                                                        raw=True)
        self.command_sub = self.node.create_subscription(JointState, topics.TCU_COMMAND, self._on_command,
                                                         qos.TCU_COMMAND_QOS, raw=True)

    def ready(self) -> bool:
        return (self.state_pub.get_subscription_count() >= self.subscribers
                and self.pedals_sub.get_publisher_count() >= 1 and self.command_sub.get_publisher_count() >= 1)

    def publish_step(self):
        self.step += 1
        ns = self.step * CONTROL_PERIOD_NS
        self.clock_pub.publish(cdr.clock_bytes(ns))
        self.state_pub.publish(conv.STATE_WRITER.encode(ns, *self._arrays))

    def _on_pedals(self, data):
        ns, _pedals = conv.pedals_from_bytes(data)
        self._answered(ns, 'pedals')

    def _on_command(self, data):
        ns, _command = self._read_command(data)
        self._answered(ns, 'command')

    def _answered(self, ns, which):
        if ns != self.step * CONTROL_PERIOD_NS:
            return
        got = self._answers.setdefault(ns, set())
        got.add(which)
        if len(got) == 2:
            del self._answers[ns]
            if self.step >= self.steps:
                self.finished.set_result(self.step)
            else:
                self.publish_step()


class MirrorDriver:
    """The scenario node's messaging: reads the vehicle rows from each state, answers with pedals."""

    def __init__(self, context):
        import rclpy
        from sensor_msgs.msg import JointState, Joy

        self.node = rclpy.create_node('dct_scenario', context=context, start_parameter_services=False)
        self._read = cdr.JointStateFields([(rows.StateRow.VEHICLE, rows.POSITION),
                                           (rows.StateRow.VEHICLE, rows.VELOCITY)])
        self._pedals = conv.Pedals(throttle=0.2, selector='D')
        self.pedals_pub = self.node.create_publisher(Joy, topics.PEDALS, qos.PEDALS_QOS)
        self.node.create_subscription(JointState, topics.PLANT_STATE, self._on_state, qos.PLANT_STATE_QOS,
                                      raw=True)

    def _on_state(self, data):
        self._read(data)
        self.pedals_pub.publish(conv.pedals_bytes(self._pedals, cdr.stamp_ns(data)))


class MirrorTcu:
    """The TCU node's messaging: decodes the sensed rows of each state and the pedals, answers with a
    command once both of a step are in."""

    def __init__(self, context, work_s: float = 0.0):
        import rclpy
        from sensor_msgs.msg import JointState, Joy

        self.node = rclpy.create_node('dct_tcu', context=context, start_parameter_services=False)
        from dct_tcu.state_inputs import StateDecoder

        self._work_s = work_s

        self._decoder = StateDecoder()
        self._command = conv.TcuCommand(3.0e5, 0.0, 1, 2, 0.0)
        self._state_ns = self._pedals_ns = None
        self.command_pub = self.node.create_publisher(JointState, topics.TCU_COMMAND, qos.TCU_COMMAND_QOS)
        self.node.create_subscription(JointState, topics.PLANT_STATE, self._on_state, qos.PLANT_STATE_QOS,
                                      raw=True)
        self.node.create_subscription(Joy, topics.PEDALS, self._on_pedals, qos.PEDALS_QOS, raw=True)

    def _on_state(self, data):
        self._decoder.decode_bytes(data)
        self._state_ns = cdr.stamp_ns(data)
        self._answer()

    def _on_pedals(self, data):
        self._pedals_ns, _pedals = conv.pedals_from_bytes(data)
        self._answer()

    def _answer(self):
        if self._state_ns is not None and self._state_ns == self._pedals_ns:
            if self._work_s:
                _busy_work(self._work_s)
            self.command_pub.publish(conv.tcu_command_bytes(self._command, self._state_ns))
            self._state_ns = None


def _busy_work(duration_s: float) -> None:
    """Hold the interpreter (and the GIL) for ``duration_s``, as that much Python logic would."""
    end = time.perf_counter() + duration_s
    while time.perf_counter() < end:
        pass


def _sample_state():
    from dct_plant.model.plant import DctPlant

    plant = DctPlant()
    plant.advance(0.01)
    return plant.state()


def messaging_limit_run(steps: int, output: Path, work_us: float = 0.0) -> dict:
    """One lockstep of the mirrors and the real recorder over ``steps`` control steps (this process);
    ``work_us`` of busy work in each of the TCU stand-in's answers (see ``work_budget``)."""
    os.environ.setdefault('ROS_AUTOMATIC_DISCOVERY_RANGE', 'OFF')
    import rclpy
    from rclpy.context import Context
    from rclpy.parameter import Parameter

    from dct_msgs_py.node_support import make_executor

    from dct_scenarios.recording.recorder_node import RecorderNode
    from dct_scenarios.loop.runner import Waker

    context = Context()
    rclpy.init(args=['--ros-args', '--log-level', 'warn'], context=context)
    executor = None
    nodes = []
    try:
        recorder = RecorderNode(context=context, parameter_overrides=[Parameter('output', value=str(output))])
        driver, tcu = MirrorDriver(context), MirrorTcu(context, work_us * 1e-6)
        plant = MirrorPlant(context, steps, subscribers=3)
        nodes = [recorder, driver.node, tcu.node, plant.node]
        waker = Waker(context, plant, 0.1)
        nodes.append(waker.node)
        executor = make_executor(context)
        for node in nodes:
            executor.add_node(node)
        deadline = time.monotonic() + 10.0
        while not plant.ready():
            if time.monotonic() > deadline:
                raise RuntimeError('messaging benchmark: the mirror nodes did not match within 10 s')
            executor.spin_once(timeout_sec=0.01)
        start = time.monotonic()
        plant.publish_step()
        while not plant.finished.done():
            waker.spin(executor)
        wall = time.monotonic() - start
        recorder.close()
        return {'sim_time_s': steps * CONTROL_PERIOD_NS / 1e9, 'wall_time_s': wall,
                'rtf': steps * CONTROL_PERIOD_NS / 1e9 / wall, 'messages': sum(recorder.recorder.counts.values())}
    finally:
        if executor is not None:
            executor.shutdown()
        for node in reversed(nodes):
            node.destroy_node()
        context.try_shutdown()


def closed_loop_run(end_time_s: float, output: Path, breakdown: bool = False, transport: str = 'dds') -> dict:
    """The full closed loop on the cycle up to ``end_time_s`` (this process), recorded to ``output``, over
    ``transport``; with ``breakdown`` its steps timed part by part (:mod:`.step_breakdown`, under
    ``step_breakdown_us``)."""
    from dct_scenarios.loop.runner import run_scenario
    from .step_breakdown import StepBreakdown

    timing = StepBreakdown() if breakdown else None
    summary = run_scenario(CYCLE, output, plant_overrides={'end_time_s': end_time_s}, log_level='warn',
                           observe=timing.observe if timing else None, transport=transport)
    result = {'sim_time_s': summary.sim_time_s, 'wall_time_s': summary.wall_time_s,
              'rtf': summary.real_time_factor, 'messages': sum(summary.messages.values())}
    if summary.trace is not None:
        result["trace_within_share"] = summary.trace.share_within
    if timing is not None:
        result['step_breakdown_us'] = timing.result()
    return result


def _peak_rss_mb() -> float:
    """Peak resident memory of this process plus that of its finished children -- the recorder's writer
    process -- in MB: an upper bound of the two together (ru_maxrss is in kB on Linux)."""
    own = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
    children = resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss
    return (own + children) / 1024.0


def _child(kind: str, end_time_s: float, work_us: float = 0.0) -> dict:
    """Run one measurement in a fresh process and return its JSON line."""
    with tempfile.TemporaryDirectory(prefix='dct_bench_') as folder:
        command = [sys.executable, '-m', 'dct_scenarios.bench.throughput', '--child', kind, '--end-time', str(end_time_s),
                   '--work-us', str(work_us), '--out', str(Path(folder) / f'{kind}.mcap')]
        done = subprocess.run(command, capture_output=True, text=True, check=False)
    if done.returncode != 0:
        raise RuntimeError(f'benchmark run {kind} ({end_time_s} s) failed:\n{done.stderr[-2000:]}')
    return json.loads(done.stdout.strip().splitlines()[-1])


def cycle_end_time_s() -> float:
    from dct_scenarios.scenario.loader import load_scenario

    return load_scenario(CYCLE).end_time_s


def run_benchmark(repeats: int = 3, plant_duration_s: float = 1800.0, progress=None,
                  end_time_s: float | None = None) -> dict:
    """Every figure of ``dct-sim bench`` (see the module docstring); ``end_time_s``: the cycle only that far
    (default: all of it)."""
    from dct_scenarios.loop.plant_drive import plant_only_result

    say = progress or (lambda _text: None)
    end = cycle_end_time_s() if end_time_s is None else end_time_s
    say(f'plant core alone, {plant_duration_s:.0f} s x {repeats}')
    plant = plant_only_result(plant_duration_s, repeats)
    say(f'warming the step-matrix cache ({CYCLE}, 10 s)')
    _child('sil', 10.0)
    limits, sils, breakdowns, loopbacks, loopback_breakdowns = [], [], [], [], []
    budget_runs = {work_us: [] for work_us in WORK_BUDGET_US}
    for k in range(repeats):
        say(f'messaging limit {k + 1}/{repeats} ({end:.0f} s of steps)')
        limits.append(_child('limit', end))
        say(f'closed loop {k + 1}/{repeats} ({CYCLE}, {end:.0f} s)')
        sils.append(_child('sil', end))
        say(f'closed loop over the loopback transport {k + 1}/{repeats} ({CYCLE}, {end:.0f} s)')
        loopbacks.append(_child('loopback', end))
        say(f'closed loop with its steps timed {k + 1}/{repeats} ({CYCLE}, {end:.0f} s)')
        breakdowns.append(_child('breakdown', end)['step_breakdown_us'])
        say(f'closed loop over the loopback with its steps timed {k + 1}/{repeats} ({CYCLE}, {end:.0f} s)')
        loopback_breakdowns.append(_child('loopback_breakdown', end)['step_breakdown_us'])
        for work_us in WORK_BUDGET_US:
            say(f'messaging with {work_us:.0f} us of work per step {k + 1}/{repeats} ({WORK_BUDGET_SIM_S:.0f} s)')
            budget_runs[work_us].append(_child('limit', WORK_BUDGET_SIM_S, work_us))
    scaling = []
    for fraction in SCALING_FRACTIONS:
        if fraction == 1.0:
            run = sils[len(sils) // 2]
        else:
            say(f'scaling: {CYCLE} to {fraction * end:.0f} s')
            run = _child('sil', fraction * end)
        scaling.append({'sim_time_s': run['sim_time_s'], 'wall_s_per_sim_s': run['wall_time_s'] / run['sim_time_s'],
                        'peak_rss_mb': run['peak_rss_mb']})
    limit_rtf = statistics.median(r['rtf'] for r in limits)
    sil_rtf = statistics.median(r['rtf'] for r in sils)
    loopback_rtf = statistics.median(r['rtf'] for r in loopbacks)
    step_s = CONTROL_PERIOD_NS / 1e9
    work_budget = []
    for work_us, runs in budget_runs.items():
        rtf = statistics.median(r['rtf'] for r in runs)
        work_budget.append({'work_us': work_us, 'rtf': rtf, 'ratio_to_limit': rtf / limit_rtf,
                            'runs': [r['rtf'] for r in runs]})
    breakdowns.sort(key=lambda b: b['step'])
    loopback_breakdowns.sort(key=lambda b: b['step'])
    breakdown, loopback_breakdown = (runs[len(runs) // 2] for runs in (breakdowns, loopback_breakdowns))
    costs = [s['wall_s_per_sim_s'] for s in scaling]
    memories = [s['peak_rss_mb'] for s in scaling]
    result = {
        'plant_rtf': plant['plant_rtf'],
        'messaging_limit_rtf': limit_rtf,
        'sil_rtf': sil_rtf,
        'sil_to_limit_ratio': sil_rtf / limit_rtf,
        'loopback_rtf': loopback_rtf,
        'loopback_to_sil_ratio': loopback_rtf / sil_rtf,
        'peak_rss_mb': max(r['peak_rss_mb'] for r in sils),
        'scaling': scaling,
        'scaling_cost_ratio': max(costs) / min(costs),
        'scaling_rss_ratio': max(memories) / min(memories),
        'step_cost_us': {'messaging_limit': step_s / limit_rtf * 1e6, 'closed_loop': step_s / sil_rtf * 1e6},
        'step_breakdown_us': breakdown,
        'step_breakdown_loopback_us': loopback_breakdown,
        'work_slowdown_over_dds': _work_us(breakdown) / _work_us(loopback_breakdown),
        'work_budget': work_budget,
        'runs': {'step_breakdown_step_us': [b['step'] for b in breakdowns],
                 'step_breakdown_loopback_step_us': [b['step'] for b in loopback_breakdowns],
                 'plant_rtf': plant['plant_rtf_runs'], 'messaging_limit_rtf': [r['rtf'] for r in limits],
                 'sil_rtf': [r['rtf'] for r in sils],
                 'sil_to_limit_ratio_pairs': [s['rtf'] / m['rtf'] for s, m in zip(sils, limits)],
                 'loopback_rtf': [r['rtf'] for r in loopbacks],
                 'loopback_to_sil_ratio_pairs': [b['rtf'] / s['rtf'] for b, s in zip(loopbacks, sils)]},
        'cycle': CYCLE, 'cycle_s': end, 'control_period_s': CONTROL_PERIOD_NS / 1e9, 'repeats': repeats,
        'trace_within_share': sils[0].get('trace_within_share'),
        'messages_per_run': sils[0]['messages'],
        'machine': {'cpus': os.cpu_count(), 'python': sys.version.split()[0]},
        'goals': GOALS,
    }
    return result


def shell_budget(result: dict) -> dict:
    """``shell_budget_us`` of a bench result with both step breakdowns (the module docstring); its
    ``sil_goal`` only when the result has ``against``."""
    dds, loopback = result['step_breakdown_us'], result['step_breakdown_loopback_us']
    share = GOALS['node_shells_share']
    limit_step = result['step_cost_us']['messaging_limit']
    # The stand-ins make no core calls but the recorder's, which the limit's step therefore holds already.
    cores = sum(us for part, us in loopback['core'].items() if part != 'recorder_write')
    budget = {'node_shells': dds['node_shells_total'], 'node_shells_loopback': loopback['node_shells_total'],
              'messaging_limit_step': limit_step, 'cores_without_recorder_loopback': cores,
              'share_goal': share / (1.0 - share) * (dds['step'] - dds['node_shells_total']),
              'limit_ratio_goal': limit_step / GOALS['sil_to_limit_ratio'] - limit_step - cores,
              'loopback_ratio_goal': _loopback_ratio_allowance(result)}
    if 'against' in result:
        from .against import GOALS as AGAINST_GOALS

        period_us = result['control_period_s'] * 1e6
        goal_step = period_us / (result['against']['sil_rtf']['revision'] * AGAINST_GOALS['sil_rtf'])
        budget.update({'sil_goal': goal_step - limit_step - cores, 'sil_goal_step': goal_step})
    return budget


def _loopback_ratio_allowance(result: dict) -> float:
    """What ``loopback_to_sil_ratio`` >= 2 allows the node shells over DDS: Python removed from both transports
    shortens the loopback's step by its time there and the DDS step by ``work_slowdown_over_dds`` times that,
    so the ratio reaches 2 once ``(2 * loopback_step - dds_step) / (2 - slowdown)`` us of it are gone (the
    untimed runs' steps, medians)."""
    period_us, slowdown = result['control_period_s'] * 1e6, result['work_slowdown_over_dds']
    goal = GOALS['loopback_to_sil_ratio']
    removed = (goal * period_us / result['loopback_rtf'] - period_us / result['sil_rtf']) / (goal - slowdown)
    return result['step_breakdown_us']['node_shells_total'] - slowdown * removed


def shell_budget_line(budget: dict, revision: str | None = None) -> str:
    """``shell_budget_us`` as one line of the report."""
    line = (f'  shell_budget_us: the node shells take {budget["node_shells"]:.1f} '
            f'({budget["node_shells_loopback"]:.1f} over the loopback); the goals allow them: share <= 15 % '
            f'{budget["share_goal"]:.1f}, loopback_to_sil >= 2 {budget["loopback_ratio_goal"]:.1f}, '
            f'sil_to_limit >= 0.55 {budget["limit_ratio_goal"]:.1f}')
    if 'sil_goal' in budget:
        line += f', sil_rtf >= 1.55x {revision} {budget["sil_goal"]:.1f} (a {budget["sil_goal_step"]:.0f} us step)'
    return (line + f'; the last {"two" if "sil_goal" in budget else "one"} after the messaging limit\'s '
            f'{budget["messaging_limit_step"]:.0f} us and the cores\' {budget["cores_without_recorder_loopback"]:.1f}')


def _work_us(breakdown: dict) -> float:
    """The core calls and the node shells of a step breakdown: the Python of the closed loop."""
    return breakdown['core_total'] + breakdown['node_shells_total']


def report_lines(result: dict) -> list[str]:
    goals = result['goals']

    def verdict(key, value, at_most=False):
        goal = goals[key]
        met = value <= goal if at_most else value >= goal
        return f'(goal {"<" if at_most else ">="} {goal:g}: {"met" if met else "NOT met"})'

    runs = result['runs']
    listed = lambda values, fmt='.1f': ', '.join(f'{v:{fmt}}' for v in values)    # noqa: E731
    lines = [
        f'dct-sim bench: {result["cycle"]} ({result["cycle_s"]:.0f} s, {result["control_period_s"] * 1e3:.0f} ms '
        f'steps), medians of {result["repeats"]} runs, {result["machine"]["cpus"]} CPUs',
        f'  plant_rtf            {result["plant_rtf"]:8.1f}x  {verdict("plant_rtf", result["plant_rtf"])}  '
        f'runs {listed(runs["plant_rtf"])}',
        f'  messaging_limit_rtf  {result["messaging_limit_rtf"]:8.1f}x  runs {listed(runs["messaging_limit_rtf"])}',
        f'  sil_rtf              {result["sil_rtf"]:8.1f}x  {verdict("sil_rtf", result["sil_rtf"])}  '
        f'runs {listed(runs["sil_rtf"])}',
        f'  sil_to_limit_ratio   {result["sil_to_limit_ratio"]:8.2f}   '
        f'{verdict("sil_to_limit_ratio", result["sil_to_limit_ratio"])}  '
        f'pairs {listed(runs["sil_to_limit_ratio_pairs"], ".2f")}',
        *([f'  loopback_rtf         {result["loopback_rtf"]:8.1f}x  runs {listed(runs["loopback_rtf"])}',
           f'  loopback_to_sil      {result["loopback_to_sil_ratio"]:8.2f}   '
           f'{verdict("loopback_to_sil_ratio", result["loopback_to_sil_ratio"])}  '
           f'pairs {listed(runs["loopback_to_sil_ratio_pairs"], ".2f")}'] if 'loopback_rtf' in result else []),
        f'  peak_rss_mb          {result["peak_rss_mb"]:8.0f}   '
        f'{verdict("peak_rss_mb", result["peak_rss_mb"], at_most=True)}',
        '  scaling (wall s per simulated s, peak MB): ' + '; '.join(
            f'{s["sim_time_s"]:.0f} s -> {s["wall_s_per_sim_s"] * 1e3:.1f} ms/s, {s["peak_rss_mb"]:.0f} MB'
            for s in result['scaling'])
        + f'  (max/min cost {result["scaling_cost_ratio"]:.2f}, memory {result["scaling_rss_ratio"]:.2f})',
        f'  step_cost_us: messaging limit {result["step_cost_us"]["messaging_limit"]:.0f}, '
        f'closed loop {result["step_cost_us"]["closed_loop"]:.0f} (wall us per 10 ms step)',
        '  work_budget (the messaging loop with busy work per step): ' + '; '.join(
            f'{b["work_us"]:.0f} us -> {b["rtf"]:.1f}x, ratio {b["ratio_to_limit"]:.2f}' for b in result['work_budget']),
    ]
    if 'against' in result:
        from .against import report_lines as against_lines

        lines.extend(against_lines(result['against']))
    if 'step_breakdown_us' in result:
        breakdown = result['step_breakdown_us']
        lines.append(report_line(breakdown) + '  '
                     + verdict('node_shells_share', breakdown['node_shells_share'], at_most=True))
    if 'step_breakdown_loopback_us' in result:
        lines.append(report_line(result['step_breakdown_loopback_us'], 'step_breakdown_loopback_us')
                     + f'  (the same core calls and shells {result["work_slowdown_over_dds"]:.2f}x as long over DDS)')
    if 'shell_budget_us' in result:
        lines.append(shell_budget_line(result['shell_budget_us'], result.get('against', {}).get('revision')))
    return lines


def main(argv=None) -> int:
    """``dct-sim bench [--json] [--repeats N]`` and the child runs it starts."""
    parser = argparse.ArgumentParser(prog='dct-sim bench', description=__doc__.split('\n\n')[0])
    parser.add_argument('--json', action='store_true', help='print the figures as one JSON object')
    parser.add_argument('--repeats', type=int, default=3, help='messaging and closed-loop runs each (default 3)')
    parser.add_argument('--end-time', type=float, metavar='S',
                        help='run the cycle only to S s of simulated time (default: all of it)')
    parser.add_argument('--against', metavar='REV',
                        help='also measure git revision REV (its own code, in a temporary worktree), its runs '
                             'alternating with the current code\'s: both and their ratios under "against"')
    parser.add_argument('--child', choices=('limit', 'sil', 'breakdown', 'loopback', 'loopback_breakdown'),
                        help=argparse.SUPPRESS)
    parser.add_argument('--work-us', type=float, default=0.0, help=argparse.SUPPRESS)
    parser.add_argument('--out', help=argparse.SUPPRESS)
    args = parser.parse_args(argv)
    if args.work_us < 0.0:
        parser.error(f'--work-us: value {args.work_us} must not be negative')
    if args.child:
        os.environ.setdefault('ROS_AUTOMATIC_DISCOVERY_RANGE', 'OFF')
        if args.child == 'limit':
            result = messaging_limit_run(round(args.end_time * 1e9 / CONTROL_PERIOD_NS), Path(args.out), args.work_us)
        else:
            result = closed_loop_run(args.end_time, Path(args.out),
                                     breakdown=args.child in ('breakdown', 'loopback_breakdown'),
                                     transport='loopback' if args.child.startswith('loopback') else 'dds')
        result['peak_rss_mb'] = _peak_rss_mb()
        print(json.dumps(result))
        return 0
    if args.repeats < 1:
        parser.error(f'--repeats: value {args.repeats} must be at least 1')
    if args.end_time is not None and not args.end_time > 0.0:
        parser.error(f'--end-time: value {args.end_time} must be positive')
    progress = None if args.json else (lambda text: print(f'  ... {text}', file=sys.stderr, flush=True))
    result = run_benchmark(args.repeats, progress=progress, end_time_s=args.end_time)
    if args.against:
        from .against import AgainstError, compare

        try:
            result['against'] = compare(args.against, args.repeats, result['cycle_s'],
                                        min(1800.0, result['cycle_s']), progress)
        except AgainstError as error:
            print(f'dct-sim bench: --against {args.against}: {error}', file=sys.stderr)
            return 2
    result['shell_budget_us'] = shell_budget(result)
    if args.json:
        print(json.dumps(result, indent=2))
    else:
        print('\n'.join(report_lines(result)))
    return 0


if __name__ == '__main__':
    sys.exit(main())
