# Drive cycle artemis_urban: 4.8698 km in 988 s, top 57.7 km/h; the driver model follows
# the speed trace of cycle_artemis_urban.csv (source: carculator-utils==1.3.5 carculator_utils/data/driving_cycles/car.csv column "CADC Urban" (trimmed trailing zero padding)).
description: drive cycle artemis_urban followed by the driver model
end_time_s: 988
tcu_profile: optimal
initial:
  speed_kmh: 0.0
  selector: D
  gear: 1
drive_cycle: {table: cycle_artemis_urban.csv, column: speed_kmh}
