# The 25-passenger capsule of Tudor & Paolone, section III-B.
name: paper capsule (25 pax)
passengers: 25                  # paper III-B
mass_per_passenger_kg: 80.0     # paper III-B: 25 x 80 kg = 2000 kg payload
mechanics_mass_kg: 6000.0       # paper III-B: m0 = 8000 kg with the payload
frontal_area_m2: 6.0            # paper III-B, ref. [39]
drag_coefficient: 0.1           # paper III-B, ref. [40]
charging_efficiency: 0.894      # paper III-D: BESS charging efficiency, refs. [42]-[44]
