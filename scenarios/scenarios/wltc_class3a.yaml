# Drive cycle wltc_class3a: 23.1936 km in 1800 s, top 131.3 km/h; the driver model follows
# the speed trace of cycle_wltc_class3a.csv (source: fastsim==2.1.5 fastsim/resources/cycles/wltc_3a.csv).
description: drive cycle wltc_class3a followed by the driver model
end_time_s: 1800
tcu_profile: optimal
initial:
  speed_kmh: 0.0
  selector: D
  gear: 1
drive_cycle: {table: cycle_wltc_class3a.csv, column: speed_kmh}
