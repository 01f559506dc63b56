# Copyright 2026 The DCT SIL testbench authors
# SPDX-License-Identifier: Apache-2.0
# The aggressive WOT launch (paper Figs. 6-7): search the launch pressure ramp, its landing, the engine speed
# target and the gains of the feedback that holds it, for a profile that is smoother (peak jerk, VDV) and
# cooler (clutch energy) than the hand-tuned 'aggressive' one and locks up no later.
# The hand-tuned profile's targets (300 rad/s at full throttle) lie above any engine speed of this launch
# (the engine peaks near 131 rad/s), so its feedback never acts: scaling the target table down brings it in.
# Each objective is also a constraint at the baseline's value: the feasible trials are then exactly those
# that dominate the hand-tuned profile, and the constrained sampler spends its trials there instead of on
# the far ends of the trade-off (with the lock-up time alone as a constraint, 200 trials found none:
# docs/campaigns.md).
description: aggressive WOT launch profile against the hand-tuned one
scenarios: [paper_launch_aggressive]
sampler: tpe
seed: 2007
trials: 200
batch: 8
baseline: true
profile_name: optimized
variables:
  tcu.launch_profiles.launch.aggressive.counter: {scale: [0.6, 1.4]}
  tcu.launch_profiles.launch.aggressive.pressure[0]: {low: 0.15, high: 0.6}
  tcu.launch_profiles.launch.aggressive.pressure[1]: {low: 0.3, high: 1.1}
  tcu.launch_profiles.launch.aggressive.pressure[2]: {low: 0.8, high: 1.8}
  tcu.launch_profiles.launch.aggressive.pressure[3]: {low: 1.2, high: 2.4}
  tcu.launch_profiles.launch.aggressive.landing_slip_radps: {low: 0.0, high: 40.0}
  tcu.launch_profiles.launch.aggressive.target_engine_speed_radps: {scale: [0.3, 1.0]}
  tcu.launch_profiles.launch.aggressive.kp_nm_per_radps: {low: 0.0, high: 8.0}
  tcu.launch_profiles.launch.aggressive.ki_nm_per_rad: {low: 0.0, high: 80.0}
objectives:
  - launch.peak_jerk_mps3.max
  - launch.vdv_mps175.max
  - launch.clutch_energy_j.max
constraints:
  - {metric: launch.peak_jerk_mps3.max, max: baseline}
  - {metric: launch.vdv_mps175.max, max: baseline}
  - {metric: launch.clutch_energy_j.max, max: baseline}
  - {metric: launch.time_to_lock_s.max, max: baseline}
