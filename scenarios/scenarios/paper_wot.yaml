# Wide-open-throttle performance (paper section 6): launch from standstill and the upshifts 1->2 ... 5->6.
description: WOT from standstill through the gears to 6th (paper section 6)
end_time_s: 60.0
tcu_profile: optimal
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
