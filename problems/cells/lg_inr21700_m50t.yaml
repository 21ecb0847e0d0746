# LG Chem INR21700 M50T cylindrical lithium-ion cell (21700 format, NMC811 / graphite-SiOx after
# Chen et al. 2020, LG's documents naming none; 4.2 V / 2.5 V). Datasheet: LG Chem, Product
# Specification, Rechargeable Lithium Ion Battery, Model INR21700 M50T 18.2Wh, doc.
# LRB-PS-CY18.2Wh-M50T, Rev. 0, 2018-07-16, in the distributor copies
# https://www.batteryspace.com/prod-specs/11514.pdf and
# aws.robu.in/wp-content/uploads/2021/11/DATASHEET-LGM50T.pdf (not readable here: its figures as
# transcribed, with section numbers, in two public repositories, one of them
# github.com/wangyuanxty/BatteryDesignAgent, calibration/specsheets/21700.md; "datasheet" below
# means it).
name: LG INR21700 M50T
capacity_Ah: 4.85           # datasheet: 1C = 4850 mA (0.2C = 970 mA, 0.3C = 1455 mA); nominal energy 18.2 Wh (min. 17.6 Wh), 3.63 V; no mAh figure of its own
r_cell_ohm: 0.025           # NOT from the datasheet (AC 1 kHz <= 25 mOhm only, no DC value): the ohmic R0 of the
                            # pulse-fitted equivalent-circuit tables of Imperial College London's PyECN,
                            # github.com/ImperialCollegeLondon/PyECN pyecn/Input_LUTs/Cylindrical_Cell1/R0-SoC-T25.csv
                            # (an LG 5 Ah, 3.63 V 21700, named as the M50T by a third party, not by PyECN):
                            # 24.0-27.1 mOhm over 20-100 % SoC at 25 degC, mean 25.5; a 10 s pulse resistance
                            # would be higher by its RC branches
i_max_A: 7.275              # datasheet s. 4.2.4: max. continuous discharge 1.5C (7275 mA) at 25-55 degC (0.5C at -20-10 degC; one transcription gives 3.0C, 14550 mA, at 10-25 degC, the other 1.5C from 10 degC)
i_charge_max_A: 3.395       # datasheet s. 4.2.3: max. continuous charge 0.7C (3395 mA) at 25-45 degC; 0.3C (1455 mA) at 0-25 degC, the standard charge
soc_min_percent: 10.0       # not a datasheet figure: the paper's SoC window (21), as for the Kokam cell
soc_max_percent: 100.0      # as above
v_max_V: 4.2                # datasheet s. 2.5: max. charge voltage 4.20 V
v_cutoff_V: 2.5             # datasheet s. 2.7: min. discharge voltage 2.50 V
mass_kg: 0.070              # datasheet s. 2.11: max. 70.0 g without washer (marked tentative)
# Open-circuit voltage vs SoC: this cell's own curve, the full-cell OCV from the electrode OCP
# fits of Chen et al., J. Electrochem. Soc. 167 (2020) 080534, with the parameters of PyBaMM's
# "ORegan2022" set, O'Regan et al., Electrochim. Acta 425 (2022) 140700 (PyBaMM 25.12; the set
# and the paper name the cell "LG M50", the 5 Ah LG 21700 of NMC811 / graphite-SiOx taken here as
# the M50T): electrode capacities from its maximum concentrations, active fractions, thicknesses
# and area (5.20 Ah negative, 7.16 Ah positive); stoichiometries at 100 % SoC from its initial
# concentrations, 28866/29583 and 13975/51765; at 0 % SoC where the OCV reaches the 2.5 V cut-off
# with the lithium conserved: x0 = 0.0296, y0 = 0.9573; 4.92 Ah between the two. The
# stoichiometries are linear in SoC; the OCV at 100 % is the fits' 4.181 V, below v_max_V.
# Linear between points, clamped outside (docs/model.md, Parameters).
ocv_soc_percent: [0, 5, 10, 20, 30, 40, 50, 60, 70, 80, 90, 95, 100]
ocv_V: [2.500, 3.060, 3.252, 3.423, 3.533, 3.610, 3.676, 3.787, 3.909, 4.001, 4.091, 4.108, 4.181]
ocv_proxy: false            # this cell's own electrode fits (see its comment)
# Thermal data, used only by an experiment's thermal section (docs/model.md, Sized for service)
specific_heat_J_kgK: 836.0  # Steinhardt et al., J. Energy Storage 42 (2021) 103065, Table A.14: whole-cell heat capacity of the INR21700 M50T 58.5 J/K at 298 K, ~71 % SoC; / 0.070 kg (mass_kg)
t_max_C: 55.0               # datasheet s. 5.1: discharge -20 to 55 degC, as one transcription reads it (the other finds no range; the s. 4.2.4 current bands end at 55 degC)
t_charge_max_C: 45.0        # datasheet s. 5.1: charge 0 to 45 degC, as above (the s. 4.2.3 current bands end at 45 degC)
# Ageing, used only by an experiment's life section (docs/model.md, Life): BLAST-Lite 1.1.1's
# NMC811-graphite/Si LG M50 5 Ah model, fit to the LG M50 21700 ageing data of Truong Bui et al.,
# https://ieeexplore.ieee.org/document/9617644, with the chemistry of O'Regan et al. 2022, the
# cell of the OCV above (calibrated: cycling 0-25 degC, 100 % DoD only, charge <= 0.3C, discharge <= 2C; no
# charge-rate or DoD sensitivity).
ageing_model: Nmc811_GrSi_LGM50_5Ah_Battery
ageing_proxy: false         # calibrated on the LG M50 of O'Regan et al., taken as this cell (see its comment)
# PyBaMM's DFN check (hlevo verify): the "ORegan2022" set, the source of the OCV above
# (O'Regan et al. 2022's LG M50, taken as this cell).
pybamm_parameter_set: ORegan2022
pybamm_proxy: false         # this cell's own set, as the OCV above (see its comment)
# Thevenin model (docs/model.md, The Thevenin cell; flown with an experiment's cell_model:
# thevenin): fitted by benchmarks/fit_rc.py to PyBaMM 25.12.2's DFN, lumped thermal, 80 points a
# particle, with the ORegan2022 set above at this cell's C-rate, on pulse tests only (from 100 %
# SoC at the set's initial concentrations, at 95, 80, 60, 40 and 25 % SoC: 0.5, 1 and 1.5C
# discharges of 180, 120, 60 s and 0.3, 0.5, 0.7C charges of 30 s, each with 600 s of rest; no
# capsule trip), least squares on the terminal voltage in hlevo's discretisation with the OCV
# table above. Its error there: 10.6 mV RMS, 59 mV max (one pair: R0 25.4, R1 21.4 mOhm, tau
# 167 s, 13.1 / 91 mV; the paper's one R: 34.3 mOhm, 22.8 / 152 mV).
rc:
  r0_ohm: 0.0189            # fit above: the ohmic and fast part (vs r_cell_ohm's PyECN 25 mOhm, another method and cell)
  r_ohm: [0.0159, 0.0182]   # fit above: the two pairs' resistances
  tau_s: [33.1, 809.0]      # fit above: their time constants
  source: "benchmarks/fit_rc.py: PyBaMM 25.12.2 DFN, ORegan2022, 80 points a particle, pulse tests at 25 degC"
  proxy: false              # this cell's own DFN set (see pybamm_parameter_set)
