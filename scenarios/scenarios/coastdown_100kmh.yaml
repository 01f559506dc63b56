# Coast-down in neutral from 100 km/h on the flat: road load alone (aero drag and rolling resistance),
# clutches open. The plant's physics tests check the same manoeuvre against the closed form.
description: Coast-down in neutral from 100 km/h, clutches open
end_time_s: 60.0
tcu_profile: optimal
tcu_mode: comfort
initial:
  speed_kmh: 100.0
  selector: N
  gear: 0
inputs:
  throttle: 0.0
  brake: 0.0
