# Hill start: at rest on an 8 % uphill grade with the brake held, the driver releases the brake and
# opens the throttle; the car must not roll back more than the launch allows.
description: Start on an 8 % uphill grade, brake released at 1 s, half throttle
end_time_s: 8.0
tcu_profile: optimal
tcu_mode: comfort
initial:
  speed_kmh: 0.0
  selector: D
  gear: 1            # D at rest: 1st meshed, clutch 1 open
inputs:
  brake:
    interpolation: linear
    points: [[0.0, 1.0], [1.0, 1.0], [1.2, 0.0]]
  throttle:
    interpolation: linear
    points: [[0.0, 0.0], [1.0, 0.0], [1.3, 0.5]]
grade:
  unit: percent
  value: 8.0
