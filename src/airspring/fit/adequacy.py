"""Whether a fit's model can describe its records: tests of the residuals for structure, of the
given noise against the residuals, and of the records for amplitude dependence.

A model that cannot describe a record still finds a best fit, with narrow intervals (the noise
estimated from the residuals absorbs the misfit); these tests say so. Each is one-sided at
:data:`P_LIMIT` per record channel, so a model that describes its records warns rarely (at most
``3 P_LIMIT`` per channel).

* **Residual structure.** Within each channel of at least :data:`MIN_POINTS` residuals, ordered
  by frequency, time or (a loop) phase: the Wald-Wolfowitz runs test of their signs (too few runs: mean
  ``1 + 2 n+ n- / n``, variance ``2 n+ n- (2 n+ n- - n) / (n^2 (n - 1))``; Wald & Wolfowitz 1940)
  the lag-1 autocorrelation ``r1 = sum u_i u_(i+1) / sum u_i^2`` (``r1 sqrt(n)`` is standard
  normal for white residuals; Box & Jenkins, *Time Series Analysis*, sec. 2.1.6), and a robust
  von Neumann ratio ``V = median|u_(i+1) - u_i| / (sqrt 2 median|u_i - median u|)`` (about 1
  for white noise, small for a smooth pattern, insensitive to a few outliers such as a
  resonance the model misplaces; von Neumann 1941), its p from :data:`_DRAWS` seeded draws of
  white noise of the same length. White noise passes all three; a model error is smooth in
  frequency or time and fails them.
* **Given noise.** Where a record gives its noise, the reduced chi-square ``sum (u/sigma)^2 / dof_g``
  (``dof_g = n_g (1 - p/n)``) far above 1 (its chi-square upper tail below :data:`P_LIMIT`).
* **Amplitude dependence.** Two records of the same kind and pipe at amplitudes (or step sizes)
  more than 20 % apart: a linear system gives the same frequency response (and the same step
  response per unit step) at both. Their difference at common frequencies (or times) against its
  own noise, estimated from successive differences (``sigma_d^2 = mean(diff(d)^2) / 2``, von
  Neumann 1941: insensitive to a smooth difference), must be consistent with zero (chi-square).
"""

from __future__ import annotations

import functools
import math

import numpy as np

__all__ = ["adequacy_warnings", "structure_tests", "P_LIMIT", "MIN_POINTS"]

#: One-sided significance of each test [-].
P_LIMIT = 1e-3
#: Fewest residuals of a channel for the structure tests.
MIN_POINTS = 8


#: White-noise draws of the robust von Neumann ratio's null distribution (p resolution 1/_DRAWS).
_DRAWS = 4000


@functools.lru_cache(maxsize=64)
def _von_neumann_null(n: int) -> np.ndarray:
    """The robust von Neumann ratio of :data:`_DRAWS` white-noise series of length ``n``, sorted."""
    x = np.random.default_rng(20081).standard_normal((_DRAWS, n))
    return np.sort(_von_neumann(x))


def _von_neumann(u) -> np.ndarray:
    """``median|diff u| / (sqrt 2 median|u - median u|)`` along the last axis."""
    u = np.asarray(u, float)
    spread = np.median(np.abs(u - np.median(u, axis=-1, keepdims=True)), axis=-1)
    with np.errstate(divide="ignore", invalid="ignore"):
        return np.median(np.abs(np.diff(u, axis=-1)), axis=-1) / (math.sqrt(2.0) * spread)


def _normal_sf(z: float) -> float:
    return 0.5 * math.erfc(z / math.sqrt(2.0))


def structure_tests(u) -> tuple[float, float, float, float]:
    """(p of too few sign runs, p of positive lag-1 autocorrelation, p of a small robust von
    Neumann ratio, r1) of residuals ``u`` in order."""
    u = np.asarray(u, float)
    u = u - np.mean(u) if u.size else u
    n = u.size
    pos, neg = int(np.sum(u > 0)), int(np.sum(u < 0))
    p_runs = 1.0
    if pos and neg:
        signs = np.sign(u[u != 0])
        runs = 1 + int(np.count_nonzero(signs[1:] != signs[:-1]))
        m = signs.size
        mean = 1.0 + 2.0 * pos * neg / m
        var = 2.0 * pos * neg * (2.0 * pos * neg - m) / (m * m * (m - 1.0))
        if var > 0:
            p_runs = _normal_sf((mean - runs) / math.sqrt(var))
    ss = float(u @ u)
    r1 = float(u[:-1] @ u[1:]) / ss if ss > 0 else 0.0
    p_r1 = _normal_sf(r1 * math.sqrt(n))
    v = float(_von_neumann(u))
    p_vn = 1.0
    if math.isfinite(v) and n >= 3:
        null = _von_neumann_null(n)
        p_vn = max(float(np.searchsorted(null, v, side="right")), 1.0) / null.size
    return p_runs, p_r1, p_vn, r1


def _order(record, channel, n):
    from .records import FrequencyRecord, LoopRecord, StepRecord

    if isinstance(record, FrequencyRecord):
        return np.argsort(np.asarray(record.frequency, float), kind="stable")
    if isinstance(record, LoopRecord):
        return np.argsort(np.asarray(record.phase, float), kind="stable")
    if isinstance(record, StepRecord):
        return np.argsort(np.asarray(record.time, float), kind="stable")
    return np.arange(n)


def _suggestion(result) -> str:
    if result.problem.model == "linear":
        return ("the linear model (the zero-amplitude limit of the laws) cannot describe it: fit with --model nonlinear "
                "(the record's amplitude in the file, '# amplitude = 5 mm'), or check the laws (flow law, thermal)")
    return "the model cannot describe it: check the laws (flow law, [gas] thermal) and the record's amplitude"


def adequacy_warnings(result) -> list[str]:
    """The warnings of the tests of the module for a :class:`~airspring.fit.solve.FitResult`."""
    from scipy.stats import chi2

    prob = result.problem
    u = prob.residuals(result.theta[None, :])[0]
    p, n = len(prob.free), prob.n
    structured, noisy = [], []
    for g, ((i, ch), sigma, est) in enumerate(zip(prob.groups, result.sigma, result.estimated)):
        r = u[prob.group_of == g]
        if r.size < MIN_POINTS or not np.all(np.isfinite(r)):
            continue
        label = prob.labels[g]
        r = r[_order(prob.records[i], ch, r.size)]
        p_runs, p_r1, p_vn, r1 = structure_tests(r)
        p_min = min(p_runs, p_r1, p_vn)
        if p_min < P_LIMIT and not getattr(result, "exact", False):
            structured.append(f"{label} (lag-1 autocorrelation {r1:.2f}, p = {p_min:.1e})")
        if not est and sigma > 0:
            dof_g = r.size * (1.0 - p / n)
            stat = float(np.sum((r / sigma) ** 2))
            if dof_g > 0 and chi2.sf(stat, dof_g) < P_LIMIT:
                noisy.append(f"{label} (r.m.s. residual {math.sqrt(stat / r.size):.3g} times the given noise)")
    out = []
    if structured:
        out.append("the residuals are not noise: they follow a pattern along the record in "
                   + "; ".join(structured) + f"; {_suggestion(result)}")
    if noisy:
        out.append("the residuals are larger than the records' given noise in " + "; ".join(noisy)
                   + f"; {_suggestion(result)}")
    out += _amplitude_warnings(result)
    return out


def _amplitude_warnings(result) -> list[str]:
    """Pairs of records of one kind and pipe at amplitudes more than 20 % apart whose responses
    differ beyond their noise (see the module)."""
    from scipy.stats import chi2

    from .records import FrequencyRecord, StepRecord

    recs = result.problem.records
    out = []
    for a in range(len(recs)):
        for b in range(a + 1, len(recs)):
            ra, rb = recs[a], recs[b]
            if type(ra) is not type(rb) or ra.pipe != rb.pipe or getattr(ra, "kind", None) != getattr(rb, "kind", None):
                continue
            if isinstance(ra, FrequencyRecord):
                amp = (ra.amplitude, rb.amplitude)
                if None in amp:
                    continue
                fa, fb = np.log(np.asarray(ra.frequency, float)), np.log(np.asarray(rb.frequency, float))
                oa, ob = np.argsort(fa), np.argsort(fb)
                lo, hi = max(fa.min(), fb.min()), min(fa.max(), fb.max())
                x = fa[oa][(fa[oa] >= lo) & (fa[oa] <= hi)]
                if x.size < MIN_POINTS:
                    continue
                ha, hb = np.asarray(ra.response)[oa], np.asarray(rb.response)[ob]
                ia = np.interp(x, fa[oa], np.log(np.abs(ha))) + 1j * np.interp(x, fa[oa], np.unwrap(np.angle(ha)))
                ib = np.interp(x, fb[ob], np.log(np.abs(hb))) + 1j * np.interp(x, fb[ob], np.unwrap(np.angle(hb)))
                diffs, what, unit = [(ia - ib).real, (ia - ib).imag], "frequency responses", "m"
            elif isinstance(ra, StepRecord):
                amp = (ra.size, rb.size)
                ta, tb = np.asarray(ra.time, float), np.asarray(rb.time, float)
                x = ta[(ta >= max(ta.min(), tb.min())) & (ta <= min(ta.max(), tb.max()))]
                if x.size < MIN_POINTS or not (amp[0] and amp[1]):
                    continue
                diffs = [np.interp(x, ta, np.asarray(ra.x) / amp[0]) - np.interp(x, tb, np.asarray(rb.x) / amp[1])]
                what, unit = "step responses per unit step", "m"
            else:
                continue
            if not (amp[0] > 0 and amp[1] > 0) or max(amp) / min(amp) < 1.2:
                continue
            worst = 1.0
            for d in diffs:
                s2 = float(np.mean(np.diff(d) ** 2)) / 2.0
                if s2 <= 0:
                    continue
                worst = min(worst, float(chi2.sf(float(np.sum(d**2)) / s2, d.size)))
            if worst < P_LIMIT:
                out.append(f"the records {ra.source or a} and {rb.source or b} ({what} at {amp[0] * 1e3:.3g} and "
                           f"{amp[1] * 1e3:.3g} m{unit}) differ beyond their noise (p = {worst:.1e}): the response "
                           "depends on the amplitude"
                           + ("; the linear model cannot describe both: fit with --model nonlinear"
                              if result.problem.model == "linear" else ""))
    return out
