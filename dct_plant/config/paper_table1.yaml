# Plant parameters: Kulkarni, Shim, Zhang, "Shift dynamics and control of dual-clutch transmissions",
# Mechanism and Machine Theory 42 (2007) 168-182, Table 1, completed where the paper gives no value.
# SI units throughout (rad, rad/s, N m, kg m^2, Pa, m, s). Each value is tagged:
#   [Table 1]  printed in the paper's Table 1
#   [assumed]  not given by the paper; the reason follows on the same line
# Loading refuses a missing, unknown, mistyped or out-of-range field and names it.

engine:
  # [assumed] The paper's "engine moment of inertia 2.7 kg m^2" is read as the engine-transmission block on
  # its mounts (mount.block_inertia_kgm2, below): with the printed mount stiffness it gives a 12.4 Hz roll
  # mode, the usual powertrain-mount range, while 2.7 kg m^2 on the crank would be ten times any 3.0 L
  # crank + flywheel. The crank + dual-mass flywheel + clutch drum of a 3.0 L V6 is about 0.25 kg m^2.
  crank_inertia_kgm2: 0.25
  # [assumed] Torque map of eq (1)/(10), Te = f(TA, we), as a full-load curve, a closed-throttle drag
  # (friction + pumping) curve and a throttle progression f(TA) between them:
  #   Te = drag(we) + f(TA) * (full_load(we) - drag(we)).
  # Full load: a naturally aspirated 3.0 L V6 of about 200 kW (310 N m at 4500 rpm; 200 kW at the 6800 rpm
  # fuel cut), typical of the period's 3.0 L V6 engines. Drag: friction mean effective pressure rising from
  # about 0.6 to 2.7 bar over the speed range (T = FMEP * Vd / 4 pi).
  # Speeds 0, 500, 750, 1000, 1500 ... 7500 rpm, in rad/s:
  map_speeds_radps: [0.0, 52.36, 78.54, 104.72, 157.08, 209.44, 261.80, 314.16, 366.52, 418.88, 471.24,
                     523.60, 575.96, 628.32, 680.68, 733.04, 785.40]
  full_load_torque_nm: [0.0, 170.0, 200.0, 225.0, 250.0, 268.0, 282.0, 292.0, 300.0, 306.0, 310.0,
                        308.0, 303.0, 297.0, 289.0, 276.0, 260.0]
  drag_torque_nm: [0.0, -14.0, -16.0, -18.0, -21.0, -24.0, -28.0, -32.0, -36.0, -41.0, -46.0,
                   -51.0, -57.0, -63.0, -69.0, -75.0, -81.0]
  # [assumed] Throttle-plate progression: the load fraction rises steeply at small openings (sonic flow
  # through the plate) and flattens near wide open, the usual shape of a cable-throttle NA engine.
  map_throttles: [0.0, 0.05, 0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.8, 1.0]
  throttle_progression: [0.0, 0.12, 0.24, 0.44, 0.60, 0.73, 0.83, 0.90, 0.97, 1.0]
  # [assumed] Idle-speed governor (the engine ECU's, not the TCU's): PI on engine speed to 750 rpm, adding
  # throttle up to 15 %; its gains give a ~0.1 s response on the crank inertia without overshoot.
  idle_speed_radps: 78.54
  idle_gain_per_radps: 0.005
  idle_integral_gain_per_rad: 0.02
  idle_max_throttle: 0.15
  # [assumed] Fuel cut at a 6800 rpm redline, resumed 200 rpm below it.
  fuel_cut_speed_radps: 712.09
  fuel_resume_speed_radps: 691.15
  # [assumed] Below 300 rpm the engine has stalled: no combustion torque until the plant is reset.
  stall_speed_radps: 31.42

mount:
  # [Table 1] "engine moment of inertia", read as the block inertia Im of eq (7) (see engine above).
  block_inertia_kgm2: 2.7
  stiffness_nm_per_rad: 16269.0     # [Table 1] engine mount spring constant Km, eq (8)
  damping_nms_per_rad: 135.0        # [Table 1] engine mount damping constant Cm, eq (8)

input_shaft:
  stiffness_nm_per_rad: 4920.0      # [Table 1] input shaft spring constant K1, eq (11)
  damping_nms_per_rad: 13.6         # [Table 1] input shaft damping constant C1, eq (11)

output_shaft:
  stiffness_nm_per_rad: 16300.0     # [Table 1] output shaft spring constant K2, eq (15)
  # [Table 1] printed as a second "output shaft spring constant 31.1 N m s/rad"; its unit makes it the
  # damping constant C2 of eq (15).
  damping_nms_per_rad: 31.1

# [assumed] Both wet clutches alike. C of eq (3) from the geometry of eq (2): four friction faces,
# Ro = 110 mm, Ri = 85 mm: C = n * pi (Ro^2 - Ri^2) * (2/3)(Ro^3 - Ri^3)/(Ro^2 - Ri^2) = 0.0060 m^3, so
# 1 MPa holds 600 N m at mu = 0.10 -- about twice the engine's peak torque at 1 MPa, 2.9x at the 1.5 MPa
# maximum, the usual clamp margin of a DCT clutch. mu(slip) of a wet paper-based lining rises with slip
# (the condition for stable, judder-free slipping): mu = mu_s + (mu_inf - mu_s)(1 - exp(-|slip|/scale)).
clutch1:
  capacity_constant_m3: 0.0060
  friction_static: 0.10
  friction_at_high_slip: 0.13
  friction_slip_scale_radps: 30.0
  max_pressure_pa: 1500000.0          # [assumed] 15 bar, the usual wet-DCT clutch pressure range
  # [paper] no hydraulic delay ("delays due to hydraulic actuation system are not considered"); a value
  # above zero gives the applied pressure a first-order lag behind the command.
  pressure_time_constant_s: 0.0
clutch2:
  capacity_constant_m3: 0.0060
  friction_static: 0.10
  friction_at_high_slip: 0.13
  friction_slip_scale_radps: 30.0
  max_pressure_pa: 1500000.0
  pressure_time_constant_s: 0.0

synchronizer:
  # [assumed] Cone friction torque at the gear, mu F Rc / sin(alpha) = 0.1 * 1000 N * 0.04 m / 0.13 ~ 30 N m
  # for a double-cone synchronizer; syncs an idle shaft across a gear step in about 0.1 s.
  cone_torque_nm: 30.0
  travel_time_s: 0.08               # [assumed] sleeve from neutral to cone contact (hydraulic fork)
  release_time_s: 0.05              # [assumed] sleeve from engaged back to neutral

gearbox:
  gear_ratios: [3.14, 1.98, 1.37, 1.00, 0.76, 0.60]   # [Table 1] 1st .. 6th
  reverse_ratio: 4.04                                 # [Table 1]; the idler reverses the direction
  final_drive_ratio: 3.07                             # [Table 1]
  input_shaft_inertia_kgm2: 0.004                     # [Table 1] Ii/p, with the clutch drums
  hollow_shaft_inertia_kgm2: 0.001                    # [Table 1] Ih (shaft of 1, 3, 5, clutch CL1)
  solid_shaft_inertia_kgm2: 0.002                     # [Table 1] Is (shaft of 2, 4, 6, R, clutch CL2)
  # [Table 1] odd / even gears; taken as turning with their input shaft (the fixed pinions), so they
  # are added to Ih and Is.
  odd_gears_inertia_kgm2: 0.0023
  even_gears_inertia_kgm2: 0.0009
  intermediate_shaft_inertia_kgm2: 0.008              # [Table 1] I1 and I2, each
  # [Table 1] final drive gears, taken at the final drive pinions (intermediate-shaft speed)
  final_drive_gears_inertia_kgm2: 0.0002
  differential_inertia_kgm2: 0.0047                   # [Table 1] differential gears, at axle speed

vehicle:
  mass_kg: 3000.0                   # [Table 1]
  rolling_radius_m: 0.308           # [Table 1] effective tire rolling radius Rd (tire radius 0.312 m)
  wheel_inertia_kgm2: 4.4           # [assumed] four wheels with tires and brake discs, 1.1 kg m^2 each
  # [assumed] Cd of eq (5) is lumped (N per (m/s)^2): 0.5 * rho * cd * A = 0.5 * 1.2 * 0.36 * 2.55 m^2
  # for a large car of 3000 kg.
  drag_coefficient_n_per_mps2: 0.55
  rolling_coefficient: 0.012        # [assumed] passenger tires on asphalt
  # [assumed] service brake: 10 kN m at the wheels, about 1.1 g on this car (tire-limited)
  brake_torque_max_nm: 10000.0
  gravity_mps2: 9.81

integrator:
  # Fixed step of the exponential integrator (exact for the linear shaft, mount and inertia dynamics,
  # zero-order hold on engine, clutch, synchronizer and road-load torques); see the convergence test.
  step_s: 0.01
  # A step in which a slip reverses (clutch lock-up, synchronizer meshing, wheels coming to rest) is redone
  # in this many sub-steps, so the lock-up instant is found to step_s / lock_refinement.
  lock_refinement: 10
