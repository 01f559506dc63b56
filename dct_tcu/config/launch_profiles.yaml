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
  gentle:
    counter:  [0,    30,   80,   200,  300]
    pressure: [0.20, 0.50, 1.00, 1.00, 1.20]
    landing_slip_radps: 40.0
    target_throttle:           [0.0,  0.25,  0.5,   1.0]
    target_engine_speed_radps: [95.0, 125.0, 170.0, 230.0]
    kp_nm_per_radps: 5.0
    ki_nm_per_rad: 50.0
