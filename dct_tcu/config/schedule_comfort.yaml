# Comfort shift schedule (paper Fig. 4): threshold vehicle speeds in m/s (mph in the comments) of the five
# upshift and five downshift curves at each throttle breakpoint. Between breakpoints the TCU interpolates
# linearly in throttle; the thresholds are re-evaluated from the current throttle at every step.
# At wide-open throttle the 1-2 upshift is at 8.9 m/s = 20 mph, the paper's one published point; the other
# WOT points keep the engine at 3000-3400 rpm before each upshift, so the curves span the paper's
# 0-110 mph axis. At closed throttle the upshifts land at ~1250 rpm and the downshifts keep the engine
# above ~860 rpm, so a coast-down steps down to 1st by standstill.
throttle:      [0.0,  0.10, 0.25, 0.50, 0.75, 1.00]
upshift:
  "1-2":       [6.5,  6.8,  7.3,  8.0,  8.5,  8.9]     # 14.5 ... 19.9 mph
  "2-3":       [9.5,  10.2, 11.5, 13.5, 15.2, 16.5]    # 21 ... 37 mph
  "3-4":       [13.0, 14.0, 16.0, 19.5, 22.5, 24.6]    # 29 ... 55 mph
  "4-5":       [17.5, 19.0, 21.5, 26.0, 30.0, 33.5]    # 39 ... 75 mph
  "5-6":       [22.0, 24.0, 27.5, 33.0, 38.0, 42.5]    # 49 ... 95 mph
downshift:
  "2-1":       [5.0,  5.0,  5.2,  5.6,  6.0,  6.5]
  "3-2":       [7.5,  7.8,  8.5,  9.8,  11.0, 12.0]
  "4-3":       [10.0, 10.5, 11.5, 13.5, 16.0, 18.0]
  "5-4":       [13.5, 14.0, 15.5, 18.5, 22.0, 25.0]
  "6-5":       [17.0, 18.0, 20.0, 24.0, 28.5, 32.0]
# Every downshift curve lies at least this far below its upshift curve (checked at load).
min_hysteresis_mps: 1.0
# Anti-hunting: no scheduled shift within this time of the last one (guards, kickdown and brake
# downshifts excepted).
min_time_in_gear_s: 1.5
