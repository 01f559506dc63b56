# Launch profiles (paper §6.1, Figs. 6-7). pressure: the normalised launch pressure over the ramp counter
# (counts of 10 ms from the throttle press), as the clutch torque in multiples of the engine torque.
# Below 1 the engine runs up to its target speed (target_engine_speed_radps over target_throttle), where
# the PI feedback (kp, ki; acting only above the target) holds it; above 1 the clutch pulls the engine down
# onto the shaft speed and locks; inside landing_slip_radps of lock-up the excess fades with the
# slip (0: a hard lock-up). aggressive: early lock, pronounced jerk (sport); gentle: late lock.
launch:
  aggressive:
    counter:  [0,    10,   25,   40]
    pressure: [0.30, 0.60, 1.30, 1.80]
    landing_slip_radps: 0.0
    target_throttle:           [0.0,   0.25,  0.5,   1.0]
    target_engine_speed_radps: [110.0, 160.0, 220.0, 300.0]
    kp_nm_per_radps: 5.0
    ki_nm_per_rad: 50.0
  optimal:
    counter:  [0,    20,   50,   90,   130]
    pressure: [0.20, 0.50, 1.00, 1.00, 1.30]
    landing_slip_radps: 40.0
    target_throttle:           [0.0,   0.25,  0.5,   1.0]
    target_engine_speed_radps: [100.0, 140.0, 190.0, 260.0]
    kp_nm_per_radps: 5.0
    ki_nm_per_rad: 50.0
  # Found by dct-sim optimize, not by hand (scenarios/studies/launch_aggressive.yaml, TPE seed 2007, trial 168
  # of 200; values rounded to 3 decimals): on the paper's WOT launch against 'aggressive', peak jerk -11 %,
  # VDV -10 %, clutch energy -12 %, lock-up 0.01 s earlier (docs/campaigns.md). A firmer start (0.47 of the
  # engine torque) and a harder final pull (2.0) over a ramp 1.1 times as long, a short landing, the engine
  # speed target down to 0.9 of the hand-tuned one and a much weaker integral.
  optimized:
    counter:  [0.0, 11.003, 27.507, 44.011]
    pressure: [0.468, 0.793, 1.308, 2.017]
    landing_slip_radps: 2.86
    target_throttle:           [0.0,    0.25,    0.5,     1.0]
    target_engine_speed_radps: [99.547, 144.796, 199.095, 271.493]
    kp_nm_per_radps: 5.213
    ki_nm_per_rad: 8.626
  gentle:
    counter:  [0,    30,   80,   200,  300]
    pressure: [0.20, 0.50, 1.00, 1.00, 1.20]
    landing_slip_radps: 40.0
    target_throttle:           [0.0,  0.25,  0.5,   1.0]
    target_engine_speed_radps: [95.0, 125.0, 170.0, 230.0]
    kp_nm_per_radps: 5.0
    ki_nm_per_rad: 50.0
