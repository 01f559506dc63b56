# Copyright 2026 The DCT SIL testbench authors
# SPDX-License-Identifier: Apache-2.0
"""The FMU TCU node admits its inputs by stamp as the TCU node does: a stale and a future-stamped state
(``header: auto``) are refused, counted and change nothing; the FMU steps once per control step.

The closed loop of tests/tcu_node (the real plant node, a relay that hands the TCU seat extra states at
3.0 s, a driver) with the project's reference TCU FMU in the seat.
"""

from dct_msgs_py import conversions as conv

from tcu_node.rig import PERIOD_NS, Rig, StaleAndFuture

AT_NS = 3_000_000_000         # in 1st with clutch 1 locked, before the 1->2 upshift
END_S = 4.0


def test_stale_and_future_states_are_refused_and_the_fmu_steps_once_per_step(reference_tcu_fmu, ros_context):
    from dct_tcu.fmu_tcu_node import FmuTcuNode

    rig = Rig(ros_context, plant=[('end_time_s', END_S)], tcu=[('fmu', str(reference_tcu_fmu))],
              hook=StaleAndFuture(AT_NS, AT_NS - 50 * PERIOD_NS), tcu_class=FmuTcuNode)
    try:
        rig.run()
        tcu = rig.tcu
        counts = tcu.pairing.admission['state'].counts
        assert (counts['stale'], counts['future']) == (1, 1) and sum(counts.values()) == 2
        assert tcu.failure is None and tcu.pairing.lockstep_gaps == 0
        steps = round(END_S * 100)
        assert rig.plant.steps == steps and tcu.pairing.answered == steps and tcu.core.steps == steps
        stamps = rig.driver.command_stamps()
        assert stamps == [k * PERIOD_NS for k in range(1, steps + 1)]   # one answer per step, none to the strays
        (before,), (now,) = rig.driver.command_at(AT_NS - PERIOD_NS), rig.driver.command_at(AT_NS)
        assert before.clutch1_pressure_pa > 0.0 and now.clutch1_pressure_pa > 0.0   # driving on, not safe
        values = conv.status_values(tcu.diagnostics.summary(tcu.summary_values()))
        assert values['refused_state_stale'] == '1' and values['refused_state_future'] == '1'
    finally:
        rig.close()


def test_a_reordered_pair_of_states_reaches_the_fmu_in_order(reference_tcu_fmu, ros_context, tmp_path):
    """The fault layer's ``reorder`` on the state channel: state(k+1) comes before the late state(k); it is
    refused as future, kept, and taken in its turn once state(k) is answered (before, the FMU node waited
    for it for ever and the lockstep stalled, as the TCU node did)."""
    from dct_tcu.fmu_tcu_node import FmuTcuNode
    from mcap.reader import make_reader

    from dct_msgs_py import topics
    from dct_scenarios.faults.spec import parse_faults
    from dct_scenarios.loop.runner import run_scenario

    made = []

    def factory(**kwargs):
        made.append(FmuTcuNode(**kwargs))
        return made[-1]

    faults = parse_faults([{'kind': 'reorder', 'channel': 'state', 'when': {'time_s': 1.0}, 'duration_s': 0.1}])
    output = tmp_path / 'reordered.mcap'
    run_scenario('paper_upshift_12_optimal', output, context=ros_context, faults=faults, tcu_factory=factory,
                 tcu_parameters={'fmu': str(reference_tcu_fmu)}, plant_overrides={'end_time_s': 2.0})
    with open(output, 'rb') as stream:
        answered = [conv.TcuCommandReader()(message.data)[0] for _s, _c, message in
                    make_reader(stream).iter_messages(topics=[topics.FAULT_TCU_COMMAND], log_time_order=True)]
    steps = 200
    assert answered == [k * PERIOD_NS for k in range(1, steps + 1)]       # every state answered, in order
    tcu, = made
    assert tcu.failure is None and tcu.core.steps == steps and tcu.pairing.admission['state'].counts['future'] >= 1


def test_an_unreadable_state_is_counted_by_reason_as_the_tcu_node_counts_it(reference_tcu_fmu, ros_context):
    """A state whose engine speed is NaN at 3.0 s: the FMU steps on the last good values, the command of
    that step opens both clutches, and the refusal is in the summary as ``refused_state_invalid`` (as the TCU
    node's is; before, the FMU node counted it only in ``states_rejected``)."""
    import math

    from dct_tcu.fmu_tcu_node import FmuTcuNode

    from tcu_node.rig import copy_state

    def nan_engine_speed(msg, ns):
        if ns != AT_NS:
            return None
        bad = copy_state(msg)
        bad.velocity[list(bad.name).index('engine')] = math.nan
        return [bad]

    rig = Rig(ros_context, plant=[('end_time_s', END_S)], tcu=[('fmu', str(reference_tcu_fmu))],
              hook=nan_engine_speed, tcu_class=FmuTcuNode)
    try:
        rig.run()
        tcu = rig.tcu
        (command,) = rig.driver.command_at(AT_NS)
        assert command.clutch1_pressure_pa == 0.0 and command.clutch2_pressure_pa == 0.0
        assert tcu.states_rejected == 1 and tcu.failure is None
        values = conv.status_values(tcu.diagnostics.summary(tcu.summary_values()))
        assert values['states_rejected'] == '1' and values['refused_state_invalid'] == '1'
    finally:
        rig.close()
