# Braking to a stop from 60 km/h in 4th: throttle released, a steady brake application until the car
# stands, brake held. The TCU downshifts on the way down and must not stall the engine.
description: Brake from 60 km/h in 4th to a standstill and hold
end_time_s: 12.0
tcu_profile: optimal
tcu_mode: comfort
initial:
  speed_kmh: 60.0
  selector: D
  gear: 4            # 4th engaged with clutch 2 locked
inputs:
  throttle: 0.0
  brake:
    interpolation: linear
    points: [[0.0, 0.0], [1.0, 0.0], [1.5, 0.4]]
