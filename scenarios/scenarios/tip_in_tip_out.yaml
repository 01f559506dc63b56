# Tip-in / tip-out: a part-throttle drive away, then the pedal pressed quickly (tip-in), released
# (tip-out, power-off) and pressed again -- load reversals through the driveline and the shifts they
# provoke. The pedal trace comes from the CSV table beside this file.
description: Part-throttle drive with a tip-in, a tip-out and a second tip-in (pedals from a CSV table)
end_time_s: 20.0
tcu_profile: optimal
tcu_mode: comfort
table: tip_in_tip_out.csv
initial:
  speed_kmh: 0.0
  selector: D
  gear: 1            # D at rest: 1st meshed, clutch 1 open
inputs:
  throttle:
    interpolation: linear
    column: throttle
  brake:
    interpolation: linear
    column: brake
