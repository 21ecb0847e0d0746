# A123 Systems ANR26650M1-B lithium-ion power cell, LFP (Nanophosphate LiFePO4) / graphite,
# cylindrical 26650 format (3.6 V / 2.0 V).
# Datasheet: A123 Systems, "Nanophosphate High Power Lithium Ion Cell ANR26650M1-B", MD100113-02
# (2012), a copy at https://e2e.ti.com/cfs-file/__key/communityserver-discussions-components-files/196/ANR-A123-26650.pdf
# (read through its verbatim extraction in BIG-MAP/BattINFO, examples/cell-spec/A123__ANR26650M1-B.json);
# where it is silent, the later revision by Lithium Werks, "26650 Power Cell, ANR26650M1B",
# SF00008 rev 2 (08/2022), https://lithiumwerks.com/wp-content/uploads/2022/08/26650-Power-Cell-080322.pdf
# (read through quotations of it in public projects: "LW 2022" below).
name: A123 ANR26650M1-B
capacity_Ah: 2.5            # datasheet: cell capacity (nominal/minimum, 0.5C) 2.5/2.4 Ah (LW 2022: 2.6 typ., 2.5 min.)
r_cell_ohm: 0.0144          # NOT from the datasheet, which gives only the 1 kHz AC impedance (6 mOhm typ.): the
                            # 10 s DC resistance (mid charge, 1.5C, 25 degC) of the circuit PackTherm fitted to the
                            # published tests of this cell (UCCS, Kawakita de Souza 2021, CC BY 4.0,
                            # https://data.mendeley.com/datasets/p8kf893yv3/1): 14.43 mOhm in
                            # github.com/omlettehead22/PackTherm src/packtherm/data/a123_26650_fitted.yaml
                            # (fitted without pulse tests; instant ohmic part 7.9 mOhm; a later refit 13.4 mOhm)
i_max_A: 50.0               # datasheet: maximum continuous discharge 50 A (LW 2022: 52 A; pulse 120 A, 10 s)
i_charge_max_A: 10.0        # LW 2022: max. continuous charge current 10 A (4C), recommended 3 A; datasheet: standard
                            # charge 2.5 A to 3.6 V CCCV, fast charge to 80 % SoC 10 A to 3.6 V CC, 12 min
soc_min_percent: 10.0       # not a datasheet figure: the paper's SoC window (21), as for the Kokam cell
soc_max_percent: 100.0      # as above
v_max_V: 3.6                # datasheet: charge to 3.6 V CCCV (LW 2022: recommended fast-charge voltage 3.6 V)
v_cutoff_V: 2.0             # LW 2022: minimum voltage 2.0 V (1.6 V in an HPPC pulse)
mass_kg: 0.076              # datasheet: cell weight 76 g
# Open-circuit voltage vs SoC: a PROXY, the ANR26650M1-B's own curve not being public: the
# full-cell OCV of PyBaMM's "Prada2013" set (Prada et al., J. Electrochem. Soc. 160 (2013) A616),
# which models A123's earlier 2.3 Ah ANR26650M1 (the -A; not this 2.5 Ah -B): the set's nominal
# capacity is 2.3 Ah and its window below holds 2.30 Ah. Its electrode curves are not Prada's
# own either: PyBaMM takes the LFP OCP of Afshar et al. 2017 and the graphite OCP of the LG M50
# (Chen et al. 2020). Electrode capacities from the set's maximum concentrations, active fractions,
# thicknesses and area; at 100 % SoC its initial stoichiometries, x = 0.81, y = 0.0038 (the fits'
# 3.598 V); at 0 % SoC where the OCV reaches the 2.0 V cut-off with the lithium conserved:
# x = 0.0176, y = 0.7035. The stoichiometries are linear in SoC. The plateau is flat (3.17-3.32 V
# over 20-95 %) and the curve climbs steeply above 95 %. Linear between points, clamped outside
# (docs/model.md, Parameters).
ocv_soc_percent: [0, 5, 10, 20, 30, 40, 50, 60, 70, 80, 90, 95, 100]
ocv_V: [2.000, 2.785, 2.978, 3.168, 3.206, 3.252, 3.266, 3.269, 3.274, 3.310, 3.314, 3.316, 3.598]
ocv_proxy: true             # the curve above is a proxy, not this cell's own (see its comment)
# Thermal data, used only by an experiment's thermal section (docs/model.md, Sized for service)
specific_heat_J_kgK: 1130.0 # LFP cells at 50 % SoC, 30-40 degC (batterydesign.net compilation): generic, not this cell's
t_max_C: 55.0               # datasheet: operating temperature -30 to 55 degC (LW 2022: discharge -30 to 60 degC)
t_charge_max_C: 55.0        # datasheet: operating -30 to 55 degC, no separate charge range (LW 2022: charge 0 to 60 degC)
# Ageing, used only by an experiment's life section (docs/model.md, Life): BLAST-Lite 1.1.1's
# LFP-graphite Sony-Murata 3 Ah cylindrical high-power cell model (TUM data, Naumann et al.), the
# closest calibrated model to this 2.5 Ah LFP/graphite cylindrical power cell (calibrated at
# 20-40 degC, 80-100 % DoD, up to 1C charge and 2C discharge); a proxy, not this cell's own ageing.
ageing_model: Lfp_Gr_SonyMurata3Ah_Battery
ageing_proxy: true          # the model above is another cell's, not this cell's own (see its comment)
# PyBaMM's DFN check (hlevo verify): the "Prada2013" set, Prada et al., J. Electrochem. Soc.
# 160 (2013) A616, parameterised on an A123 LFP 26650 cell; driven at this cell's C-rate.
pybamm_parameter_set: Prada2013
pybamm_proxy: false         # the set's cell is an A123 26650 LFP cell, taken as this one
