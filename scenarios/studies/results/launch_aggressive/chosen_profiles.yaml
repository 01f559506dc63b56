# The profiles of study trial 168 (scenarios/studies/launch_aggressive.yaml), named 'optimized': paste each under its file.
launch_profiles.yaml:
  launch:
    optimized:
      counter:
      - 0.0
      - 11.0028011522
      - 27.5070028805
      - 44.0112046087
      pressure:
      - 0.468122122843963
      - 0.7929896765769584
      - 1.3083015344269753
      - 2.0165340561790255
      landing_slip_radps: 2.859510113066676
      target_throttle:
      - 0.0
      - 0.25
      - 0.5
      - 1.0
      target_engine_speed_radps:
      - 99.5473779598
      - 144.7961861233
      - 199.0947559196
      - 271.4928489812
      kp_nm_per_radps: 5.212904551969179
      ki_nm_per_rad: 8.625543368720251
