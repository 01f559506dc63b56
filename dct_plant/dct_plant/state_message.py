# Copyright 2026 The DCT SIL testbench authors
# SPDX-License-Identifier: Apache-2.0
"""The plant's side of the contract: its own types from the contract's messages.

The contract (:mod:`dct_msgs_py.rows`, :mod:`dct_msgs_py.conversions`) owns the row layout of
``/dct/plant/state`` and imports nothing of the plant. Here the layout meets the plant core's dataclasses:

* :func:`joint_state_to_plant_state`: a ``/dct/plant/state`` JointState -> ``PlantState``, every field
  including the energy ledger exactly as published (``ValueError`` naming the row for a missing or
  duplicated row, a wrong array length, a NaN or infinity, a non-integer code);
* :data:`state_arrays`: ``DctPlant.state_values()`` -> the values of the rows, slot by slot, as the plant
  node publishes them every step (no ``PlantState`` built);
* :func:`plant_inputs`: the pedals and the TCU command of one step -> ``PlantInputs`` (not validated:
  ``PlantInputs.validate`` checks the ranges, which are the plant's parameters).

The decode plan is built once, on first use, and checks that the layout carries exactly the fields of
``PlantState`` and ``EnergyLedger`` (a ``RuntimeError`` says which differ).
"""

from __future__ import annotations

import dataclasses

from dct_msgs_py import rows as R
from dct_msgs_py.conversions import (Pedals, TcuCommand, as_bool, as_int, carried_state_fields, layout_position,
                                     plant_state_row_values, state_arrays_reader)

from .model.energy_ledger import EnergyLedger
from .model.plant import STATE_VALUE_NAMES, PlantInputs, PlantState

# DctPlant.state_values() -> the (position, velocity, effort) values of /dct/plant/state's rows.
state_arrays = state_arrays_reader(STATE_VALUE_NAMES)

_FLOAT, _INT, _BOOL, _FLOAT_TUPLE, _INT_TUPLE, _LEDGER = range(6)
_decode_plan_cache = []


def _build_decode_plan():
    """(plan, sources, labels): per PlantState field its kind, value count and name; per value its
    (slot, layout row number, label)."""
    state_fields = [f.name for f in dataclasses.fields(PlantState)]
    missing = [f for f in state_fields if f not in carried_state_fields()]
    extra = sorted(carried_state_fields() - set(state_fields))
    ledger_fields = [f.name for f in dataclasses.fields(EnergyLedger)]
    if missing or extra or ledger_fields != list(R.ENERGY_FIELDS):
        raise RuntimeError(
            'dct_msgs_py.rows.PLANT_STATE_LAYOUT does not match dct_plant: PlantState fields without a row '
            f'{missing}, rows for unknown fields {extra}, EnergyLedger fields {ledger_fields} vs '
            f'rows.ENERGY_FIELDS {list(R.ENERGY_FIELDS)}')
    plan = []
    sources = []
    for name in state_fields:
        if name == 'energy':
            paths = [f'energy.{f}' for f in ledger_fields]
            kind = _LEDGER
        elif name in ('sleeve_positions', 'sleeve_phases'):
            paths = [f'{name}[{i}]' for i in range(len(R.SLEEVES))]
            kind = _INT_TUPLE if name in R.INTEGER_STATE_FIELDS else _FLOAT_TUPLE
        else:
            paths = [name]
            kind = _INT if name in R.INTEGER_STATE_FIELDS else _BOOL if name in R.BOOLEAN_STATE_FIELDS else _FLOAT
        for path in paths:
            number, slot = layout_position(path)
            label = f'plant state: row {R.PLANT_STATE_ROWS[number]!r} {R.SLOT_NAMES[slot]} ({path})'
            sources.append((slot, number, label))
        plan.append((kind, len(paths), name))
    labels = [label for _slot, _number, label in sources]
    return plan, sources, labels


def joint_state_to_plant_state(msg) -> PlantState:
    """``sensor_msgs/JointState`` of ``/dct/plant/state`` -> PlantState (ValueError naming a bad row)."""
    if not _decode_plan_cache:
        _decode_plan_cache.append(_build_decode_plan())
    plan, sources, labels = _decode_plan_cache[0]
    values = plant_state_row_values(msg, sources)
    args = []
    at = 0
    for kind, count, _name in plan:
        if kind == _FLOAT:
            args.append(values[at])
        elif kind == _INT:
            args.append(as_int(values[at], labels[at]))
        elif kind == _BOOL:
            args.append(as_bool(values[at], labels[at]))
        elif kind == _FLOAT_TUPLE:
            args.append(tuple(values[at:at + count]))
        elif kind == _INT_TUPLE:
            args.append(tuple(as_int(values[i], labels[i]) for i in range(at, at + count)))
        else:
            args.append(EnergyLedger(*values[at:at + count]))
        at += count
    return PlantState(*args)


def plant_inputs(pedals: Pedals, command: TcuCommand) -> PlantInputs:
    """The plant core's ``PlantInputs`` from the pedals and the TCU command of one step (not validated)."""
    return PlantInputs(
        throttle=pedals.throttle, brake=pedals.brake,
        clutch1_pressure_pa=command.clutch1_pressure_pa, clutch2_pressure_pa=command.clutch2_pressure_pa,
        odd_gear_target=command.odd_gear_target, even_gear_target=command.even_gear_target,
        torque_reduction_nm=command.torque_reduction_nm, grade_rad=pedals.grade_rad)
