# Drive cycle artemis_rural: 17.2725 km in 1077 s, top 111.5 km/h; the driver model follows
# the speed trace of cycle_artemis_rural.csv (source: carculator-utils==1.3.5 carculator_utils/data/driving_cycles/car.csv column "CADC Road" (trimmed trailing zero padding)).
description: drive cycle artemis_rural followed by the driver model
end_time_s: 1077
tcu_profile: optimal
initial:
  speed_kmh: 0.0
  selector: D
  gear: 1
drive_cycle: {table: cycle_artemis_rural.csv, column: speed_kmh}
