# What-if: Geneva-Zurich with the paper's reported 0.32 g as the acceleration bound of M1 and
# M2 (see the route file). Everything else as experiments/geneva_zurich.yaml.
name: geneva_zurich_capped
route: ../problems/routes/geneva_zurich_226km_capped.yaml
capsule: ../problems/capsules/paper_capsule.yaml
cell: ../problems/cells/kokam_slpb11543140h5.yaml
propulsion: ../problems/propulsion/paper_lim_vsi.yaml
pack:
  v_pack_target_V: 1500.0
  n_parallel_min: 1
  n_parallel_max: 120
search:
  population_size: 300
  generations: 400
  seed: 1
  profile: arcs               # current-limited arcs per zone (docs/methods.md)
  arcs: {M1: 1, M2: 1, M3: 1}
  knots: {M1: 4, M2: 4, M3: 2}  # of the spline family: profile: spline, hlevo baseline --profile spline
  objectives: [n_cells, -accel_norm]
output: runs/{name}
