# A larger capsule that no default of hlevo was tuned on: 40 passengers, heavier mechanics,
# more frontal area and drag. A made-up check case, not from the paper: each number is a
# design choice stated here.
name: 40-passenger check capsule
passengers: 40
mass_per_passenger_kg: 80.0     # as the paper's capsule
mechanics_mass_kg: 9000.0       # 12,200 kg with the payload, against the paper's 8,000 kg
frontal_area_m2: 7.5            # against the paper's 6.0
drag_coefficient: 0.12          # against the paper's 0.1
charging_efficiency: 0.894      # as the paper's capsule
