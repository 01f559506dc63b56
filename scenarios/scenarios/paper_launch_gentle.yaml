# Launch from standstill at wide-open throttle (paper section 6.1, Figs. 6-7) with the gentle
# launch pressure profile (shallow): clutch 1 takes much longer to lock.
description: WOT launch from rest, gentle launch profile (paper Figs. 6-7)
end_time_s: 5.0
tcu_profile: gentle
tcu_mode: comfort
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
