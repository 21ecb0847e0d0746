# Geneva-Zurich (226 km) with the LG INR21700 M50T, the catalogue's cell with a DFN parameter
# set of its own (PyBaMM's ORegan2022): flown as a Thevenin cell (its file's rc block, R0 and
# an RC pair fitted to that DFN on pulse tests, benchmarks/fit_rc.py), with the cut-off on the
# terminal voltage and the cell's temperature; its picks checked by the DFN itself
# (hlevo verify RUN --design O1, docs/results.md, A cell model checked by the DFN).
name: geneva_zurich_dfn
route: ../problems/routes/geneva_zurich_226km.yaml
capsule: ../problems/capsules/paper_capsule.yaml
cell: ../problems/cells/lg_inr21700_m50t.yaml
cell_model: thevenin        # the cell file's rc: R0 and its RC pair (docs/model.md)
propulsion: ../problems/propulsion/paper_lim_vsi.yaml
pack:
  v_pack_target_V: 1500.0   # paper II-B: pack OCV at SoC_max -> Ns = 359 (4.181 V a cell)
  n_parallel_min: 1
  n_parallel_max: 400       # 143,600 cells: the M50T is an energy cell of 1.5C
thermal:
  t_start_C: 25.0           # design choice: conditioned at the station, as the set's 25 degC
  t_coolant_C: 25.0         # (used only with a finite r_th_K_W)
  r_th_K_W: null            # adiabatic: no cooling during the trip, the conservative case
search:
  population_size: 300
  generations: 400
  seed: 1
  profile: arcs
  arcs: {M1: 1, M2: 1, M3: 1}
  knots: {M1: 4, M2: 4, M3: 2}
  objectives: [n_cells, -accel_norm]
output: runs/{name}
