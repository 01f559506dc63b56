# Launch from standstill at wide-open throttle (paper section 6.1, Figs. 6-7) with the aggressive
# launch pressure profile (steep): clutch 1 locks early, with a pronounced jerk (fine in a sport mode).
description: WOT launch from rest, aggressive launch profile (paper Figs. 6-7)
end_time_s: 5.0
tcu_profile: aggressive
tcu_mode: sport
initial:
  speed_kmh: 0.0
  selector: D
  gear: 1            # D at rest: 1st meshed, clutch 1 open
inputs:
  # Brake held for 0.5 s, released, then the throttle opens fully within 0.1 s.
  brake:
    interpolation: previous
    points: [[0.0, 1.0], [0.5, 0.0]]
  throttle:
    interpolation: linear
    points: [[0.0, 0.0], [0.6, 0.0], [0.7, 1.0]]
