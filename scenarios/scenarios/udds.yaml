# Drive cycle udds: 11.9904 km in 1369 s, top 91.25 km/h; the driver model follows
# the speed trace of cycle_udds.csv (source: fastsim==2.1.5 fastsim/resources/cycles/udds.csv).
description: drive cycle udds followed by the driver model
end_time_s: 1369
tcu_profile: optimal
initial:
  speed_kmh: 0.0
  selector: D
  gear: 1
drive_cycle: {table: cycle_udds.csv, column: speed_kmh}
