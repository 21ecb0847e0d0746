# A 300 km route that no default of hlevo was tuned on: shorter acceleration zones with lower
# bounds than the paper's, a 900 km/h tube speed, a timetable's trip time as the limit.
# A made-up check case, not from the paper: each number is a design choice stated here.
name: 300 km check route
length_km: 300
dx_m: 100.0
v_max_km_h: 900.0               # a slower tube than the paper's 1200 km/h
t_max_min: 30.0                 # 10 km/min from rest to rest
time_limit: trip                # the timetable's trip time T, not the paper's T_avg
tube_air_density_kg_m3: 0.0594  # 50 mbar at 20 degC, as the paper's routes
gravity_m_s2: 9.81
zones:
  - {name: M1, end_km: 3, a_min_g: 0.03, a_max_g: 0.5}    # a gentler start than the paper's 0.9 g
  - {name: M2, end_km: 30, a_min_g: 0.03, a_max_g: 0.3}
  - {name: M3, end_km: 285, a_min_g: 0.0, a_max_g: 0.002}
  - {name: M4, end_km: 300, braking: true}               # braking, last 15 km
