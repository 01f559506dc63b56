# Copyright 2026 The DCT SIL testbench authors
# SPDX-License-Identifier: Apache-2.0
"""Pairing edge cases, driven through the node's subscription callbacks (its pairing's) directly: no executor,
no timing."""

import math

import pytest

from dct_msgs_py import conversions as conv
from dct_msgs_py import rows
from dct_msgs_py.conversions import Pedals
from dct_plant.model.parameters import load_parameters
from dct_plant.model.plant import DctPlant, InitialConditions

PERIOD_NS = 10_000_000


@pytest.fixture
def node(ros_context):
    from dct_tcu.tcu_node import TcuNode

    tcu_node = TcuNode(context=ros_context)
    published = []
    read_command = conv.TcuCommandReader()          # the node publishes serialized commands
    tcu_node.command_pub.publish = lambda data: published.append(read_command(data))
    tcu_node.published = published
    yield tcu_node
    tcu_node.destroy_node()


@pytest.fixture(scope='module')
def states():
    """Serialized plant states (what the node's raw subscription gets) of 1st meshed at rest, stamped 10,
    20, ... ms."""
    plant = DctPlant(load_parameters(), InitialConditions(odd_gear=1))
    out = []
    for k in range(1, 6):
        plant.advance(0.01)
        out.append(conv.STATE_WRITER.encode(k * PERIOD_NS, *conv.plant_state_arrays(plant.state())))
    return out


def _pedals(ns, **fields):
    return conv.pedals_bytes(Pedals(**{'selector': 'D', **fields}), ns)


def test_state_and_pedals_pair_in_either_order(node, states):
    node.pairing.on_state(states[0])
    assert node.published == []                            # waits for pedals(t_1)
    node.pairing.on_pedals(_pedals(PERIOD_NS))
    assert [ns for ns, _c in node.published] == [PERIOD_NS]
    node.pairing.on_pedals(_pedals(2 * PERIOD_NS))         # pedals first this time
    assert len(node.published) == 1
    node.pairing.on_state(states[1])
    assert [ns for ns, _c in node.published] == [PERIOD_NS, 2 * PERIOD_NS]
    node.pairing.on_pedals(_pedals(2 * PERIOD_NS, throttle=1.0))  # a late duplicate: refused
    assert node.pairing.admission['pedals'].counts['stale'] == 1 and node.pairing.answered == 2


def test_a_newer_state_answers_the_one_still_waiting_with_the_last_pedals(node, states):
    node.pairing.on_state(states[0])
    node.pairing.on_pedals(_pedals(PERIOD_NS, throttle=0.2))
    node.pairing.on_state(states[1])                       # no pedals for t_2 ...
    node.pairing.on_state(states[2])                       # ... and t_3 comes: t_2 answered now
    assert [ns for ns, _c in node.published] == [PERIOD_NS, 2 * PERIOD_NS]
    assert node.pairing.answered_without_pedals == 1
    node.pairing.on_pedals(_pedals(3 * PERIOD_NS, throttle=0.2))
    assert [ns for ns, _c in node.published][-1] == 3 * PERIOD_NS and node.pairing.answered == 3


def test_a_long_wait_for_pedals_is_warned_about(node, states):
    node.pairing.on_state(states[0])
    pending = node.pairing.pending
    node.pairing.pending = pending._replace(since=pending.since - 100.0)  # as if it had waited 100 s
    node._supervise()
    status = node.diagnostics.statuses[rows.DIAG_TCU_LOCKSTEP]
    assert conv.status_level(status) == 1 and 'waited' in status.message and 'pedals' in status.message
    node.pairing.on_pedals(_pedals(PERIOD_NS))
    assert conv.status_level(node.diagnostics.statuses[rows.DIAG_TCU_LOCKSTEP]) == 0


def test_a_core_exception_gives_the_safe_command_and_the_node_goes_on(node, states):
    def broken(_inputs):
        raise ZeroDivisionError('test')

    node.tcu.step = broken
    node.pairing.on_state(states[0])
    node.pairing.on_pedals(_pedals(PERIOD_NS, throttle=0.5))
    (ns, command), = node.published
    assert ns == PERIOD_NS and (command.clutch1_pressure_pa, command.clutch2_pressure_pa) == (0.0, 0.0)
    assert node.core_errors == 1 and node.input_fault == 'core_error'
    assert 'ZeroDivisionError' in node.diagnostics.statuses[rows.DIAG_TCU_STATE].message
    assert command.torque_reduction_nm == 0.0 and math.isfinite(command.clutch1_pressure_pa)


def test_bytes_without_a_stamp_are_rejected_and_counted(node, states):
    node.pairing.on_state(b'\x07\x07\x00\x00')
    node.pairing.on_pedals(b'\x00\x01')
    admission = node.pairing.admission
    undecodable = (admission['state'].counts['undecodable'], admission['pedals'].counts['undecodable'])
    assert undecodable == (1, 1) and node.published == []
    node.pairing.on_state(states[0])                        # and the lockstep goes on
    node.pairing.on_pedals(_pedals(PERIOD_NS))
    assert [ns for ns, _c in node.published] == [PERIOD_NS]


def test_a_future_state_or_pedals_is_refused_and_the_right_one_after_it_is_taken(node, states):
    future_state = bytearray(states[0])
    future_state[4:8] = (1_797_000_000).to_bytes(4, 'little')      # header: auto -- wall-clock seconds
    node.pairing.on_state(bytes(future_state))
    node.pairing.on_pedals(_pedals(1_797_000_000 * 10 ** 9))
    node.pairing.on_pedals(_pedals(0))                              # a zero stamp: counted and logged
    node.pairing.on_pedals(_pedals(PERIOD_NS + 1))                  # off the grid, ahead
    assert node.published == [] and node.pairing.pending is None and node.pairing.pedals_by_ns == {}
    counts = {name: {r: n for r, n in a.counts.items() if n} for name, a in node.pairing.admission.items()}
    assert counts == {'state': {'future': 1}, 'pedals': {'future': 2, 'zero_stamp': 1}}
    node.pairing.on_state(states[0])                                # nothing refused changed what comes next
    node.pairing.on_pedals(_pedals(PERIOD_NS))
    assert [ns for ns, _c in node.published] == [PERIOD_NS]
    node.pairing.on_pedals(_pedals(PERIOD_NS))                      # already answered: stale
    node.pairing.on_pedals(_pedals(2 * PERIOD_NS, throttle=0.25))   # the next step's pedals may come first ...
    node.pairing.on_pedals(_pedals(2 * PERIOD_NS, throttle=0.9))    # ... once: the first one wins
    node.pairing.on_state(states[1])
    assert [ns for ns, _c in node.published] == [PERIOD_NS, 2 * PERIOD_NS]
    assert node.pairing.pedals.throttle == 0.25
    pedals_counts = node.pairing.admission['pedals'].counts
    assert pedals_counts['stale'] == 1 and pedals_counts['duplicate'] == 1
