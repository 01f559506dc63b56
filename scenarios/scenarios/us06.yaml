# Drive cycle us06: 12.8876 km in 600 s, top 129.23 km/h; the driver model follows
# the speed trace of cycle_us06.csv (source: fastsim==2.1.5 fastsim/resources/cycles/us06.csv).
description: drive cycle us06 followed by the driver model
end_time_s: 600
tcu_profile: optimal
initial:
  speed_kmh: 0.0
  selector: D
  gear: 1
drive_cycle: {table: cycle_us06.csv, column: speed_kmh}
