# Geneva-Zurich sized for a timetable: geneva_zurich_service.yaml's capsule, cell and
# margins, flown 12 times a day with 30-minute turnarounds at a 1,000 kW charger, for ten
# years of the cell's own ageing model (docs/model.md, The day and Life). Every other
# number is geneva_zurich_service.yaml's.
name: geneva_zurich_timetable
route: ../problems/routes/geneva_zurich_226km.yaml
capsule: ../problems/capsules/paper_capsule.yaml
cell: ../problems/cells/kokam_slpb11543140h5.yaml
propulsion: ../problems/propulsion/paper_lim_vsi.yaml
pack:
  v_pack_target_V: 1500.0   # paper II-B: pack OCV at SoC_max, IEC 60850 -> Ns = 358
  n_parallel_min: 1
  n_parallel_max: 400
thermal:
  t_start_C: 25.0           # design choice: conditioned at the station to the middle of the
                            # 15-35 degC in which the paper's R was measured
  t_coolant_C: 25.0         # (used only with a finite r_th_K_W)
  r_th_K_W: null            # adiabatic: no cooling during the trip, the conservative case
  r_th_station_K_W: 1.0     # design choice, not sourced: cooling per cell at the station
                            # (turnarounds and night), of the order of a pouch cell on a cold plate
timetable:
  trips_per_day: 12
  turnaround_min: 30.0
  charger_power_kW: 1000.0  # for one capsule
  charger_efficiency: 0.894 # paper III-D: BESS charging efficiency, refs. [42]-[44] (as the capsule file)
  station_dt_s: 5.0
  first_departure_h: 6.0
life:
  years: 10.0               # the cell file's ageing_model (a proxy: see the cell file)
margins:
  i_max_fraction: 0.9       # design choice: 10 % below the cell's current rating
  soc_reserve_percent: 5.0  # design choice: 5 % SoC in hand at the end of the cruise
search:
  population_size: 300
  generations: 400
  seed: 1
  profile: arcs
  arcs: {M1: 2, M2: 2, M3: 1}  # two arcs in the propelled zones: the aged cell's limits reward a profile one arc cannot fly (docs/results.md)
  knots: {M1: 4, M2: 4, M3: 2}
  objectives: [n_cells, -accel_norm]
output: runs/{name}
