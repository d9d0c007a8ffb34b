"""The names of the quantities the package reports: one name per quantity, with its unit.

Every key a result writes to JSON or to a CSV header (:mod:`airspring.io.results`) is one of
:data:`GLOSSARY`'s names. A dimensional key ends with the suffix of its unit (:data:`SUFFIXES`:
``f_n_hz``, ``x_final_m``, ``stiffness_n_per_m``); a dimensionless one has none
(``damping_ratio``, ``magnitude``). ``docs/glossary.md`` is generated from this table
(:func:`glossary_markdown`; a test keeps it in step).

Python attributes keep their short names (``StepResult.f_n`` [Hz], ``x_final`` [m]): the
``attribute`` column says which attribute a key comes from.
"""

from __future__ import annotations

from dataclasses import dataclass

__all__ = ["Quantity", "GLOSSARY", "SUFFIXES", "unit_of", "units_for", "glossary_markdown"]

#: The key suffix of each unit ("1": dimensionless, no suffix).
SUFFIXES = {
    "Hz": "_hz", "m": "_m", "s": "_s", "Pa": "_pa", "N": "_n", "J": "_j", "kg": "_kg", "deg": "_deg",
    "N/m": "_n_per_m", "N*s/m": "_n_s_per_m", "m/s": "_m_per_s", "m/s^2": "_m_per_s2", "kg/s": "_kg_per_s",
    "1/s": "_per_s", "rad/s": "_rad_per_s", "m^3": "_m3", "m^3/(Pa*s)": "_m3_per_pa_s",
    "kg/(s*Pa)": "_kg_per_s_pa", "Nl": "_nl", "m/s^1.75": "_m_per_s1_75", "1": "",
}


@dataclass(frozen=True)
class Quantity:
    """One reported quantity: its key (JSON, CSV header), symbol, unit and meaning; ``attribute``:
    the Python attribute it comes from where that is named otherwise."""

    key: str
    symbol: str
    unit: str
    meaning: str
    attribute: str = ""


def _q(key, symbol, unit, meaning, attribute=""):
    return key, Quantity(key, symbol, unit, meaning, attribute)


#: Every quantity a result reports, by key. ``unit`` is a key of :data:`SUFFIXES`, or ``varies``
#: for a value whose unit another key names (said in ``meaning``).
GLOSSARY: dict[str, Quantity] = dict([
    # -- axes and inputs --
    _q("frequency_hz", "f", "Hz", "excitation frequency", "frequency"),
    _q("time_s", "t", "s", "time", "t"),
    _q("amplitude_m", "Y, Z", "m", "excitation amplitude (base displacement, or the spring's travel on the stiffness rig)",
       "amplitude"),
    _q("mass_kg", "M", "kg", "sprung mass", "mass"),
    _q("load_kg", "dM", "kg", "step of the sprung mass (+ adds, - takes away)", "load"),
    _q("gauge_pressure_pa", "p_g", "Pa", "static gauge pressure of the spring", "gauge_pressure"),
    _q("static_pressure_pa", "p_g", "Pa", "static gauge pressure the mass needs at the ride height", "static_pressure"),
    _q("final_pressure_pa", "p_g", "Pa", "gauge pressure of the spring at the end of the run"),
    _q("air_mass_kg", "m_a", "kg", "air mass of the chambers", "air_mass"),
    _q("size_m", "h", "m", "height of the base step or bump", "size"),
    _q("duration_s", "T", "s", "simulated time", "duration"),
    _q("speed_m_per_s", "v", "m/s", "vehicle speed", "speed"),
    _q("band_hz", "[f_1, f_2]", "Hz", "frequency band (low, high)", "band"),
    _q("seed", "-", "1", "seed of a generated road"),
    _q("points", "n", "1", "number of points"),
    # -- frequency responses --
    _q("magnitude", "|X/Y|", "1", "modulus of the transmissibility X/Y (mass rig, quarter car)"),
    _q("magnitude_n_per_m", "|k|", "N/m", "modulus of the dynamic stiffness -F/Z (stiffness rig)"),
    _q("phase_deg", "arg", "deg", "phase of the response"),
    _q("a_magnitude_per_s2", "|A/Y|", "1/s^2", "quarter car: modulus of body acceleration over road displacement "
       "[m/s^2 per m]"),
    _q("x_magnitude", "|X/Y|", "1", "quarter car: modulus of body displacement over road displacement"),
    _q("travel_magnitude", "|(X - X_w)/Y|", "1", "quarter car: modulus of suspension travel over road displacement"),
    _q("tyre_force_magnitude_n_per_m", "|F_t/Y|", "N/m", "quarter car: modulus of dynamic tyre load over road "
       "displacement"),
    # -- the linear model (paper section 3) --
    _q("K_AS_n_per_m", "K_AS", "N/m", "stiffness from the effective area's slope, -p_g dA_s/dz, eq. (25)"),
    _q("K_VS_n_per_m", "K_VS", "N/m", "stiffness of the spring's volume alone, n P A_s kappa / V_s, eq. (26)"),
    _q("K_VSR_n_per_m", "K_VSR", "N/m",
       "stiffness of spring and reservoir together, n P A_s kappa / (V_s + V_r), eq. (27)"),
    _q("K_S_n_per_m", "K_S", "N/m", "closed-spring (high-frequency, pipe shut) stiffness, K_AS + K_VS, eq. (28)",
       "K_S"),
    _q("K_n_per_m", "K", "N/m", "static (low-frequency) stiffness, K_AS + K_VSR, eq. (29)", "K"),
    _q("W_per_s", "W", "1/s", "pipe's rate constant, n gamma C_r P / V_r (after eq. 24)", "W"),
    _q("theta", "theta", "1", "stiffness ratio sqrt(K_S / K), eq. (31)"),
    _q("epsilon", "epsilon", "1", "dimensionless damping parameter, eq. (32)"),
    _q("omega_s_rad_per_s", "omega_s", "rad/s", "natural angular frequency on K_S, sqrt(K_S / M)", "omega_s"),
    _q("omega_rad_per_s", "omega", "rad/s", "natural angular frequency on K, sqrt(K / M)", "omega"),
    _q("f_n_hz", "f_n", "Hz", "natural frequency of the body (mass) mode; on a quarter car's linear model, of "
       "the air spring alone on the mass rig", "f_n, natural_frequency"),
    _q("damping_ratio", "zeta", "1", "damping ratio of the body (mass) mode (the paper's xi)",
       "damping_ratio, damping"),
    _q("f_transition_hz", "f_tr", "Hz", "transition frequency, where the transmissibility curves of all "
       "restrictions cross, eq. (39)", "f_transition, transition_frequency"),
    _q("transmissibility_at_transition", "|X/Y|_tr", "1", "transmissibility at f_tr, eq. (40)"),
    _q("peak_transmissibility", "max |X/Y|", "1", "largest transmissibility"),
    _q("peak_frequency_hz", "f_peak", "Hz", "frequency of the largest transmissibility", "peak_frequency"),
    _q("f_helmholtz_hz", "f_H", "Hz", "frequency of the pipe's air-column (Helmholtz) mode",
       "helmholtz_frequency"),
    _q("damping_ratio_helmholtz", "zeta_H", "1", "damping ratio of the air-column (Helmholtz) mode",
       "helmholtz_damping_ratio"),
    _q("f_body_hz", "f_body", "Hz", "quarter car: frequency of the body mode", "f_body"),
    _q("damping_ratio_body", "zeta_body", "1", "quarter car: damping ratio of the body mode"),
    _q("f_wheel_hz", "f_wheel", "Hz", "quarter car: frequency of the wheel-hop mode", "f_wheel"),
    _q("damping_ratio_wheel", "zeta_wheel", "1", "quarter car: damping ratio of the wheel-hop mode"),
    _q("time_constant_s", "tau", "s", "an overdamped body (mass) mode's time constant, 1/|s| of its slowest real "
       "pole (none reported when it oscillates)", "time_constant"),
    _q("time_constant_body_s", "tau_body", "s", "quarter car: an overdamped body mode's time constant, 1/|s| of its "
       "slowest real pole", "time_constant_body"),
    _q("poles_per_s", "s_k", "1/s", "poles of X/Y(s) as [real, imaginary] pairs", "poles()"),
    # -- equivalent linearization (describing function) --
    _q("K_eq_n_per_m", "K_eq", "N/m", "equivalent stiffness at the amplitude (in phase part of the dynamic "
       "stiffness)", "K_eq"),
    _q("C_eq_n_s_per_m", "C_eq", "N*s/m", "equivalent damping coefficient at the amplitude", "C_eq"),
    _q("loss_angle_deg", "delta", "deg", "loss angle, the phase of the dynamic stiffness", "loss_angle"),
    _q("conductance_kg_per_s_pa", "G_eq", "kg/(s*Pa)", "equivalent conductance of the pipe at the amplitude",
       "conductance"),
    _q("linear_conductance_kg_per_s_pa", "G_lin", "kg/(s*Pa)", "the pipe law's zero-amplitude conductance",
       "linear_conductance"),
    _q("linear_phase_deg", "arg G_lin", "deg", "phase of the zero-amplitude conductance"),
    _q("conductance_ratio", "G_eq/G_lin", "1", "equivalent over zero-amplitude conductance", "ratio"),
    _q("resistance_ratio", "R_eq/R_lin", "1",
       "equivalent over zero-amplitude resistance of a pipe, Re(1/G) (vehicle --equivalent)", "resistance_ratio"),
    _q("pressure_amplitude_pa", "|P_s - P_r|_1", "Pa", "first harmonic of the pressure drop across the pipe",
       "pressure_amplitude"),
    # -- carding, step, level, road --
    _q("energy_per_cycle_j", "E", "J", "energy dissipated per cycle (area of the carding loop)", "energy"),
    _q("stiffness_n_per_m", "k", "N/m", "secant stiffness of the carding loop", "stiffness"),
    _q("height_m", "z", "m", "spring height", "height, z"),
    _q("force_n", "F", "N", "force of the spring on the rig", "force"),
    _q("x_m", "x", "m", "displacement of the mass (the body on a quarter car)", "x"),
    _q("x_final_m", "x_final", "m", "final displacement of a step response", "x_final"),
    _q("linear_f_n_hz", "f_n", "Hz", "natural frequency of the linear model, for comparison", "linear_f_n"),
    _q("linear_damping_ratio", "zeta", "1", "damping ratio of the linear model, for comparison"),
    _q("ps_pa", "p_s", "Pa", "absolute pressure of the spring", "ps"),
    _q("pr_pa", "p_r", "Pa", "absolute pressure of the reservoir (empty for a closed spring)", "pr"),
    _q("z_m", "z", "m", "spring height", "z"),
    _q("height_error_m", "z - z0", "m", "height error from the ride height", "height_error"),
    _q("sensed_height_m", "z_s", "m", "the levelling sensor's delayed height error", "sensed_height"),
    _q("fill_opening", "u_f", "1", "fill valve opening, 0 closed, 1 open"),
    _q("exhaust_opening", "u_e", "1", "exhaust valve opening, 0 closed, 1 open"),
    _q("fill_flow_kg_per_s", "mdot_f", "kg/s", "mass flow through the fill valve", "fill_flow"),
    _q("exhaust_flow_kg_per_s", "mdot_e", "kg/s", "mass flow through the exhaust valve", "exhaust_flow"),
    _q("air_in_kg", "m_in", "kg", "air let in by the levelling valve", "air_in"),
    _q("air_out_kg", "m_out", "kg", "air let out by the levelling valve", "air_out"),
    _q("air_used_nl", "V_n", "Nl", "air let in, in normal litres (0 degC, 1.01325 bar)"),
    _q("air_exhausted_nl", "V_n", "Nl", "air let out, in normal litres"),
    _q("air_balance_error", "-", "1", "(in - out - change of the chambers' air) / max(in, out)"),
    _q("air_change_kg", "dm_a", "kg", "change of a levelling valve's group's air over the run (end less start)"),
    _q("air_balance_drift", "-", "1", "(change of the group's air - air in + air out) / its air at the start "
       "(0 to rounding)"),
    _q("dead_band_m", "-", "m", "half-width of a levelling valve's height dead band", "dead_band"),
    _q("relevel_time_s", "t_l", "s", "time to re-level: last exit from the dead band", "relevel_time"),
    _q("overshoot_m", "-", "m", "largest height past the ride height after the first correction", "overshoot"),
    _q("final_height_error_m", "z(T) - z0", "m", "height error at the end of the run"),
    _q("comfort_m_per_s2", "a_w", "m/s^2", "Wk-weighted RMS body acceleration (ISO 2631-1)", "comfort"),
    _q("travel_rms_m", "-", "m", "RMS suspension travel", "travel_rms, travel"),
    _q("tyre_load_rms", "-", "1", "RMS dynamic tyre load over the static tyre load (M + m_w) g (road holding)",
       "tyre_load_rms, road_holding"),
    _q("road_holding", "-", "1", "design trade-off: RMS dynamic tyre load over the static tyre load"),
    _q("lift_time_s", "-", "s", "time with the tyre off the road", "lift_time"),
    _q("first_lift_s", "-", "s", "when the tyre first left the road (null: never)", "first_lift"),
    _q("stop_probability", "P", "1", "probability of reaching a bump stop"),
    # -- vehicle (half car, full car: airspring vehicle) --
    _q("corner_x_m", "x_i", "m", "corner's position ahead of the centre of gravity", "Corner.x"),
    _q("corner_y_m", "y_i", "m", "corner's position left of the centre of gravity", "Corner.y"),
    _q("tyre_load_rms_n", "-", "N", "RMS dynamic tyre load"),
    _q("tyre_lift_probability", "P", "1", "probability of the tyre leaving the road, Gaussian dynamic load (linear run)"),
    _q("heave_rms_m", "-", "m", "RMS heave of the body's centre of gravity"),
    _q("pitch_rms_deg", "-", "deg", "RMS pitch of the body"),
    _q("roll_rms_deg", "-", "deg", "RMS roll of the body"),
    _q("a_wz_wk_m_per_s2", "a_wz", "m/s^2", "Wk-weighted RMS vertical acceleration at a seat (ISO 2631-1)"),
    _q("a_wx_wd_m_per_s2", "a_wx", "m/s^2", "Wd-weighted RMS longitudinal acceleration at a seat (body axes)"),
    _q("a_wy_wd_m_per_s2", "a_wy", "m/s^2", "Wd-weighted RMS lateral acceleration at a seat (body axes)"),
    _q("a_v_m_per_s2", "a_v", "m/s^2", "vibration total value sqrt(a_wx^2 + a_wy^2 + a_wz^2) (comfort, k = 1)"),
    _q("vdv_z_m_per_s1_75", "VDV", "m/s^1.75", "vertical vibration dose value, Wk (linear run: of a Gaussian signal over the exposure; "
       "marched run: of its samples)"),
    _q("a_wz_wb_m_per_s2", "a_wz", "m/s^2", "Wb-weighted RMS vertical acceleration (ISO 2631-4, EN 12299)"),
    _q("a_xp95_wd_m_per_s2", "a_XP95", "m/s^2", "95th percentile of the 5 s RMS of the Wd-weighted x acceleration (linear run: Gaussian; marched run: of its windows)"),
    _q("a_yp95_wd_m_per_s2", "a_YP95", "m/s^2", "95th percentile of the 5 s RMS of the Wd-weighted y acceleration (linear run: Gaussian; marched run: of its windows)"),
    _q("a_zp95_wb_m_per_s2", "a_ZP95", "m/s^2", "95th percentile of the 5 s RMS of the Wb-weighted z acceleration (linear run: Gaussian; marched run: of its windows)"),
    _q("n_mv", "N_MV", "1", "EN 12299 mean comfort, standard method"),
    # -- the nonlinear vehicle's road run (airspring vehicle --march) --
    _q("tyre_lift_fraction", "-", "1", "share of the run's time with the tyre off the road"),
    _q("stop_contact_fraction", "-", "1", "share of the run's time with the spring on a bump or rebound stop "
       "(outside spring.min_height, spring.max_height; null: no stroke limits)"),
    _q("windows", "n", "1", "number of EN 12299 5 s windows of a marched run (the standard asks for 60)"),
    _q("air_mass_drift", "-", "1", "largest relative change of a corner group's air mass over the run (0 to rounding)"),
    _q("discard_s", "-", "s", "initial stretch of a run left out of its measures (the filters settle)"),
    _q("sampling_rate_hz", "f_s", "Hz", "sampling rate of a run's series"),
    _q("cpu_time_s", "-", "s", "CPU time of the march"),
    _q("mode_f_hz", "f_n", "Hz", "natural frequency of a vehicle mode (null: a real pole)", "Mode.frequency"),
    _q("mode_damping_ratio", "zeta", "1", "damping ratio of a vehicle mode (null: a real pole)", "Mode.damping_ratio"),
    _q("mode_time_constant_s", "tau", "s", "time constant 1/|s| of a real pole", "Mode.time_constant"),
    _q("pole_per_s", "s", "1/s", "a mode's pole [re, im]", "Mode.pole"),
    _q("participation", "p", "1", "participation factor of a group of states in a mode (a mode's sum 1)"),
    _q("shape", "-", "1", "a mode's displacement at a corner [re, im], the largest 1"),
    # -- strategy --
    _q("rms_transmissibility", "-", "1", "RMS transmissibility over the band"),
    _q("switches", "-", "1", "number of valve switches"),
    _q("rms_rattle_m", "-", "m", "RMS travel z - z0 (x - x_w on a quarter car)", "rms_rattle"),
    _q("max_rattle_m", "-", "m", "largest travel |z - z0|", "max_rattle"),
    _q("delay_s", "-", "s", "mean estimator delay", "delay"),
    _q("switch_delay_s", "-", "s", "mean delay from a crossing of f_tr to the valve switching", "switch_delay"),
    _q("elapsed_s", "-", "s", "wall time", "elapsed"),
    _q("improvement_vs_best_passive", "-", "1", "per metric: 1 - switching / best passive pipe"),
    _q("penalty_vs_oracle", "-", "1", "per metric: switching / oracle - 1"),
    _q("oracle_vs_best_passive", "-", "1", "per metric: 1 - oracle / best fixed valve state (a network's)"),
    _q("crossing_frequency_hz", "f_x", "Hz", "where two valve states' transmissibility curves cross, or their "
       "lower envelope changes state (a network's)"),
    _q("dwell_s", "-", "s", "time at each frequency of a stepped sine", "dwell"),
    _q("ramp_s", "-", "s", "time of each frequency ramp of a run up and down"),
    _q("valve", "-", "1", "valve position (index of the pipe in use)"),
    # -- design --
    _q("spring_volume_m3", "V_s", "m^3", "spring volume", "spring_volume"),
    _q("reservoir_volume_m3", "V_r", "m^3", "reservoir volume", "reservoir_volume"),
    _q("restriction_m3_per_pa_s", "C_r", "m^3/(Pa*s)", "pipe restriction (linear conductance per density)",
       "restriction"),
    _q("diameter_m", "d", "m", "pipe diameter", "diameter"),
    _q("length_m", "L", "m", "pipe length", "length"),
    _q("open_factor", "o", "1", "a link's valve open factor (0 closed, 1 open; a proportional valve's in between), "
       "its mass flow o mdot", "valve"),
    _q("damper_coefficient_n_s_per_m", "c", "N*s/m", "damper coefficient", "damping"),
    _q("objective", "J", "varies", "the design objective, in the unit ``objective_unit`` names"),
    _q("envelope_rms", "-", "1", "RMS of the transmissibility envelope over the band"),
    _q("envelope_rms_by_mass", "-", "1", "envelope_rms at each mass"),
    _q("worst_mass_kg", "M", "kg", "mass of the worst case", "worst_mass"),
    _q("f_transition_range_hz", "[f_tr]", "Hz", "smallest and largest f_tr over the masses"),
    _q("best_objective", "J", "varies", "per grid point the best objective (unit ``objective_unit``)"),
    _q("n_infeasible", "n", "1", "number of infeasible designs"),
    _q("n_designs", "n", "1", "number of designs"),
    _q("comfort_by_mass_m_per_s2", "a_w", "m/s^2", "a_w at each mass", "aw_by_mass"),
    _q("value", "-", "varies", "a bound's value, in the unit of the limit it names"),
    _q("slope", "-", "varies", "d(value)/d(variable) at a bound"),
    _q("runtime_s", "-", "s", "wall time of the design", "runtime"),
    # -- fit and identification --
    _q("stderr", "sigma", "varies", "standard error, in the parameter's unit (SI)"),
    _q("ci_low", "-", "varies", "low end of the 95 % interval, in the parameter's unit (SI)"),
    _q("ci_high", "-", "varies", "high end of the 95 % interval, in the parameter's unit (SI)"),
    _q("correlation", "rho", "1", "correlation of two fitted parameters"),
    _q("values", "-", "varies", "parameter name -> identified value, in the parameter's unit (SI)"),
    _q("cost", "-", "1", "0.5 sum of squared weighted residuals"),
    _q("aic", "AIC", "1", "Akaike information criterion"),
    _q("bic", "BIC", "1", "Bayesian information criterion"),
    _q("dof", "-", "1", "degrees of freedom: residuals minus free parameters"),
    _q("rms_error", "-", "1", "RMS relative error of the identified modes"),
    # -- characterization --
    _q("area_m2", "A_s", "m^2", "effective area of the spring", "A_s"),
    _q("volume_m3", "V_s", "m^3", "volume of the spring", "V_s"),
    _q("residual_rms", "-", "varies", "RMS residual of a fit, in the unit of its data"),
    _q("degree", "n", "1", "polynomial degree"),
    _q("air_mass_error", "-", "1", "largest |m(t)/m(0) - 1| of the air mass over a run (nonlinear)"),
    _q("area_coefficients", "c_k", "varies", "coefficients of A_s(z) in increasing powers of z [m] (c_k in m^(2-k))"),
    _q("volume_coefficients", "c_k", "varies", "coefficients of V_s(z) in increasing powers of z [m] (c_k in m^(3-k))"),
    _q("height_range_m", "[z_1, z_2]", "m", "heights covered by both tests: where the characterization is valid"),
    _q("area_residual_rms", "-", "1", "RMS relative residual of the A_s(z) fit"),
    _q("volume_residual_rms", "-", "1", "RMS relative residual of the V_s(z) fit"),
    _q("area_pressure_spread", "-", "1", "largest relative spread of A_s between the test pressures"),
    _q("volume_pressure_spread", "-", "1", "largest relative spread of V_s between the test pressures"),
    _q("target_f_n_hz", "f_n", "Hz", "the measured natural frequency an identification matches"),
    _q("target_damping_ratio", "zeta", "1", "the measured damping ratio an identification matches"),
    _q("n_starts", "n", "1", "starts of a multistart solve"),
    _q("n_converged", "n", "1", "starts that converged"),
    _q("nfev", "n", "1", "right-hand-side (or objective) evaluations"),
    _q("objective_start", "J", "varies", "objective before the refinement (unit ``objective_unit``)"),
    _q("objective_end", "J", "varies", "objective after the refinement (unit ``objective_unit``)"),
    _q("reasons", "-", "1", "per grid point why the design is infeasible (0: feasible; a code of the design report)"),
    _q("y_m", "y", "m", "base (road) displacement", "y"),
    _q("mass_flow_kg_per_s", "mdot", "kg/s", "mass flow from spring to reservoir", "mass_flow"),
    _q("switch_times_s", "-", "s", "times of the valve's switches", "switch_times"),
    # -- time histories --
    _q("steps", "-", "1", "accepted integration steps"),
])
SUFFIXES.update({"m^2": "_m2", "1/s^2": "_per_s2"})


def unit_of(key: str) -> str | None:
    """The unit of ``key`` (:data:`GLOSSARY`), None if it is no quantity of the glossary."""
    q = GLOSSARY.get(key)
    return None if q is None else q.unit


def units_for(keys) -> dict:
    """``{key: unit}`` of those of ``keys`` that name a quantity of the glossary."""
    return {k: GLOSSARY[k].unit for k in keys if k in GLOSSARY}


def glossary_markdown() -> str:
    """The text of ``docs/glossary.md``: every quantity's key, symbol, unit and meaning."""
    from .tables import markdown_table

    head = ("# Glossary of reported quantities\n\n"
            "Every key in the JSON of a command (`--json`), every CSV column header and every row of a text table "
            "names one of these quantities, always by the same name. A dimensional key ends with its unit "
            "(`_hz`, `_m`, `_n_per_m`...); a dimensionless one has no suffix. Every JSON object has the same "
            "shape: `{\"result\": KIND, \"units\": {key: unit}, \"pipes\": {NAME: {...}}, ...}` (the keys "
            "shared by every pipe at the top). Python attributes keep their short names (`StepResult.f_n` "
            "[Hz]); the last column says which.\n\n"
            "Generated from `airspring.io.glossary.GLOSSARY` (a test keeps this page in step).\n\n")
    rows = [(f"`{q.key}`", q.symbol, q.unit, q.meaning, q.attribute or "-") for q in GLOSSARY.values()]
    return head + markdown_table(rows, ("key", "symbol", "unit", "meaning", "Python attribute"))
