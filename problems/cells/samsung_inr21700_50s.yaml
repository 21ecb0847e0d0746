# Samsung SDI INR21700-50S cylindrical lithium-ion cell (21700 format, 4.2 V / 2.5 V).
# Datasheet: the manufacturer's specification as reproduced by the distributor Batteryspace,
# https://www.batteryspace.com/Samsung-21700-Lithium-Rechargeable-Cell-3.6V-5000mAh-18Wh-INR21700-50E-1.aspx
# (the page's title says 50E; its table is the INR21700-50S's).
name: Samsung INR21700-50S
capacity_Ah: 5.0            # datasheet: standard discharge capacity typ. 5000 mAh (0.2C); min. rated 4800 mAh at 2C
r_cell_ohm: 0.015           # NOT from the datasheet (which gives none in the stored copy): DC internal resistance
                            # 15 mOhm measured by tayvoy.com, https://tayvoy.com/samsung-inr21700-50s-2/
                            # (10 A, 20 s pulses; 14.2-22.8 mOhm over the discharge; AC 1 kHz: 10 mOhm)
i_max_A: 25.0               # datasheet: max. continuous discharge 25 A without temperature cut (45 A with an 80 degC cut)
i_charge_max_A: 6.0         # datasheet: max. charge current 6 A continuous (10 A for step charge)
soc_min_percent: 10.0       # not a datasheet figure: the paper's SoC window (21), as for the Kokam cell
soc_max_percent: 100.0      # as above
v_max_V: 4.2                # datasheet: charge voltage 4.2 V
v_cutoff_V: 2.5             # datasheet: discharge cut-off voltage 2.5 V
mass_kg: 0.072              # datasheet: cell weight 72.0 g max.
# Open-circuit voltage vs SoC: a PROXY from another 5 Ah 21700 cell, the 50S's own curve not
# being public: the full-cell OCV of the LG INR21700 M50 (NMC811 / graphite-SiOx) from the
# electrode OCP fits of Chen et al., J. Electrochem. Soc. 167 (2020) 080534, with the
# parameters of PyBaMM's "Chen2020" set (electrode capacities from its maximum concentrations,
# active fractions, thicknesses and area; stoichiometries at 100 % SoC from its initial
# concentrations, 29866/33133 and 17038/63104; at 0 % SoC where the OCV reaches its 2.5 V
# cut-off with the lithium conserved: x0 = 0.0263, y0 = 0.8540; 5.10 Ah between the two).
# The stoichiometries are linear in SoC; the OCV at 100 % is the fits' 4.181 V. Linear between
# points, clamped outside (docs/model.md, Parameters).
ocv_soc_percent: [0, 5, 10, 20, 30, 40, 50, 60, 70, 80, 90, 95, 100]
ocv_V: [2.500, 3.107, 3.292, 3.484, 3.578, 3.664, 3.746, 3.835, 3.941, 4.034, 4.095, 4.114, 4.181]
ocv_proxy: true             # the curve above is a proxy, not this cell's own (see its comment)
# Thermal data, used only by an experiment's thermal section (docs/model.md, Sized for service)
specific_heat_J_kgK: 836.0  # generic, not this cell's: measured on the LG INR21700 M50T (58.5 J/K over 70 g, Steinhardt et al. 2021; lg_inr21700_m50t.yaml), another 5 Ah NMC 21700
t_max_C: 60.0               # datasheet: operating temperature (surface), discharge -20 ~ 60 degC
t_charge_max_C: 60.0        # datasheet: operating temperature (surface), charge 0 ~ 60 degC
# Ageing, used only by an experiment's life section (docs/model.md, Life): BLAST-Lite 1.1.1's
# NMC811-graphite/SiOx LG M50 5 Ah 21700 model, the closest calibrated model to this 5 Ah
# 21700 NMC cell (the same format and capacity); a proxy, not this cell's own ageing.
ageing_model: Nmc811_GrSi_LGM50_5Ah_Battery
ageing_proxy: true          # the model above is another cell's, not this cell's own (see its comment)
# PyBaMM's DFN check (hlevo verify): the "Chen2020" set, Chen et al., J. Electrochem. Soc.
# 167 (2020) 080534, of the LG M50 (5 Ah 21700, NMC811 / graphite-SiOx), the source of the OCV
# proxy above; driven at this cell's C-rate.
pybamm_parameter_set: Chen2020
pybamm_proxy: true          # another maker's 21700 (see its comment)
