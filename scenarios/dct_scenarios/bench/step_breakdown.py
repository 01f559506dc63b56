# Copyright 2026 The DCT SIL testbench authors
# SPDX-License-Identifier: Apache-2.0
"""Where a control step of the closed loop goes: ``step_breakdown_us`` of ``dct-sim bench``.

The real closed loop (:func:`dct_scenarios.loop.runner.run_scenario`, the recorder writing every topic) runs
with its nodes' subscription and timer callbacks, their publishers and the core calls wrapped by one wall
clock that keeps *exclusive* time: while a callback is inside a core call or a publish, the callback's
clock stands still and the call's runs, so every microsecond of the run goes to exactly one part:

``messaging``
    Everything outside the nodes' own code: the executor, rclpy taking each message, the middleware
    (``messaging_dispatch``), and the nodes' publish calls (``messaging_publish``: rclpy and the
    middleware's write).
``core``
    The core calls: ``plant_advance`` (``DctPlant.advance``), ``plant_state`` (``DctPlant.state_values``, reading
    the state out of the core as one flat tuple), ``tcu_step`` (``Tcu.step``), ``driver`` (the scenario's time series,
    ``Scenario.pedals_at``, and the driver model, ``Driver.step``) and ``recorder_write``
    (``McapRecorder.write``: batching and handing over to the writer process).
``node_shells``
    Per node, the code of its callbacks outside those calls: admission, input checks, decoding and
    encoding, stamps, fault and diagnostic bookkeeping, status. ``node_shells_total`` is their sum,
    ``node_shells_share`` that sum over the whole step.

The wrappers call the same functions with the same arguments and hand back their results, so the run
records byte for byte what an unwrapped run records (``tests/scenarios/test_step_breakdown.py`` checks
it against the regression reference). They cost time themselves (two clock reads and a Python call,
about a microsecond, per wrapped call, some 20 per step), which lands in the parts they wrap: the
breakdown's ``step`` is therefore a little more than the closed loop's ``step_cost_us`` of the same
bench, and both are reported.

The window is the lockstep itself: from the moment the nodes are all up to the plant's last step;
``steps`` is the number of control steps made in it.
"""

from __future__ import annotations

import time

DISPATCH = 'messaging_dispatch'
PUBLISH = 'messaging_publish'
CORE_PARTS = ('plant_advance', 'plant_state', 'tcu_step', 'driver', 'recorder_write')
RUNNER_NODE = 'dct_runner'


class ExclusiveClock:
    """Wall time per part, parts nested: entering a part stops the clock of the part it was entered from.

    Time outside every part is :data:`DISPATCH`'s. :meth:`reset` starts the window, :meth:`stop` freezes
    the figures (:attr:`seconds`); the wrappers keep working either way.
    """

    def __init__(self, clock=time.perf_counter):
        self._clock = clock
        self._stack = [DISPATCH]
        self._mark = clock()
        self._seconds = {}
        self._frozen = None
        self._started = self._mark
        self.window_s = None

    def wrap(self, part: str, function):
        """``function`` with its time (exclusive of the parts it enters) counted as ``part``'s."""
        stack, seconds, clock = self._stack, self._seconds, self._clock

        def timed(*args, **kwargs):
            now = clock()
            outer = stack[-1]
            seconds[outer] = seconds.get(outer, 0.0) + now - self._mark
            self._mark = now
            stack.append(part)
            try:
                return function(*args, **kwargs)
            finally:
                now = clock()
                stack.pop()
                seconds[part] = seconds.get(part, 0.0) + now - self._mark
                self._mark = now

        return timed

    def reset(self) -> None:
        now = self._clock()
        self._seconds.clear()
        self._mark = now
        self._frozen = None
        self._started = now

    def stop(self) -> None:
        if self._frozen is not None:
            return
        now = self._clock()
        current = self._stack[-1]
        self._seconds[current] = self._seconds.get(current, 0.0) + now - self._mark
        self._mark = now
        self._frozen = dict(self._seconds)
        self.window_s = now - self._started

    @property
    def seconds(self) -> dict:
        """The time per part of the window (frozen by :meth:`stop`; so far while running)."""
        return dict(self._frozen if self._frozen is not None else self._seconds)


class StepBreakdown:
    """Instruments the nodes of one run (``run_scenario(observe=breakdown.observe)``), then :meth:`result`."""

    def __init__(self):
        self.clock = ExclusiveClock()
        self._plant = None
        self._first_step = self._last_step = None

    def observe(self, nodes: dict) -> None:
        """Wrap the callbacks, publishers and core calls of ``nodes`` (the runner's roles -> nodes)."""
        wrap = self.clock.wrap
        for node in nodes.values():
            if node is None or node.get_name() == RUNNER_NODE:
                continue
            shell = node.get_name()
            for subscription in node.subscriptions:
                subscription.callback = wrap(shell, subscription.callback)
            for timer in node.timers:
                timer.callback = wrap(shell, timer.callback)
            for publisher in node.publishers:
                publisher.publish = wrap(PUBLISH, publisher.publish)
        plant = nodes['plant']
        plant.plant.advance = wrap('plant_advance', plant.plant.advance)
        plant.plant.state_values = wrap('plant_state', plant.plant.state_values)
        tcu = nodes.get('tcu')
        if tcu is not None and hasattr(tcu, 'tcu'):
            tcu.tcu.step = wrap('tcu_step', tcu.tcu.step)
        scenario = nodes['scenario']
        scenario.scenario.pedals_at = wrap('driver', scenario.scenario.pedals_at)
        if scenario.driver is not None:
            scenario.driver.step = wrap('driver', scenario.driver.step)
        recorder = nodes.get('recorder')
        if recorder is not None:
            recorder.recorder.write = wrap('recorder_write', recorder.recorder.write)
        self._plant = plant
        self.clock.reset()
        self._first_step = plant.steps
        plant.finished.add_done_callback(lambda _future: self._stop())

    def _stop(self) -> None:
        self.clock.stop()
        self._last_step = self._plant.steps

    def result(self) -> dict:
        """The breakdown in wall microseconds per control step (the module docstring)."""
        if self._last_step is None:
            self._stop()
        steps = self._last_step - self._first_step
        if steps <= 0:
            raise RuntimeError('step breakdown: the lockstep made no step in the window')
        per_step = {part: s * 1e6 / steps for part, s in self.clock.seconds.items()}
        core = {part: per_step.pop(part, 0.0) for part in CORE_PARTS}
        dispatch, publish = per_step.pop(DISPATCH, 0.0), per_step.pop(PUBLISH, 0.0)
        shells = dict(sorted(per_step.items()))
        step = self.clock.window_s * 1e6 / steps
        shells_total = sum(shells.values())
        return {
            'steps': steps, 'step': step,
            'messaging': dispatch + publish, 'messaging_dispatch': dispatch, 'messaging_publish': publish,
            'core': core, 'core_total': sum(core.values()),
            'node_shells': shells, 'node_shells_total': shells_total, 'node_shells_share': shells_total / step,
        }


def report_line(breakdown: dict, name: str = 'step_breakdown_us') -> str:
    """The breakdown as one line of ``dct-sim bench``'s report, under ``name``."""
    core = ', '.join(f'{part} {us:.1f}' for part, us in breakdown['core'].items())
    shells = ', '.join(f'{node} {us:.1f}' for node, us in breakdown['node_shells'].items())
    return (f'  {name} (instrumented run, {breakdown["step"]:.0f} us per step): messaging '
            f'{breakdown["messaging"]:.1f} (dispatch {breakdown["messaging_dispatch"]:.1f}, publish '
            f'{breakdown["messaging_publish"]:.1f}); core {breakdown["core_total"]:.1f} ({core}); node shells '
            f'{breakdown["node_shells_total"]:.1f} = {100 * breakdown["node_shells_share"]:.0f} % ({shells})')
