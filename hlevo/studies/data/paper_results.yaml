# The results that Tudor & Paolone, "Optimal Design of the Propulsion System of a Hyperloop
# Capsule", report, by route length [km]: the "paper" column of `hlevo reproduce`
# (hlevo/reproduce.py loads and checks this file; its ROWS say what each key is).
# A value is a number or a range [low, high]; null: the paper speaks of the quantity but gives
# no number; a quantity the paper does not report for a route is left out.
# After each value: its unit, then its source in the paper: section III (its results) unless
# a finer place is named (III-D: the designs per route; III-E: the dominance metrics O1, O2;
# III-F: the sensitivity study), the abstract, or Algorithm 1 (the weighted-sum method).
# "w" is the weight of the paper's weighted sum min Ns Np - w ||a||_2; "the corner" is the
# far end of its sensitivity study (k1 + k2 x 2, m0 x 1.25).

# Algorithm 1's grid: one gradient solve per weight and start, 9 x 11 x 11 = 1,089 solves.
algorithm_1:
  weights: 9                          # Algorithm 1: w = 10^0 .. 10^8
  a_init: 11                          # Algorithm 1: initial accelerations 0 .. 1 step 0.1
  nsnp_init: 11                       # Algorithm 1: initial packs Ns Np 0 .. 10000 step 1000

routes:
  226:                                # Geneva-Zurich
    largest_pack: 16468               # cells; the largest pack (w = 1e7-1e8): III
    peak_power_largest: 6.25          # MW; that design's peak traction power: III-D
    peak_accel_strong_w: [0.30, 0.32] # g; the largest peak acceleration for w > 1e3: III
    peak_speed: [771, 1104]           # km/h; peak speed over the designs: III
    t_avg: [13, 19]                   # min; average travel time over the designs: III
    bess_mass: [0.9, 2.0]             # t; battery mass over the designs: III
    bess_mass_weak_w: 1.0             # t; the largest battery mass for w <= 100: III
    energy: [10, 50]                  # Wh/(pax km); over all routes: the abstract
    energy_w100: 22.0                 # Wh/(pax km); energy at w = 100: III
    O1_w100: 0.101                    # MW/min; O1 (III-E) at w = 100: III
    O2_w100: 1.14                     # Wh/(km pax min); O2 (III-E) at w = 100: III
    w_min_O1: 100                     # the w of the smallest O1: III
    w_min_O2: 100                     # the w of the smallest O2: III
    cells_w100: null                  # cells; the pack at w = 100: III gives no number
    peak_speed_w100: 771              # km/h; peak speed at w = 100: III
    current_ratio_w100: 0.5           # peak cell current / I_max at w = 100: III, "almost half"
    sens_t_avg: -1.0                  # min; change of T_avg at the corner, w = 100: III-F
    sens_cells: 10.0                  # %; change of the pack at the corner, w = 100: III-F
    seconds_per_solve: [35, 37]       # s; one solve of Algorithm 1: III
  500:                                # 500 km route
    largest_pack: 21122               # cells; the largest pack (w = 1e7-1e8): III
    peak_power_largest: 5.5           # MW; that design's peak power: III-D, top of "2 to 5.5 MW"
    peak_accel_strong_w: [0.30, 0.32] # g; the largest peak acceleration for w > 1e3: III
    peak_power: [2.0, 5.5]            # MW; over the designs: III-D, "in the range of 2 to 5.5 MW"
    peak_speed: [757, 1000]           # km/h; peak speed over the designs: III
    t_avg: [31, 40]                   # min; average travel time over the designs: III
    bess_mass: [1.4, 2.7]             # t; battery mass over the designs: III
    bess_mass_weak_w: 1.5             # t; the largest battery mass for w <= 100: III
    energy: [10, 50]                  # Wh/(pax km); over all routes: the abstract
    energy_w100: 15.2                 # Wh/(pax km); energy at w = 100: III
    O1_w100: 0.047                    # MW/min; O1 (III-E) at w = 100: III
    O2_w100: 0.371                    # Wh/(km pax min); O2 (III-E) at w = 100: III
    w_min_O1: 100                     # the w of the smallest O1: III
    w_min_O2: 100                     # the w of the smallest O2: III
    seconds_per_solve: [35, 37]       # s; one solve of Algorithm 1: III
  1000:                               # 1000 km route
    largest_pack: 31862               # cells; the largest pack (w = 1e7-1e8): III
    peak_power_largest: 5.5           # MW; that design's peak power: III-D, top of "2 to 5.5 MW"
    peak_accel_strong_w: [0.30, 0.32] # g; the largest peak acceleration for w > 1e3: III
    peak_power: [2.0, 5.5]            # MW; over the designs: III-D, "in the range of 2 to 5.5 MW"
    peak_speed: [740, 946]            # km/h; peak speed over the designs: III
    t_avg: [65, 83]                   # min; average travel time over the designs: III
    bess_mass: [2.3, 4.0]             # t; battery mass over the designs: III
    bess_mass_weak_w: 2.5             # t; the largest battery mass for w <= 100: III
    energy: [10, 50]                  # Wh/(pax km); over all routes: the abstract
    energy_w100: 12.3                 # Wh/(pax km); energy at w = 100: III
    O1_w100: 0.025                    # MW/min; O1 (III-E) at w = 100: III
    O2_w100: 0.149                    # Wh/(km pax min); O2 (III-E) at w = 100: III
    w_min_O1: 100                     # the w of the smallest O1: III
    w_min_O2: 100                     # the w of the smallest O2: III
    seconds_per_solve: [35, 37]       # s; one solve of Algorithm 1: III
