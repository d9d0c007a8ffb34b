"""Rubber force laws beside the air spring (contract: :mod:`.force_law`; registered in :mod:`.force`):
a spring with one to three Maxwell branches (``"maxwell"``) and a fractional-derivative
Kelvin-Voigt element realized by Maxwell branches (``"fractional"``). Sources as in :mod:`.force`.
"""

from __future__ import annotations

import math
from typing import ClassVar

import numpy as np

from ..errors import InputError
from .force_law import ForceEval, ForceLaw, ForceStateEval, compiled_form, first_float
from .registry import Param

__all__ = ["MaxwellRubber", "MaxwellRubber2", "MaxwellRubber3", "fractional_branches", "FractionalRubber"]


class MaxwellRubber(ForceLaw):
    """A rubber element: a spring in parallel with one to three Maxwell branches (a spring k_j in
    series with a damper c_j; the generalized Maxwell or, with one branch, the Zener model).

    ``F_r = k_0 x + sum_j f_j``, ``df_j/dt = k_j v - (k_j / c_j) f_j`` (the branch forces ``f_j``
    the states), ``F_e = -F_r``. Its complex stiffness is
    ``K*(w) = k_0 + sum_j k_j i w tau_j / (1 + i w tau_j)``, ``tau_j = c_j / k_j``
    (:meth:`complex_stiffness`). Keys ``stiffness`` k_0 (default 0), ``branch_stiffness``,
    ``branch_damping`` (the first branch), ``branch_stiffness_2``, ``branch_damping_2``,
    ``branch_stiffness_3``, ``branch_damping_3`` (optional).
    """

    signal = "rubber_force"
    linear = True
    branches: ClassVar[int] = 1
    state_names = ("f1",)
    parameters = {"stiffness": Param("stiffness", 0.0, "the parallel (equilibrium) stiffness k_0"),
                  "branch_stiffness": Param("stiffness", None, "the first Maxwell branch's spring k_1",
                                            limit="stiffness", example="50 kN/m"),
                  "branch_damping": Param("damping", None, "the first Maxwell branch's damper c_1", example="500 N*s/m"),
                  "branch_stiffness_2": Param("stiffness", 0.0, "the second branch's spring (0: none)"),
                  "branch_damping_2": Param("damping", 0.0, "the second branch's damper"),
                  "branch_stiffness_3": Param("stiffness", 0.0, "the third branch's spring (0: none)"),
                  "branch_damping_3": Param("damping", 0.0, "the third branch's damper")}

    @classmethod
    def law_class(cls, element):
        p = dict(element.parameters)
        n = 1 + sum(p.get(f"branch_stiffness_{j}", 0.0) > 0.0 for j in (2, 3))
        return {1: MaxwellRubber, 2: MaxwellRubber2, 3: MaxwellRubber3}[n]

    @classmethod
    def check(cls, params: dict, table: str) -> None:
        for j in ("", "_2", "_3"):
            k, c = params.get(f"branch_stiffness{j}", 0.0), params.get(f"branch_damping{j}", 0.0)
            if k > 0.0 and not c > 0.0:
                raise InputError(f"{table}.branch_damping{j}: a Maxwell branch with branch_stiffness{j} = {k:.6g} N/m "
                                 "needs a damper c > 0 (N*s/m)")
        if params.get("branch_stiffness_3", 0.0) > 0.0 and not params.get("branch_stiffness_2", 0.0) > 0.0:
            raise InputError(f"{table}: give branch_stiffness_2 before branch_stiffness_3")

    def _branches(self):
        sfx = ["", "_2", "_3"][:self.branches]
        return [(getattr(self, f"branch_stiffness{j}"), getattr(self, f"branch_damping{j}")) for j in sfx]

    def force(self, z, zd, q=()):
        x = z - self.rest_height
        F = self.stiffness * x
        for f in q:
            F = F + f
        return ForceEval(-F, -self.stiffness + 0.0 * zd, 0.0 * zd, tuple(-1.0 + 0.0 * zd for _ in q))

    def state_rates(self, z, zd, q):
        zero = 0.0 * zd
        br = self._branches()
        n = len(br)
        rate, d_zd, d_q = [], [], []
        for j, ((k, c), f) in enumerate(zip(br, q)):
            rate.append(k * zd - (k / c) * f)
            d_zd.append(k + zero)
            d_q.append(tuple((-(k / c) + zero) if i == j else zero for i in range(n)))
        return ForceStateEval(tuple(rate), tuple(zero for _ in range(n)), tuple(d_zd), tuple(d_q))

    def state_scales(self, shape=()):
        return np.ones(tuple(shape) + (self.branches,)) * 100.0

    def compiled(self):
        from . import force_kernels as k

        return compiled_form(k.chain_force, k.maxwell_state_rates, self._floats(
            "stiffness", "rest_height", "branch_stiffness", "branch_damping", "branch_stiffness_2", "branch_damping_2",
            "branch_stiffness_3", "branch_damping_3"))

    def complex_stiffness(self, frequency):
        """``K*(w)`` [N/m] (complex) at ``frequency`` [Hz] (design 0): storage + i loss stiffness."""
        w = 2.0 * np.pi * np.asarray(frequency, float)
        K = first_float(self.stiffness) + 0j * w
        for k, c in self._branches():
            k, c = first_float(k), first_float(c)
            tau = c / k
            K = K + k * 1j * w * tau / (1.0 + 1j * w * tau)
        return K

    def tangent(self):
        return first_float(self.stiffness), 0.0


class MaxwellRubber2(MaxwellRubber):
    branches = 2
    state_names = ("f1", "f2")


class MaxwellRubber3(MaxwellRubber):
    branches = 3
    state_names = ("f1", "f2", "f3")


def fractional_branches(alpha: float, band: tuple[float, float], n: int = 12):
    """Maxwell branches ``(weights w_j, relaxation times tau_j [s])`` whose sum
    ``sum_j w_j i w tau_j / (1 + i w tau_j)`` approximates ``(i w / w_ref)^alpha`` for
    ``w_ref = 1`` rad/s over the band ``band`` [Hz] (0 < alpha < 1).

    The relaxation times are spaced evenly in log over the band widened by a factor of 30 on each
    side (``n`` of them); the weights are the non-negative least squares fit (scipy ``nnls``) of the
    real and imaginary parts, relative to ``|(i w)^alpha|``, at 64 frequencies log-spaced over the
    band; the parallel static part ``w_0`` (the limit at w -> 0, a spring) is fitted too and
    returned as ``weights[0]`` with ``tau[0] = inf``. Outside the band the chain is not the
    fractional element (its modulus flattens). With the default 12 branches the chain is within
    1 % of ``(i w)^alpha`` for 0 < alpha <= 0.95 over bands of up to four decades (0.09 % over
    the default 0.1-100 Hz at alpha = 0.5, 0.65 % at 0.95; tests/physics/test_force_laws.py).
    """
    from scipy.optimize import nnls

    f_lo, f_hi = band
    w = 2.0 * np.pi * np.geomspace(f_lo, f_hi, 64)
    tau = 1.0 / (2.0 * np.pi * np.geomspace(f_lo / 30.0, f_hi * 30.0, n))
    target = (1j * w) ** alpha
    scale = np.abs(target)
    cols = [np.ones_like(w) + 0j] + [1j * w * t / (1.0 + 1j * w * t) for t in tau]
    A = np.array([np.concatenate([(c / scale).real, (c / scale).imag]) for c in cols]).T
    b = np.concatenate([(target / scale).real, (target / scale).imag])
    x, _ = nnls(A, b, maxiter=50 * A.shape[1])
    return x, np.concatenate([[np.inf], tau])


class FractionalRubber(ForceLaw):
    """A fractional-derivative Kelvin-Voigt rubber element (Bagley and Torvik 1985):

    ``F_r = k x + k_f (D / w_ref)^alpha x``, complex stiffness ``K*(w) = k + k_f (i w / w_ref)^alpha``
    (:meth:`exact_complex_stiffness`), ``F_e = -F_r``; ``D^alpha`` the Riemann-Liouville
    derivative of order alpha (0 < alpha < 1), ``w_ref = 2 pi f_ref``.

    It is realized by a chain of :data:`BRANCHES` Maxwell branches (:func:`fractional_branches`)
    fitted to ``(i w / w_ref)^alpha`` over the band ``band_low`` to ``band_high`` [Hz], so that
    every engine runs it as ordinary states; its modulus is within 1 % of the closed form inside
    the band (tested) and not the fractional element's outside it.

    Keys: ``stiffness`` k [N/m], ``fractional_stiffness`` k_f [N/m] (the fractional part's
    stiffness magnitude at f_ref), ``order`` alpha, ``reference_frequency`` f_ref [Hz] (default
    1 Hz), ``band_low``, ``band_high`` [Hz] (default 0.1 and 100 Hz).
    """

    BRANCHES: ClassVar[int] = 12
    signal = "rubber_force"
    linear = True
    state_names = tuple(f"f{j + 1}" for j in range(12))
    parameters = {"stiffness": Param("stiffness", 0.0, "the parallel stiffness k"),
                  "fractional_stiffness": Param("stiffness", None, "the fractional part's stiffness k_f at f_ref",
                                                limit="stiffness", example="20 kN/m"),
                  "order": Param("dimensionless", None, "the derivative's order alpha (0 < alpha < 1)",
                                 example="0.3"),
                  "reference_frequency": Param("frequency", 1.0, "the reference frequency f_ref"),
                  "band_low": Param("frequency", 0.1, "the lowest frequency of the fitted band"),
                  "band_high": Param("frequency", 100.0, "the highest frequency of the fitted band")}

    @classmethod
    def check(cls, params: dict, table: str) -> None:
        a = params.get("order")
        if a is not None and not 0.0 < a < 1.0:
            raise InputError(f"{table}.order = {a:.6g}: the derivative's order alpha must be between 0 and 1 "
                             "(0: a spring, 1: a damper)")
        lo, hi = params.get("band_low", 0.1), params.get("band_high", 100.0)
        if not 0.0 < lo < hi:
            raise InputError(f"{table}.band_low = {lo:.6g} Hz, band_high = {hi:.6g} Hz: need 0 < band_low < band_high")

    @classmethod
    def from_element(cls, element, suspension):
        law = super().from_element(element, suspension)
        wref = 2.0 * math.pi * law.reference_frequency
        wts, tau = fractional_branches(law.order, (law.band_low, law.band_high), cls.BRANCHES)
        # (i w / w_ref)^a = w_ref^-a (i w)^a: branch j a spring k_f w_ref^-a w_j, time tau_j
        scale = law.fractional_stiffness * wref ** (-law.order)
        object.__setattr__(law, "static", float(law.stiffness + scale * wts[0]))
        for j in range(cls.BRANCHES):
            object.__setattr__(law, f"k{j}", float(scale * wts[j + 1]))
            object.__setattr__(law, f"r{j}", float(1.0 / tau[j + 1]))  # 1/tau_j [1/s]
        return law

    def force(self, z, zd, q=()):
        F = self.static * (z - self.rest_height)
        for f in q:
            F = F + f
        return ForceEval(-F, -self.static + 0.0 * zd, 0.0 * zd, tuple(-1.0 + 0.0 * zd for _ in q))

    def state_rates(self, z, zd, q):
        zero = 0.0 * zd
        n = self.BRANCHES
        rate, d_zd, d_q = [], [], []
        for j in range(n):
            k, r = getattr(self, f"k{j}"), getattr(self, f"r{j}")
            rate.append(k * zd - r * q[j])
            d_zd.append(k + zero)
            d_q.append(tuple((-r + zero) if i == j else zero for i in range(n)))
        return ForceStateEval(tuple(rate), tuple(zero for _ in range(n)), tuple(d_zd), tuple(d_q))

    def state_scales(self, shape=()):
        return np.ones(tuple(shape) + (self.BRANCHES,)) * 100.0

    def compiled(self):
        from . import force_kernels as k

        n = self.BRANCHES
        return compiled_form(k.chain_force, k.fractional_state_rates, self._floats(
            "static", "rest_height", *(f"k{j}" for j in range(n)), *(f"r{j}" for j in range(n))))

    def complex_stiffness(self, frequency):
        """The realized chain's ``K*(w)`` [N/m] at ``frequency`` [Hz] (design 0)."""
        w = 2.0 * np.pi * np.asarray(frequency, float)
        K = first_float(self.static) + 0j * w
        for j in range(self.BRANCHES):
            k, r = first_float(getattr(self, f"k{j}")), first_float(getattr(self, f"r{j}"))
            K = K + k * 1j * w / (r + 1j * w)
        return K

    def exact_complex_stiffness(self, frequency):
        """The fractional element's closed form ``k + k_f (i w / w_ref)^alpha`` [N/m]."""
        w = 2.0 * np.pi * np.asarray(frequency, float)
        wref = 2.0 * np.pi * first_float(self.reference_frequency)
        return first_float(self.stiffness) + first_float(self.fractional_stiffness) * (1j * w / wref) ** first_float(self.order)

    def tangent(self):
        return first_float(self.static), 0.0


