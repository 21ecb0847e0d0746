# Sensitivity of the chosen design to the propulsion's mass per power (k1 + k2) and to the
# passive mass m0, on Geneva-Zurich: the paper's section III-F (Fig. 16-17), which varies
# k1 + k2 from 1x to 2x and m0 from 1x to 1.25x around its w = 100 design.
name: sensitivity
base: geneva_zurich.yaml
factors:
  k1+k2:
    keys: [propulsion.k_motor_kg_per_kW, propulsion.k_inverter_kg_per_kW]
    values: [1.0, 1.25, 1.5, 1.75, 2.0]
  m0:
    keys: [capsule.mass_per_passenger_kg, capsule.mechanics_mass_kg]
    values: [1.0, 1.0625, 1.125, 1.1875, 1.25]
pick: O1          # the paper's dominance metric O1 chooses the design at each grid point
# search: the base experiment's (population 300, 400 generations)
output: runs/{name}
