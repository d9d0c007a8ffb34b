"""The equivalent linearization at an amplitude (describing function), and the equivalent linear
conductance of a pipe.

The linear model (:class:`airspring.model.linear.LinearModel`) is the zero-amplitude limit: a flow
law whose conductance depends on the amplitude (turbulent friction, minor losses, an orifice;
:attr:`airspring.physics.flow.FlowLaw.amplitude_dependent`) damps differently at a real amplitude.
The *equivalent linearization at amplitude a* replaces the nonlinear spring by the linear spring
that has the same first harmonic in the periodic steady state of the **stiffness rig** driven at
the spring height ``z = z0 + a sin(w t)`` (a is the spring's travel amplitude: a base amplitude
names no definite travel, since at resonance it is magnified 1/(2 xi) times):

    k_eq(a, f) = -F_1 / Z_1 = K_eq + j w C_eq      [N/m]   (docs/theory.md section 3)

``K_eq`` [N/m] the equivalent stiffness, ``C_eq = Im(k_eq)/w`` [N s/m] the equivalent (viscous)
damping (Den Hartog, *Mechanical Vibrations*, 1956, sec. 8.2). On a mass M, the equivalent linear
spring is the linear model's ``k(s)`` scaled by the complex describing-function factor at that
frequency, ``c = k_eq(a, f) / k(j w)`` (1 as a -> 0): the body mode of ``M s^2 + c k(s) = 0``
(the mass rig's state space with the spring's force scaled by c, its body pole picked by
participation, :func:`airspring.model.linearize.body_pole`) gives ``f_n = |s| / (2 pi)`` and
``xi = -Re(s) / |s|``, with ``k_eq`` taken at ``f = f_n`` itself (a fixed point, found by the
secant method); ``peak_transmissibility`` is the largest ``|c k / (c k - M w^2)|`` of that
equivalent system. As a -> 0, k_eq tends to the linear model's k(j w) and f_n, xi to its body
mode exactly.

The pipe's *equivalent linear conductance* in the same periodic state is the ratio of the first
harmonics of the mass flow spring -> reservoir and of the pressure difference across it,
``G_eq = mdot_1 / (P_s - P_r)_1`` [kg/(s Pa)] (complex: a law with states, e.g. an air column, has
a phase); its small-signal value ``G_lin`` is the same ratio in the linear model
(:func:`airspring.model.linearize.linearize`) at the same frequency; the two agree as a -> 0.

The periodic steady state comes from harmonic balance (:func:`airspring.solvers.harmonic.harmonic_balance`)
and, where it does not converge (or reached its branch through a fold), from time marching
(:func:`airspring.solvers.steady.periodic_steady_state`); ``method`` says which.
"""

from __future__ import annotations

import math

import numpy as np

from ..errors import InputError, SimulationError
from ..model.suspension import Suspension

__all__ = ["equivalent_linearization", "equivalent_conductance", "EQUIVALENT_KEYS"]

#: The keys of one row of :func:`equivalent_linearization` (units in its docstring).
EQUIVALENT_KEYS = ("pipe", "amplitude", "frequency", "K_eq", "C_eq", "loss_angle_deg", "f_n", "damping_ratio",
                   "peak_transmissibility", "method", "conductance", "phase_deg", "linear_conductance",
                   "linear_phase_deg", "ratio", "pressure_amplitude")


def default_frequency(v: Suspension) -> float:
    """Without a mass: the frequency of the linear stiffness's largest loss angle [Hz] (where the
    pipe works hardest)."""
    from ..model.linear import LinearModel

    lm = LinearModel.from_suspension(v)
    grid = np.geomspace(1e-3, 1e3, 3001)
    return float(grid[np.argmax(np.abs(np.angle(lm.stiffness(grid))))])


def _periodic(v: Suspension, f: float, amplitude: float, options) -> tuple[dict, str]:
    """One period of the stiffness rig's steady state at ``f`` [Hz], height amplitude [m]:
    arrays ``z, force, ps, pr, mass_flow`` and the method (``"harmonic"`` or ``"march"``)."""
    from ..diagnostics.validity import reraise_out_of_range
    from ..signals.excitation import Sine
    from ..solvers.harmonic import harmonic_balance
    from ..solvers.steady import SteadyStateOptions, periodic_steady_state

    lo, hi = v.spring.physical_range
    z0 = v.spring.height
    if not (lo < z0 - amplitude and z0 + amplitude < hi):
        from ..diagnostics.validity import out_of_range

        raise InputError(out_of_range(f"amplitude = {amplitude * 1e3:.4g} mm", "reduce the amplitude",
                                      z0 - amplitude if not lo < z0 - amplitude else z0 + amplitude, (lo, hi),
                                      pipe=v.name))
    options = options or SteadyStateOptions()
    from ..model.force_elements import element_laws

    # a force law harmonic balance cannot resolve (ForceLaw.harmonic_balance False) marches, as in steady_states
    unresolved = [cls.__name__ for _, cls, _ in element_laws(v) if not cls.harmonic_balance]
    if unresolved and options.method == "harmonic":
        raise InputError(f"pipe {v.name!r}: harmonic balance cannot resolve the force law {', '.join(unresolved)} "
                         "(rate dependent, no hysteresis operator); use method 'auto' or 'march'")
    if options.method in ("auto", "harmonic") and not unresolved:
        hb = harmonic_balance([v], [f], amplitude, rig="stiffness", options=options.harmonic,
                              samples=options.samples)
        if hb.converged[0] and not (hb.arclength is not None and hb.arclength[0]):
            return {"z": hb.z[0], "force": hb.force[0], "ps": hb.ps[0], "pr": hb.pr[0],
                    "mass_flow": hb.mass_flow[0]}, "harmonic"
        if options.method == "harmonic":
            raise SimulationError(f"pipe {v.name!r}: harmonic balance did not converge at {f:.4g} Hz, amplitude "
                                  f"{amplitude * 1e3:.4g} mm; use method 'auto' to fall back to time marching")
    try:  # harmonic balance did not converge: the marching steady state
        sol = periodic_steady_state(v, Sine(amplitude, f), rig="stiffness", options=options, warn=False)
    except SimulationError as exc:
        raise reraise_out_of_range(exc, f"amplitude {amplitude * 1e3:.4g} mm at {f:.4g} Hz",
                                   "reduce the amplitude") from None
    r = sol.result
    return {"z": r.z, "force": r.force, "ps": r.ps, "pr": r.pr, "mass_flow": r.mass_flow}, "march"


def _k_eq(v, f, amplitude, options):
    """``(k_eq [N/m] complex, the period's arrays, method)`` at ``f`` [Hz]."""
    from ..solvers.steady import first_harmonic

    per, method = _periodic(v, f, amplitude, options)
    z1 = first_harmonic(per["z"] - np.mean(per["z"]))
    return complex(-first_harmonic(per["force"]) / z1), per, method


def _spring_block(lm):
    """The linear spring's state space from travel z to -F: ``(As, Bs, B1s, Cs, Ds, D1s)``, 2-D
    arrays, ``dq/dt = As q + Bs z + B1s dz/dt``, ``-F = Cs q + Ds z + D1s dz/dt`` (the input rate:
    a damper's), from a :class:`~airspring.model.linear.LinearModel` or a stiffness-rig
    :class:`~airspring.model.linearize.LinearSystem`."""
    from ..model.linearize import LinearSystem

    if isinstance(lm, LinearSystem):
        As, Bs, Cs, Ds = lm.A, lm.B, lm.C[:1], lm.D[:1]
        B1s = np.zeros_like(np.asarray(Bs, float)) if lm.B1 is None else lm.B1
        D1s = lm._d1(0)
    else:
        As, Bs, Cs, Ds = lm.state_space("stiffness")
        B1s, D1s = np.zeros_like(np.asarray(Bs, float)), 0.0
    As, Bs, B1s, Cs, Ds, D1s = (np.atleast_2d(np.asarray(m, float)) for m in (As, Bs, B1s, Cs, Ds, D1s))
    nq = As.shape[0] if As.size else 0
    return (As.reshape(nq, nq), Bs.reshape(nq, 1), B1s.reshape(nq, 1), Cs.reshape(1, nq), Ds.reshape(1, 1),
            D1s.reshape(1, 1))


def _k_lin(block, s: complex) -> complex:
    """The linear spring's k(s) = -F/Z [N/m] at a complex s [1/s]."""
    As, Bs, B1s, Cs, Ds, D1s = block
    direct = complex(Ds[0, 0] + s * D1s[0, 0])
    if not As.shape[0]:
        return direct
    return complex((Cs @ np.linalg.solve(s * np.eye(As.shape[0]) - As, Bs + s * B1s))[0, 0]) + direct


def _scaled_body_pole(block, M: float, c: complex) -> complex | None:
    """The body pole of a mass M on the spring ``c k(s)``: states ``[x, v, q]``,
    ``M dv/dt = -c (Cs q + Ds x + D1s v)``, ``dq/dt = As q + Bs x + B1s v`` (complex when c is)."""
    from ..model.linearize import body_pole

    As, Bs, B1s, Cs, Ds, D1s = block
    nq = As.shape[0]
    A = np.zeros((2 + nq, 2 + nq), complex)
    A[0, 1] = 1.0
    A[1, 0] = -c * Ds[0, 0] / M
    A[1, 1] = -c * D1s[0, 0] / M
    A[1, 2:] = -c * Cs[0] / M
    A[2:, 0] = Bs[:, 0]
    A[2:, 1] = B1s[:, 0]
    A[2:, 2:] = As
    return body_pole(A, ("x", "v") + tuple(f"spring.{k}" for k in range(nq)))


def equivalent_linearization(suspension: Suspension, amplitude: float, frequency: float | None = None,
                             *, options=None, tolerance: float = 1e-4, max_iterations: int = 12,
                             unit: bool = False, validity: list | None = None) -> list[dict]:
    """The equivalent linearization of every pipe of ``suspension`` at the spring's travel amplitude.

    Parameters
    ----------
    suspension : Suspension
        One or several pipes (or a closed spring). The air spring alone is linearized (a quarter
        car's wheel, damper, stops and valve are left out).
    amplitude : float
        The spring height's amplitude a [m] on the stiffness rig.
    frequency : float, optional
        [Hz]. Default: with a mass the equivalent natural frequency itself (the fixed point
        ``f = sqrt(K_eq(f)/M)/(2 pi)``); without one the frequency of the linear stiffness's
        largest loss angle.
    options : SteadyStateOptions, optional
        Of the periodic steady state (method "auto": harmonic balance, else time marching).
    tolerance : float
        Relative tolerance of the fixed point in f [-].
    max_iterations : int
        Steady states computed at most for the fixed point.
    unit : bool
        False (default): the air spring alone. True: the spring unit between base and mass, the
        air spring with every force element beside it (damper, stops, any force law the model
        core runs; not a quarter car's wheel or levelling valve), its linear k(s) from the core's
        linearization of the stiffness rig (:func:`~airspring.model.linearize.linearize`, with
        the damper's input rate); as a -> 0 the body mode is that of the unit's linearization on
        the mass.
    validity : list, optional
        Given, the validity notes of each pipe's final steady state are appended to it
        (:func:`~airspring.diagnostics.validity.validity_notes`: its pipe flow's Reynolds and Mach
        numbers against the flow law's assumptions, its Helmholtz mode, the stroke), named by the
        amplitude and frequency.

    Returns
    -------
    list of dict
        Per pipe (:data:`EQUIVALENT_KEYS`): ``pipe``, ``amplitude`` [m], ``frequency`` [Hz],
        ``K_eq`` [N/m], ``C_eq`` [N s/m], ``loss_angle_deg`` [deg] (of k_eq), with a mass ``f_n``
        [Hz], ``damping_ratio`` [-] and ``transmissibility_at_f_n`` [-] (else None), ``method``
        (of the steady state at the final frequency), and the pipe's equivalent conductance:
        ``conductance`` (|G_eq| [kg/(s Pa)]), ``phase_deg``, ``linear_conductance`` (|G_lin|),
        ``linear_phase_deg``, ``ratio`` (|G_eq| / |G_lin| [-]), ``pressure_amplitude`` (the first
        harmonic of P_s - P_r [Pa]); the pipe's keys None for a closed spring.
    """
    from ..model.linearize import signal_rows
    from ..model.linear_quarter_car import air_spring_only
    from ..model.linear import LinearModel
    from ..model.linearize import damp, linearize, mode_frequency
    from ..solvers.steady import first_harmonic

    if not amplitude > 0:
        raise InputError(f"amplitude = {amplitude!r} m: must be > 0")
    if frequency is not None and not frequency > 0:
        raise InputError(f"frequency = {frequency!r} Hz: must be > 0")
    rows = []
    for v in suspension.variants():
        M = v.mass
        if unit:
            vs = v.replace(wheel=None, levelling=None).without_mass()
            block = _spring_block(linearize(vs, "stiffness"))
        else:
            vs = air_spring_only(v).without_mass()
            block = _spring_block(LinearModel.from_suspension(vs))
        row = dict.fromkeys(EQUIVALENT_KEYS)
        row.update(pipe=v.name, amplitude=float(amplitude))
        if frequency is not None:
            f = float(frequency)
            k, per, method = _k_eq(vs, f, amplitude, options)
        elif M is None:
            f = default_frequency(vs)
            k, per, method = _k_eq(vs, f, amplitude, options)
        else:
            # secant on h(f) = f_n(c(f)) - f from the linear body mode's frequency
            lm = LinearModel.from_suspension(air_spring_only(v))
            f0 = lm.natural_frequency or math.sqrt(lm.K / M) / (2 * math.pi)
            if unit:
                f0 = mode_frequency(_scaled_body_pole(block, M, 1.0)) or f0

            def g(f):
                k, per, method = _k_eq(vs, f, amplitude, options)
                pole = _scaled_body_pole(block, M, k / _k_lin(block, 2j * math.pi * f))
                if not k.real > 0 or pole is None:
                    raise SimulationError(f"pipe {v.name!r}: equivalent stiffness K_eq = {k.real:.6g} N/m at "
                                          f"{f:.4g} Hz, amplitude {amplitude * 1e3:.4g} mm: no equivalent "
                                          "body mode")
                return float(damp(pole)[0]), (k, per, method)

            fa, (ga, got) = f0, g(f0)
            fb = ga
            for _ in range(max_iterations - 1):
                gb, got_b = g(fb)
                got = got_b
                if abs(gb - fb) <= tolerance * fb:
                    break
                ha, hb_ = ga - fa, gb - fb
                fn_ = fb - hb_ * (fb - fa) / (hb_ - ha) if hb_ != ha else gb
                if not fn_ > 0:
                    fn_ = gb
                fa, ga, fb = fb, gb, fn_
            else:
                raise SimulationError(f"pipe {v.name!r}: the equivalent natural frequency at amplitude "
                                      f"{amplitude * 1e3:.4g} mm did not settle within {max_iterations} steady states "
                                      f"(last {fb:.6g} Hz); give --frequency")
            f = fb
            k, per, method = got
        w = 2 * math.pi * f
        row.update(frequency=f, K_eq=k.real, C_eq=k.imag / w, loss_angle_deg=math.degrees(np.angle(k)),
                   method=method)
        if M is not None:
            from ..model.linearize import mode_damping_ratio

            c = k / _k_lin(block, 1j * w)
            pole = _scaled_body_pole(block, M, c)
            row.update(f_n=mode_frequency(pole), damping_ratio=mode_damping_ratio(pole))
            if row["f_n"] is not None and row["damping_ratio"] > 0:
                grid = row["f_n"] * np.linspace(0.5, 1.5, 2001)
                kk = c * np.array([_k_lin(block, 2j * math.pi * x) for x in grid])
                row["peak_transmissibility"] = float(np.max(np.abs(kk / (kk - M * (2 * math.pi * grid) ** 2))))
        if not vs.is_closed:
            dp = first_harmonic(per["ps"] - per["pr"])
            G = complex(first_harmonic(per["mass_flow"]) / dp)
            sys = linearize(vs, "stiffness")
            C, D = signal_rows(vs, sys, ("mass_flow", "ps", "pr"))
            X = np.linalg.solve(1j * w * np.eye(sys.A.shape[0]) - sys.A, sys.B)[:, 0]
            H = C @ X + D
            G_lin = complex(H[0] / (H[1] - H[2]))
            row.update(conductance=abs(G), phase_deg=math.degrees(np.angle(G)), linear_conductance=abs(G_lin),
                       linear_phase_deg=math.degrees(np.angle(G_lin)), ratio=abs(G) / abs(G_lin),
                       pressure_amplitude=abs(dp))
        if validity is not None:
            validity.extend(_period_notes(vs, per, f, amplitude))
        rows.append(row)
    return rows


def _period_notes(v: Suspension, per: dict, f: float, amplitude: float) -> list:
    """The validity notes of a steady state's period ``per`` (:func:`_periodic`) of ``v`` at ``f``
    [Hz], height amplitude [m]: as the frequency responses check theirs."""
    from ..diagnostics.validity import flow_numbers, regime, validity_notes

    if v.is_closed:
        return validity_notes(v.name, v.spring, per["z"], at=f"{amplitude * 1e3:.4g} mm, {f:.4g} Hz")
    re, ma = flow_numbers(v, per["mass_flow"], per["ps"], per["pr"])
    reg = regime(v, per["mass_flow"], per["ps"], per["pr"])
    return validity_notes(v.name, v.spring, per["z"], re, ma, at=f"{amplitude * 1e3:.4g} mm, {f:.4g} Hz",
                          regime=reg, gamma=v.gas.gamma)


def equivalent_conductance(suspension: Suspension, amplitude: float, frequency: float | None = None,
                           *, options=None) -> list[dict]:
    """The equivalent linear conductance of every pipe of ``suspension`` at the spring's travel
    amplitude [m] (the pipe's part of :func:`equivalent_linearization`).

    Returns
    -------
    list of dict
        Per pipe: ``pipe``, ``rig`` (``"stiffness"``), ``frequency`` [Hz], ``amplitude`` [m],
        ``conductance`` (|G_eq| [kg/(s Pa)]), ``phase_deg``, ``linear_conductance`` (|G_lin|),
        ``linear_phase_deg``, ``ratio`` (|G_eq| / |G_lin| [-]), ``pressure_amplitude`` [Pa].
    """
    keys = ("pipe", "frequency", "amplitude", "conductance", "phase_deg", "linear_conductance", "linear_phase_deg",
            "ratio", "pressure_amplitude")
    return [{"rig": "stiffness", **{k: r[k] for k in keys}}
            for r in equivalent_linearization(suspension, amplitude, frequency, options=options)]
