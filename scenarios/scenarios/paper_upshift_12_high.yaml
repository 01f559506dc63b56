# Wide-open-throttle launch and the 1->2 upshift near 20 mph (paper section 6.2, Figs. 8-11) with the
# 'high' pair of clutch pressure profiles, higher-than-optimal pressure: a clear torque overshoot.
description: WOT 1->2 upshift near 20 mph, high pressure profiles (paper Figs. 10-11)
end_time_s: 7.0
tcu_profile: high
tcu_mode: comfort
initial:
  speed_kmh: 0.0
  selector: D
  gear: 1            # D at rest: 1st meshed, clutch 1 open
inputs:
  brake:
    interpolation: previous
    points: [[0.0, 1.0], [0.5, 0.0]]
  throttle:
    interpolation: linear
    points: [[0.0, 0.0], [0.6, 0.0], [0.7, 1.0]]
