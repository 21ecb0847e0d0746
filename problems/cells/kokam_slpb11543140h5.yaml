# Kokam SLPB 11543140H5 lithium-polymer NMC pouch cell.
name: Kokam SLPB 11543140H5
capacity_Ah: 5.0            # paper (21): 5 Ah
r_cell_ohm: 0.0044          # paper (21): 4.4 mOhm, measured at 15-35 degC
i_max_A: 150.0              # paper (21): 30C continuous discharge
i_charge_max_A: 5.0         # paper (21): 1C charge
soc_min_percent: 10.0       # paper (21)
soc_max_percent: 100.0      # paper (21)
v_max_V: 4.2                # TUM FTM cell database, Kokam_SLPB11543140H5
v_cutoff_V: 2.7             # TUM FTM cell database, Kokam_SLPB11543140H5
mass_kg: 0.128              # TUM FTM cell database, Kokam_SLPB11543140H5
# Open-circuit voltage vs SoC: full-cell OCV of a Kokam NMC pouch cell built from the
# Ecker 2015 electrode potentials in PyBaMM's parameter sets. A proxy: the H5's own
# curve is not public (docs/model.md, Parameters). Linear between points, clamped outside.
ocv_soc_percent: [0, 5, 10, 20, 30, 40, 50, 60, 70, 80, 90, 95, 100]
ocv_V: [2.500, 3.294, 3.459, 3.587, 3.709, 3.770, 3.787, 3.815, 3.882, 3.987, 4.079, 4.135, 4.200]
ocv_proxy: true             # the curve above is a proxy, not this cell's own (see its comment)
# Thermal data, used only by an experiment's thermal section (docs/model.md, Sized for service)
specific_heat_J_kgK: 1040.0 # NMC cells at 50 % SoC, 30-40 degC (batterydesign.net compilation): generic, not this cell's
t_max_C: 60.0               # Kokam SLPB cells: discharge -20 to 60 degC
# Ageing, used only by an experiment's life section (docs/model.md, Life): BLAST-Lite 1.1.1's
# NMC111-graphite Kokam 75 Ah pouch model, the closest calibrated model of the field to this
# 5 Ah Kokam NMC pouch (calibrated at 1C, 0-45 degC); a proxy, not this cell's own ageing.
ageing_model: Nmc111_Gr_Kokam75Ah_Battery
ageing_proxy: true          # the model above is another cell's, not this cell's own (see its comment)
# PyBaMM's DFN check (hlevo verify): the "Ecker2015" set, Ecker et al., J. Electrochem. Soc.
# 162 (2015) A1836 and A1849, parameterised on a Kokam SLPB 75106100 (7.5 Ah NMC pouch), the
# maker's other cell and the source of the OCV proxy above; driven at this cell's C-rate.
pybamm_parameter_set: Ecker2015
pybamm_proxy: true          # another Kokam cell's set (see its comment)
