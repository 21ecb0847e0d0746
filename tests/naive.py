"""Slow, obviously-correct pure-Python twin of the forward model (docs/model.md).

Written line by line from the specification, sharing no code with hlevo's kernel or
wrappers: only the validated experiment data is read. One plain loop per zone kind, run
once for the new cell and, where the experiment has an ``ageing`` section, once more for
the end-of-life cell (same accelerations, same capsule mass; its own capacity and
resistance).
"""

import math

import numpy as np

#: The metrics of the cell's state: ``eol_<metric>`` is the end-of-life cell's.
CELL_METRICS = ("peak_cell_current_A", "min_cell_voltage_V", "soc_end_cruise",
                "peak_cell_temperature_C")
#: The profile's columns of the cell's state (``eol_<column>`` for the end-of-life cell),
#: as indices of a row of :func:`simulate_naive`'s profile.
CELL_COLUMNS = {"cell_current_A": 5, "cell_voltage_V": 6, "soc": 7, "cell_temperature_C": 8}


def simulate_naive(exp, accel, n_parallel, n_series=None):
    """Return ``(metrics, violations, profile)`` for one design, as plain Python values.

    ``profile`` is one row per step that moves (position, time, speed, acceleration,
    traction power, cell current, cell voltage, SoC, cell temperature, cell heat; then the
    end-of-life cell's current, voltage, SoC and temperature where the experiment ages the
    cell), without the row at rest.
    """
    cell = exp.cell
    new = _trip(exp, accel, n_parallel, n_series, cell.capacity_Ah, _r0(exp))
    metrics, violations, rows = new["metrics"], new["violations"], new["rows"]
    if exp.ageing is None:
        metrics.update({f"eol_{key}": math.nan for key in CELL_METRICS})
        metrics["feasible"] = new["feasible"]
        return metrics, violations, rows
    aged = _trip(exp, accel, n_parallel, n_series,
                 cell.capacity_Ah * exp.ageing.capacity_fraction,
                 _r0(exp) * exp.ageing.resistance_factor, exp.ageing.resistance_factor)
    assert len(aged["rows"]) == len(rows)  # the motion is the same
    metrics.update({f"eol_{key}": aged["metrics"][key] for key in CELL_METRICS})
    violations = {key: max(value, aged["violations"][key]) for key, value in violations.items()}
    metrics["feasible"] = new["feasible"] and aged["feasible"]
    rows = [row + tuple(old[i] for i in CELL_COLUMNS.values())
            for row, old in zip(rows, aged["rows"])]
    return metrics, violations, rows


def _thevenin(exp):
    """The cell's Thevenin model, if the experiment flies it (``cell_model: thevenin``)."""
    return exp.cell.rc if exp.cell_model == "thevenin" else None


def _r0(exp):
    """The resistance in series with the OCV: the cell's, or its Thevenin model's R0."""
    return exp.cell.r_cell_ohm if _thevenin(exp) is None else _thevenin(exp).r0_ohm


def _trip(exp, accel, n_parallel, n_series, C, R, factor=1.0, start=None):
    """One trip of the design with cells of capacity ``C`` [Ah] and resistance ``R`` [ohm]
    (and a Thevenin cell's RC pairs, their resistances ``factor`` times the file's), from
    ``start`` (SoC, temperature [degC]; default SoC_max and the thermal start)."""
    route, cell, cap, prop, pack = exp.route, exp.cell, exp.capsule, exp.propulsion, exp.pack
    soc_table = [s / 100 for s in cell.ocv_soc_percent]

    def ocv(soc):
        return float(np.interp(soc, soc_table, cell.ocv_V))

    soc_max, soc_min = cell.soc_max_percent / 100, cell.soc_min_percent / 100
    I_max = cell.i_max_A
    if exp.margins is not None:  # the designer's margins below the cell's limits
        I_max = cell.i_max_A * exp.margins.i_max_fraction
        soc_min = soc_min + exp.margins.soc_reserve_percent / 100
    if n_series is None:
        n_series = pack.n_series or math.ceil(pack.v_pack_target_V / ocv(soc_max) - 1e-9)
    n_cells = n_series * n_parallel
    # the capsule (and its propulsion, sized for the new cell) is the same for every cell
    p_max_cell = (ocv(soc_max) - _r0(exp) * cell.i_max_A) * cell.i_max_A
    # the RC pairs: resistance, time constant, voltage (discharge positive)
    rc = _thevenin(exp)
    pairs = [] if rc is None else [[r * factor, tau, 0.0] for r, tau in zip(rc.r_ohm, rc.tau_s)]

    def relax(current, dt):
        """Each pair's dv/dt = (R_i I - v_i) / tau_i, exact for a current held over dt."""
        for pair in pairs:
            r_i, tau, v_i = pair
            pair[2] = r_i * current + (v_i - r_i * current) * math.exp(-dt / tau)
    k = (prop.k_motor_kg_per_kW + prop.k_inverter_kg_per_kW) / 1000
    eta = prop.efficiency
    m0 = cap.passengers * cap.mass_per_passenger_kg + cap.mechanics_mass_kg
    m = m0 + n_cells * cell.mass_kg + n_cells * p_max_cell * k / eta
    dx = route.dx_m
    L = route.length_km * 1000
    N = round(L / dx)
    v_max = route.v_max_km_h / 3.6
    T_max = route.t_max_min * 60
    P_cap = None if prop.max_traction_power_MW is None else prop.max_traction_power_MW * 1e6
    F_cap = None if prop.max_thrust_kN is None else prop.max_thrust_kN * 1e3

    thermal = exp.thermal
    if thermal is not None:
        heat_capacity = cell.mass_kg * cell.specific_heat_J_kgK  # m_cell c_p [J/K]
        T = thermal.t_start_C if start is None else start[1]
    else:
        T = math.nan
    temperatures = [T]

    def heat(current):
        """The cell's heat [W]: I^2 R0 and the RC pairs' v_i^2 / R_i."""
        return current**2 * R + sum(v_i**2 / r_i for r_i, _, v_i in pairs)

    def heated(T, current, dt):
        """Explicit Euler step of m c_p dT/dt = heat - (T - T_coolant) / R_th."""
        if thermal is None:
            return math.nan
        cooling = 0.0 if thermal.r_th_K_W is None else (T - thermal.t_coolant_C) / thermal.r_th_K_W
        return T + dt * (heat(current) - cooling) / heat_capacity

    def drag(v):
        return (0.5 * cap.frontal_area_m2 * cap.drag_coefficient * route.tube_air_density_kg_m3
                * v**2)

    rows = []
    soc0 = soc_max if start is None else start[0]
    v_prev, soc, t, E_out, E_in = 0.0, soc0, 0.0, 0.0, 0.0
    speeds, currents, socs, thrusts, voltages = [], [], [], [], [ocv(soc0)]
    power_violation = 0.0
    arrived = True
    for a in accel:
        radicand = v_prev**2 + 2 * a * dx
        if radicand < 0 or v_prev + math.sqrt(radicand) == 0:
            arrived = False
            break
        v = math.sqrt(radicand)
        dt = 2 * dx / (v_prev + v)
        F = m * a + drag(v)
        P_tr = F * v
        p_cell = P_tr / (eta * n_cells)
        V_oc = ocv(soc) - sum(pair[2] for pair in pairs)  # behind the RC pairs
        rad = V_oc**2 - 4 * R * p_cell
        if rad < 0:
            power_violation = max(power_violation, -rad)
            current = V_oc / (2 * R)
        else:
            current = (V_oc - math.sqrt(rad)) / (2 * R)
        soc = soc - current * dt / (3600 * C)
        T, q = heated(T, current, dt), heat(current)
        relax(current, dt)
        temperatures.append(T)
        E_out += n_cells * p_cell * dt
        t += dt
        speeds.append(v)
        currents.append(current)
        socs.append(soc)
        thrusts.append(F)
        voltages.append(V_oc - R * current)
        rows.append(((len(speeds)) * dx, t, v, a, P_tr, current, V_oc - R * current, soc, T, q))
        v_prev = v
    soc_end_cruise = soc
    n_q = len(speeds)
    if arrived:
        L_b = (N - len(accel)) * dx
        a_b = -v_prev**2 / (2 * L_b)
        for i in range(N - len(accel)):
            v = math.sqrt(max(0.0, v_prev**2 + 2 * a_b * dx)) if i < N - len(accel) - 1 else 0.0
            dt = 2 * dx / (v_prev + v)
            V_oc = ocv(soc) - sum(pair[2] for pair in pairs)
            v_bar = (v_prev + v) / 2
            # up to the charge current, and to the current at which V_oc + R I = v_max_V
            I_ch = min(cell.i_charge_max_A,
                       eta * max(0.0, m * abs(a_b) - drag(v)) * v_bar / (n_cells * V_oc),
                       max(0.0, (cell.v_max_V - V_oc) / R))
            soc = soc + I_ch * dt / (3600 * C)
            T, q = heated(T, -I_ch, dt), heat(-I_ch)
            relax(-I_ch, dt)
            temperatures.append(T)
            E_in += n_cells * (V_oc + R * I_ch) * I_ch * dt
            t += dt
            speeds.append(v)
            rows.append((len(speeds) * dx, t, v, a_b, (m * a_b + drag(v)) * v, -I_ch,
                         V_oc + R * I_ch, soc, T, q))
            v_prev = v

    peak_T = max(temperatures) if thermal is not None else math.nan
    accel_q = list(accel[:n_q])
    T_avg = L**2 / (dx * sum(speeds)) if arrived else None
    E_pkm = (E_out - E_in) / 3600 / cap.charging_efficiency / (cap.passengers * route.length_km)
    metrics = dict(
        n_series=n_series, n_parallel=n_parallel, n_cells=n_cells, mass_kg=m,
        bess_mass_kg=n_cells * cell.mass_kg, ps_mass_kg=n_cells * p_max_cell * k / eta,
        accel_norm=math.sqrt(sum(a * a for a in accel_q)),
        peak_speed_m_s=max(speeds[:n_q], default=0.0),
        peak_accel_m_s2=max(accel_q, default=accel[0]),
        peak_traction_power_W=max([0.0] + [r[4] for r in rows[:n_q]]),
        peak_thrust_N=max([0.0] + thrusts),
        peak_cell_current_A=max([0.0] + currents),
        min_cell_voltage_V=min(voltages),
        soc_end_cruise=soc_end_cruise, soc_final=soc,
        travel_time_avg_s=T_avg, travel_time_s=t if arrived else None,
        energy_Wh_per_pax_km=E_pkm,
        peak_cell_temperature_C=peak_T,
    )
    if arrived:
        metrics["O1_MW_per_min"] = metrics["peak_traction_power_W"] / 1e6 / (T_avg / 60)
        metrics["O2_Wh_per_km_pax_min"] = E_pkm / (T_avg / 60)
    violations = dict(
        speed=max(0.0, max(speeds[:n_q], default=0.0) - v_max),
        current=max(0.0, max(currents, default=0.0) - I_max),
        power=power_violation,
        soc=max(0.0, soc_min - min([soc_max] + socs)),
        time=0.0,
        trip_time=0.0,
        traction_power=max(0.0, max([0.0] + [r[4] for r in rows[:n_q]]) - P_cap)
        if P_cap is not None else 0.0,
        thrust=max(0.0, max([0.0] + thrusts) - F_cap) if F_cap is not None else 0.0,
        voltage=max(0.0, cell.v_cutoff_V - min(voltages)),
        temperature=max(0.0, peak_T - cell.t_max_C) if thermal is not None else 0.0,
    )
    # T_max bounds T_avg = L^2 / (dx sum v) (the paper's) or the trip time t: in m/s of the
    # mean speed L / T_avg, or L / t, missing
    if route.time_limit == "trip":
        violations["trip_time"] = max(0.0, L / T_max - L / t) if arrived else L / T_max
    else:
        violations["time"] = max(0.0, L / T_max - sum(speeds) / N) if arrived else L / T_max
    feasible = all(v == 0 for v in violations.values())
    return dict(metrics=metrics, violations=violations, rows=rows, feasible=feasible)


def day_naive(exp, accel, n_parallel, n_series=None):
    """A day of the experiment's timetable (docs/model.md, The day), written from the
    specification: rows (time_s, trip, phase, speed, soc, current, voltage, temperature)
    from midnight, as :data:`hlevo.model.day.SERIES`; phase "trip", "station", "overnight"."""
    table, cell, thermal = exp.timetable, exp.cell, exp.thermal
    C, R = cell.capacity_Ah, cell.r_cell_ohm
    soc_table = [s / 100 for s in cell.ocv_soc_percent]
    soc_max = cell.soc_max_percent / 100
    r_st = thermal.r_th_K_W if thermal.r_th_station_K_W is None else thermal.r_th_station_K_W
    heat_capacity = cell.mass_kg * cell.specific_heat_J_kgK
    n_cells = _trip(exp, accel, n_parallel, n_series, C, R)["metrics"]["n_cells"]
    p_cell = table.charger_efficiency * table.charger_power_kW * 1000 / n_cells
    t_charge_max = cell.t_max_C if cell.t_charge_max_C is None else cell.t_charge_max_C
    # the charge ends where the CV current falls to the cut-off: V_oc = v_max - R I_cut
    soc_full = min(soc_max, float(np.interp(cell.v_max_V - R * table.cv_cutoff_C * C,
                                            cell.ocv_V, soc_table)))

    def ocv(soc):
        return float(np.interp(soc, soc_table, cell.ocv_V))

    def current(soc, T, dt, stop):
        """The CC-CV current of a station step, or None once the charge has ended."""
        stop = min(stop, soc_full)
        if soc >= stop:
            return None
        if T > t_charge_max:
            return 0.0
        v = ocv(soc)
        i_p = (-v + math.sqrt(v * v + 4 * R * p_cell)) / (2 * R)  # n I (V + R I) = eta P
        i_cv = max(0.0, (cell.v_max_V - v) / R)
        return min(cell.i_charge_max_A, i_p, i_cv, (stop - soc) * C * 3600 / dt)

    def station(state, duration, stop, phase, rows):
        """``duration`` [s] at the station; the state (t, soc, T) after it."""
        t, soc, T = state
        n = math.ceil(duration / table.station_dt_s - 1e-9)
        stop = min(stop, soc_full)
        for s in range(n):
            dt = min(table.station_dt_s, duration - s * table.station_dt_s)
            i = current(soc, T, dt, stop) or 0.0
            v = ocv(soc)
            soc = stop if i > 0 and i == (stop - soc) * C * 3600 / dt else soc + i * dt / (3600 * C)
            T = T + dt * (i * i * R - (T - thermal.t_coolant_C) / r_st) / heat_capacity
            t += dt
            if rows is not None:
                rows.append((t, 0, phase, 0.0, soc, -i, v + R * i, T))
        return t, soc, T

    def charge_time(state, stop):
        for s in range(int(86400 / table.station_dt_s)):
            if current(state[1], state[2], table.station_dt_s, stop) is None:
                return s * table.station_dt_s
            state = station(state, table.station_dt_s, stop, "overnight", None)
        return math.inf

    rows = []
    state = (table.first_departure_h * 3600, soc_max, thermal.t_start_C)
    for trip in range(1, table.trips_per_day + 1):
        flown = _trip(exp, accel, n_parallel, n_series, C, R, start=state[1:])["rows"]
        t0 = state[0]
        for _, t, v, _, _, i, volts, soc, T, _ in flown:
            rows.append((t0 + t, trip, "trip", v, soc, i, volts, T))
        state = (rows[-1][0], rows[-1][4], rows[-1][7])
        if trip < table.trips_per_day:
            state = station(state, table.turnaround_min * 60, soc_max, "station", rows)
    end = table.first_departure_h * 3600 + 86400
    night_soc = max(state[1], soc_max if table.overnight_soc is None else table.overnight_soc)
    evening = min(charge_time(state, night_soc), max(end - state[0], 0.0))
    if evening > 0:
        state = station(state, evening, night_soc, "overnight", rows)
    top_up = charge_time(state, soc_max)
    if end - state[0] - top_up > 0:
        state = station(state, end - state[0] - top_up, state[1], "overnight", rows)
    if top_up > 0 and end > state[0]:
        station(state, min(top_up, end - state[0]), soc_max, "overnight", rows)
    after = [(t - 86400, *rest) for t, *rest in rows if t > 86400]
    return after + [row for row in rows if row[0] <= 86400]
