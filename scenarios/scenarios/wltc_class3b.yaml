# Drive cycle wltc_class3b: 23.2663 km in 1800 s, top 131.3 km/h; the driver model follows
# the speed trace of cycle_wltc_class3b.csv (source: fastsim==2.1.5 fastsim/resources/cycles/wltc_3b.csv).
description: drive cycle wltc_class3b followed by the driver model
end_time_s: 1800
tcu_profile: optimal
initial:
  speed_kmh: 0.0
  selector: D
  gear: 1
drive_cycle: {table: cycle_wltc_class3b.csv, column: speed_kmh}
