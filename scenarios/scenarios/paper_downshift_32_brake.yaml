# 3->2 downshift initiated by the brake (paper section 6.3, Fig. 12): cruising in 3rd at light throttle,
# the driver lifts off and brakes; the gear selector sees the brake signal and downshifts.
description: Brake-initiated 3->2 downshift from 3rd at 45 km/h (paper Fig. 12)
end_time_s: 6.0
tcu_profile: optimal
tcu_mode: comfort
initial:
  speed_kmh: 45.0
  selector: D
  gear: 3            # 3rd engaged with clutch 1 locked, the engine at the shaft's speed
inputs:
  throttle:
    interpolation: linear
    points: [[0.0, 0.15], [2.0, 0.15], [2.2, 0.0]]
  brake:
    interpolation: linear
    points: [[0.0, 0.0], [2.3, 0.0], [2.5, 0.4]]
