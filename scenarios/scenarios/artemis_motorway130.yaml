# Drive cycle artemis_motorway130: 28.7358 km in 1063 s, top 131.8 km/h; the driver model follows
# the speed trace of cycle_artemis_motorway130.csv (source: carculator-utils==1.3.5 carculator_utils/data/driving_cycles/car.csv column "CADC Motorway 130" (trimmed trailing zero padding)).
description: drive cycle artemis_motorway130 followed by the driver model
end_time_s: 1063
tcu_profile: optimal
initial:
  speed_kmh: 0.0
  selector: D
  gear: 1
drive_cycle: {table: cycle_artemis_motorway130.csv, column: speed_kmh}
