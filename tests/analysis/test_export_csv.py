# Copyright 2026 The DCT SIL testbench authors
# SPDX-License-Identifier: Apache-2.0
"""``dct-sim export --csv``: one row per plant state, the columns by their names, every value exactly the
recorded float64 (read back here with the standard library's csv module, not with the writer's library)."""

from __future__ import annotations

import csv
import dataclasses
import math

import numpy as np
import pytest

from dct_scenarios.analysis import export
from dct_scenarios.analysis.export import CSV_COLUMNS, export_csv
from dct_scenarios.loop.runner import run_scenario
from dct_scenarios.recording.reader import read_recording


@pytest.fixture(scope='module')
def launch(tmp_path_factory):
    path = tmp_path_factory.mktemp('export') / 'launch.mcap'
    run_scenario('paper_launch_aggressive', path, transport='loopback')
    return read_recording(path)


@pytest.mark.parametrize('rows_per_block', [None, 17])
def test_every_value_reads_back_to_the_recorded_double(launch, tmp_path, monkeypatch, rows_per_block):
    if rows_per_block is not None:         # many blocks formatted at once on the writer's threads, in order
        monkeypatch.setattr(export, 'ROWS_PER_BLOCK', rows_per_block)
        assert len(launch.t_s) > 20 * rows_per_block
    # a step without its pedals message (lost, or in a damaged chunk) is NaN in the recording
    pedals = {key: values.copy() for key, values in launch.pedals.items()}
    pedals['throttle'][3] = math.nan
    launch = dataclasses.replace(launch, pedals=pedals)
    out = tmp_path / 'launch.csv'
    assert export_csv(launch, out) == len(launch.t_s)
    with open(out, newline='', encoding='ascii') as stream:
        rows = list(csv.reader(stream))
    assert rows[0] == [name for name, _f in CSV_COLUMNS]
    assert len(rows) == 1 + len(launch.t_s)
    for j, (name, column) in enumerate(CSV_COLUMNS):
        recorded = np.asarray(column(launch), dtype=float)
        text = [row[j] for row in rows[1:]]
        written = np.array([float(value) for value in text])
        assert np.array_equal(written, recorded, equal_nan=True), name
        assert all(value == 'nan' for value, x in zip(text, recorded) if math.isnan(x)), name
    assert rows[4][1] == 'nan'
