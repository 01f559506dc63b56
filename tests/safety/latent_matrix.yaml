# A latent fault (see test_matrix.py): the CL1 pressure sensor stuck at 0 from 1.0 s, in 2nd with CL1
# open; it reads what CL1 has anyway until the 2->3 fills CL1. With the no_fault row to time it against.
baseline: true
maneuvers:
  part_throttle_23: {scenario: ../../scenarios/dct_scenarios/safety/maneuvers/part_throttle_23.yaml, end_time_s: 5.5}
faults:
  clutch1_pressure_sensor_stuck_zero:
    fault: {kind: stuck, row: clutch1_pressure, value: 0.0, when: {time_s: 1.0}}
    expect: {fault_code: CLUTCH1_PRESSURE, detect_within_s: 0.5, limp_home: even,
             reaction: "limp-home on the even half in 2nd"}
