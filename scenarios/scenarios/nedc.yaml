# Drive cycle nedc: 11.0132 km in 1179 s, top 120.0 km/h; the driver model follows
# the speed trace of cycle_nedc.csv (source: wltp==0.1.2a0 wltp/cycles/nedc.py cycle_data()["cycle"]).
description: drive cycle nedc followed by the driver model
end_time_s: 1179
tcu_profile: optimal
initial:
  speed_kmh: 0.0
  selector: D
  gear: 1
drive_cycle: {table: cycle_nedc.csv, column: speed_kmh}
