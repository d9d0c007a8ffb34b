# Case 7 at the same accuracy: the per-frequency loop of bench.py with looser settings (settling
# until the slowest mode has decayed by e^-5, Radau rtol 1e-5), on the points case 7 samples,
# scaled to all 60 by the periods marched (and by count). Run: PYTHONPATH=src python benchmarks/case7_loose_loop.py
import sys, time, math, numpy as np
sys.path.insert(0, "benchmarks")
import bench, airspring as air
from airspring.paper.beyond import _variant
from airspring.solvers.simulate import NonlinearModel
from airspring.signals.excitation import Sine
from airspring.solvers.steady import first_harmonic
from scipy.integrate import solve_ivp
susp = _variant("nieto2008-rig", "pipe_heat"); a = 5e-3
fall = np.geomspace(0.1, 25.0, 30); sub = [0, 15]
variants = [v.without_mass() for v in susp.variants()]
ref = bench.reference(susp, fall[sub], a, "stiffness")
decay, rtol = 5.0, 1e-5
def sigma_of(v):
    A = air.LinearModel.from_suspension(v).state_space("stiffness")[0]
    return float(np.min(np.abs(np.linalg.eigvals(A).real)))
tot, per_sampled, errs = 0.0, 0, []
periods_all = 0
for i, v in enumerate(variants):
    sg = sigma_of(v)
    periods_all += sum(max(5, math.ceil(decay / sg * f)) + 1 for f in fall)
    for j, f in zip(sub, fall[sub]):
        model = NonlinearModel(v, "stiffness"); T = 1 / f
        n = max(5, math.ceil(decay / sg * f)); exc = Sine(a, f)
        t0 = time.perf_counter()
        sol = solve_ivp(lambda t, u: model.rhs(t, u, float(exc(t))), (0, (n + 1) * T), model.equilibrium(), method="Radau",
                        rtol=rtol, atol=rtol * 1e-2 * model.scales(), max_step=T / 40,
                        jac=lambda t, u: model.jac(t, u, float(exc(t))), t_eval=n * T + np.arange(256) * T / 256)
        dt = time.perf_counter() - t0; tot += dt; per_sampled += n + 1
        out = model.outputs(sol.t, sol.y, exc); k = -first_harmonic(out["force"]) / first_harmonic(out["z"])
        r = ref[i, sub.index(j)]
        e = abs(abs(k) / abs(r) - 1); ph = abs(np.degrees(np.angle(k / r))); errs.append((e, ph))
        print(f"pipe {i} f {f:.3g} Hz: {dt:.2f} s, {n} periods, error {e:.2e} modulus, {ph:.2e} deg", flush=True)
print(f"sampled {tot:.1f} s over {per_sampled} periods; all 60 points {periods_all} periods: scaled {tot * periods_all / per_sampled:.0f} s; by count {tot * 60 / 4:.0f} s; max error {max(e for e, _ in errs):.2e}, {max(p for _, p in errs):.2e} deg")
