# 3->2 downshift initiated by a sudden throttle tip-in for passing (paper section 6.3, Fig. 12): cruising
# in 3rd at light throttle, the driver floors the pedal (kickdown).
description: Tip-in (passing) 3->2 downshift from 3rd at 40 km/h (paper Fig. 12)
end_time_s: 6.0
tcu_profile: optimal
tcu_mode: comfort
initial:
  speed_kmh: 40.0
  selector: D
  gear: 3            # 3rd engaged with clutch 1 locked, the engine at the shaft's speed
inputs:
  throttle:
    interpolation: linear
    points: [[0.0, 0.15], [2.0, 0.15], [2.1, 1.0]]
  brake: 0.0
