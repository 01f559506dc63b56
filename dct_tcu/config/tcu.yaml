# TCU calibration: the main file. Kulkarni, Shim, Zhang (2007), §5: shift schedule (Fig. 4), decision logic
# (Fig. 3), clutch pressure profiles (Figs. 7, 10), and what real TCU firmware adds (phase timeouts, torque
# cut, guards, plausibility, limp-home). SI units throughout (rad/s, N m, Pa, m/s, s, degC).
# Loading refuses a missing, unknown, mistyped or out-of-range field and names it with its value.

vehicle:
  # End-of-line data of the transmission and car (the paper's Table 1); the TCU uses them to compute
  # expected shaft and engine speeds, never to simulate.
  gear_ratios: [3.14, 1.98, 1.37, 1.00, 0.76, 0.60]
  reverse_ratio: 4.04
  final_drive_ratio: 3.07
  rolling_radius_m: 0.308
  # Crank + flywheel (0.25) plus input shaft (0.004): what a slipping clutch accelerates on the engine side.
  engine_inertia_kgm2: 0.254
  idle_speed_radps: 78.54           # 750 rpm, the engine ECU's idle target

clutch_model:
  # T = C mu(slip) P, as the plant's wet clutches (4 faces, Ro 110 mm, Ri 85 mm): C = 0.006 m^3,
  # mu from 0.10 (static) to 0.13 at high slip. A real TCU learns this (kiss point / friction adaptation).
  capacity_constant_m3: 0.0060
  friction_static: 0.10
  friction_at_high_slip: 0.13
  friction_slip_scale_radps: 30.0
  max_pressure_pa: 1500000.0
  # Locked clutch: (1.3 |T_engine| + 250 N m) / (C mu_s): holds a full-throttle tip-in without slipping.
  hold_margin: 1.3
  hold_offset_nm: 250.0
  # Critical pressures are computed from at least this torque (so power-off shifts still get a ramp).
  torque_floor_nm: 30.0

shift:
  counter_period_s: 0.01            # one count of the ramp counter (the paper's counter)
  power_on_torque_nm: 15.0          # engine torque above which a shift is a power-on shift
  lock_slip_radps: 4.0              # |slip| counted as locked ...
  lock_count: 3                     # ... for this many samples in a row (or the slip crossed zero)
  sync_slip_radps: 10.0             # speed-first downshift: on-coming slip at which the speed phase ends
  speed_first_offset_radps: 8.0     # speed-first: the engine is raised this far above the new gear's speed
  flare_limit_radps: 80.0           # engine above the off-going shaft beyond this counts as a flare
  complete_ramp_s: 0.10             # on-coming to hold pressure and torque reduction out after lock-up
  abort_ramp_s: 0.05                # abort: on-coming out, off-going back to hold
  point_of_no_return: 0.5           # fraction of the torque phase after which an upshift is not reverted
  pressure_follow_ratio: 0.8        # measured / commanded pressure that confirms a phase's pressure
  ratio_check_tolerance: 0.10       # after the shift: engine ~ shaft ~ gear x output within 10 %
  mesh_settle_s: 0.05               # a gear that meshes during the shift: wait this long before the fill
  preselect_timeout_s: 0.6          # sleeve travel 0.08 s + synchronizing ~0.1 s, with margin
  fill_timeout_s: 0.25
  torque_timeout_s: 0.5
  inertia_timeout_s: 1.0
  complete_timeout_s: 0.4
  abort_timeout_s: 0.6

selection:
  preselect_persistence_s: 0.3      # the idle shaft changes its pre-selected gear only after this
  kickdown_throttle: 0.85           # a throttle step to at least this ...
  kickdown_rate_per_s: 3.0          # ... at this rate (full travel in 1/3 s) latches a kickdown
  kickdown_release_throttle: 0.6
  kickdown_engine_speed_radps: 560.0  # kickdown target gear keeps the engine below ~5350 rpm
  brake_threshold: 0.1              # brake pedal at which the brake downshift (Fig. 12) is armed
  brake_downshift_engine_speed_radps: 300.0   # ... if the lower gear keeps the engine below ~2900 rpm
  brake_min_time_in_gear_s: 0.5
  lift_off_throttle: 0.03           # throttle at or below this counts as released
  downshift_overrev_radps: 650.0    # no downshift into a gear above ~6200 rpm
  upshift_lug_radps: 105.0          # no upshift into a gear below ~1000 rpm
  overrev_upshift_radps: 690.0      # forced upshift at ~6600 rpm (the fuel cut is at 6800 rpm)
  forced_downshift_radps: 90.0      # forced downshift below ~860 rpm in the present gear (no stall)
  reverse_max_speed_mps: 1.0        # R <-> D only below this speed
  standstill_speed_mps: 0.5

launch:
  launch_throttle: 0.03             # throttle above this starts a launch
  hold_brake: 0.05                  # brake above this at standstill: hold (no creep)
  hold_speed_mps: 0.3
  hold_pressure_pa: 10000.0         # kiss pressure while held (6 N m): no creep fighting the brake
  creep_torque_nm: 30.0             # creep clutch torque at standstill ...
  creep_speed_mps: 2.0              # ... tapering to zero at this speed ...
  creep_taper_mps: 1.0              # ... over this speed band
  creep_ramp_nm_per_s: 100.0        # creep torque build-up at brake release
  creep_release_nm_per_s: 200.0     # creep torque decay when the brake is pressed
  disengage_engine_speed_radps: 90.0    # in the launch gear, below this shaft speed with the throttle
                                        # released the clutch goes back to creep/hold (slips)
  reengage_engine_speed_radps: 110.0    # a creeping clutch may lock up only above this shaft speed
  stall_guard_radps: 70.0           # below this engine speed the launch takes torque off the clutch ...
  stall_gain_nm_per_radps: 20.0     # ... this much per rad/s
  rolling_engage_rate_pa_per_s: 1500000.0   # rolling engagement (shaft faster than engine) ramp
  rolling_engage_max_pa: 600000.0
  lock_slip_radps: 4.0
  lock_count: 3
  lock_ramp_s: 0.15                 # after lock-up, to hold pressure over this
  timeout_s: 8.0                    # a launch still slipping after this presses the clutch shut

protection:
  overrev_radps: 700.0              # above this during a shift the torque reduction request is maximal
  stall_open_radps: 60.0            # a locked clutch below this engine speed is handed to the launch control
  plausibility_tolerance: 0.10      # speeds against the engaged ratio: +- 10 %
  plausibility_min_speed_radps: 30.0    # below this expected speed the check is not made
  output_plausibility_band_radps: 3.0   # output vs wheel speed (axle frame): allowed apart by this + the tolerance
                                        # (the output shaft winds up and rings in launches and shifts)
  plausibility_time_s: 0.2          # debounce of the plausibility checks
  stale_timeout_s: 0.1              # a sample gap (or pedal age) beyond this is stale (10 control periods)
  recovery_time_s: 0.5              # good inputs for this long clear INPUT_* faults
  pressure_tolerance_pa: 150000.0   # pressure sensor vs command ...
  pressure_fault_time_s: 0.3        # ... for this long: CLUTCHx_PRESSURE
  sync_failures_for_fault: 2        # pre-select timeouts in a row on one shaft: xxx_SYNCHRONIZER
  limp_odd_gear: 3                  # limp-home on the odd half (CL1): 3rd
  limp_even_gear: 2                 # limp-home on the even half (CL2): 2nd

thermal:
  # Lumped clutch pack: steel plates, drum and the oil between them, ~3.3 kg steel-equivalent.
  heat_capacity_j_per_k: 1500.0
  cooling_w_per_k: 60.0             # oil cooling flow: 25 s time constant
  oil_temperature_c: 90.0
  derate_temperature_c: 220.0       # engine torque limited while this clutch slips
  open_temperature_c: 280.0         # the clutch is opened (CLUTCHx_OVERTEMP)
  recover_temperature_c: 180.0
  derate_engine_torque_nm: 80.0

modes:
  comfort:
    schedule_file: schedule_comfort.yaml
  sport:
    schedule_file: schedule_sport.yaml

defaults:
  mode: comfort                     # comfort, sport or manual
  upshift_profile: optimal          # shift_profiles.yaml upshift: optimal, high, low
  downshift_power_on_profile: optimal
  downshift_power_off_profile: optimal
  launch_profile: optimal           # launch_profiles.yaml: aggressive, optimal, optimized, gentle
  shift_profiles_file: shift_profiles.yaml
  launch_profiles_file: launch_profiles.yaml
