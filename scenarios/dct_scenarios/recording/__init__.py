# Copyright 2026 The DCT SIL testbench authors
# SPDX-License-Identifier: Apache-2.0
"""Recordings in the rosbag2 MCAP profile: the message definitions stored in them
(:mod:`.message_definitions`), the recorder (:mod:`.recorder`, its node :mod:`.recorder_node` and its
writer process :mod:`.mcap_writer`), the step ledger that finds a lockstep message the recorder lost
(:mod:`.completeness`), the streaming reader of recordings (:mod:`.reader`) and the integrity walk every
reader of recordings goes through (:mod:`.integrity`: CRCs checked, damaged chunks listed).

Rank 1: imports ``dct_msgs_py`` and :mod:`dct_scenarios.outputs` only.
"""
