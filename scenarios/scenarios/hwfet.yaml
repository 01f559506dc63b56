# Drive cycle hwfet: 16.5068 km in 765 s, top 96.4 km/h; the driver model follows
# the speed trace of cycle_hwfet.csv (source: fastsim==2.1.5 fastsim/resources/cycles/hwfet.csv).
description: drive cycle hwfet followed by the driver model
end_time_s: 765
tcu_profile: optimal
initial:
  speed_kmh: 0.0
  selector: D
  gear: 1
drive_cycle: {table: cycle_hwfet.csv, column: speed_kmh}
