# Drive cycle ftp75_nosoak: 17.7697 km in 1874 s, top 91.25 km/h; the driver model follows
# the speed trace of cycle_ftp75_nosoak.csv (source: built from udds: UDDS(0..1369 s) + UDDS(1..505 s); 600 s hot soak omitted).
description: drive cycle ftp75_nosoak followed by the driver model
end_time_s: 1874
tcu_profile: optimal
initial:
  speed_kmh: 0.0
  selector: D
  gear: 1
drive_cycle: {table: cycle_ftp75_nosoak.csv, column: speed_kmh}
