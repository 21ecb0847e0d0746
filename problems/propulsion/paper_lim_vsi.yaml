# Linear induction motor + voltage source inverter of Tudor & Paolone, paper (22).
name: LIM + VSI (paper)
k_motor_kg_per_kW: 0.091     # paper (22): k1, LIM of the authors' prototype
k_inverter_kg_per_kW: 0.075  # paper (22): k2, automotive-grade VSI
efficiency: 0.95             # paper III-B: joint LIM + VSI efficiency, ref. [2]
