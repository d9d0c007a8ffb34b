"""Harmonic balance with a hysteresis operator (alternating frequency-time on a rate-independent
law, :mod:`airspring.physics.hysteresis`): the law's states leave the collocation unknowns.

:func:`operator_core` puts each force law that declares an operator (:attr:`ForceLaw.hysteresis`:
Berg's friction) in the model core as that operator, a stateless law whose memory of the last
reversal is a parameter per collocation point. At every residual :func:`prepare` takes the
height's samples over the period (a trigonometric polynomial of the unknowns), runs the
operator's periodic state on them (:meth:`HysteresisLaw.periodic`: the reversals at the exact
zeros of ``dz/dt``, the periodic reversal forces) and gives every point its memory, so the core
evaluates at each point exactly the force of the periodic loop and its slope ``dF/dz`` there (the
points' own Jacobians). The memory's dependence on the path (the reversal heights and forces, by
the envelope theorem a low-rank term ``dF_k/dz_j = sum_r C_kr L_rj``: :class:`PeriodicLoop`) is
added to the dense Jacobian and to the matrix-free products (:class:`PointJacobian`), so Newton
keeps its quadratic convergence.
"""

from __future__ import annotations

import numpy as np

from ..errors import InputError
from ..physics.hysteresis import HysteresisLaw, interpolation_weights

__all__ = ["operator_core", "has_operator", "PointJacobian", "prepare", "add_dense", "add_product",
           "regularized_notes"]


def has_operator(core) -> bool:
    """Whether a force law of ``core`` declares a hysteresis operator."""
    return any(getattr(type(law), "hysteresis", None) is not None for law in core.elements.laws)


def operator_core(core):
    """``core`` (a :class:`~airspring.model.core.Model`) with every force law that declares a
    hysteresis operator replaced by it (its states dropped from the layout); ``core`` itself if
    none does."""
    if not has_operator(core):
        return core
    for slot, law, k in zip(core.elements.slots, core.elements.laws, core.elements.springs):
        if k and getattr(type(law), "hysteresis", None) is not None:  # its operator takes the first spring's height
            raise InputError(f"force law {type(law).name!r} of {slot}: its hysteresis operator (harmonic balance, the "
                             "exact march) follows the first spring's height only; on a further spring march it "
                             "with its regularized states")
    new = core.take(np.arange(core.B))
    els = new.elements.take(np.arange(core.B))
    els.laws = [law if getattr(type(law), "hysteresis", None) is None else type(law).hysteresis.from_law(law)
                for law in els.laws]
    new.elements = els
    new.layout = new._layout()
    return new


def regularized_notes(suspension, at: str):
    """The note of a steady state of ``suspension`` at ``at`` that harmonic balance with its
    hysteresis operators did not resolve and time marching solved with the laws' regularized
    states (:class:`~airspring.diagnostics.validity.ValidityNote` kind ``regularized_march``;
    its value: the largest regularization relative to its law's scale, Berg's ``delta / x_2``)."""
    from ..diagnostics.validity import ValidityNote
    from ..model.force_elements import element_laws

    laws = [(slot, cls.from_element(el, suspension)) for slot, cls, el in element_laws(suspension)
            if getattr(cls, "hysteresis", None) is not None]
    rel = max([float(np.asarray(law._delta() / law.half_displacement).reshape(-1)[0])
               for _, law in laws if hasattr(law, "_delta")] or [0.0])
    detail = " and ".join(f"law {type(law).name!r} of [spring.{slot}]" for slot, law in laws)
    return ValidityNote("regularized_march", rel, 0.0, suspension.name, at, detail=detail)


def operator_slots(core) -> list[int]:
    """Indices of ``core``'s force laws that are hysteresis operators."""
    return [k for k, law in enumerate(core.elements.laws) if isinstance(law, HysteresisLaw)]


class PointJacobian:
    """The reduced point Jacobians (B, N, m_red, m) of a collocation residual and the operators'
    low-rank terms, indexed together by problem (what :meth:`Collocation.jvp` takes)."""

    def __init__(self, blocks, terms):
        self.blocks, self.terms = blocks, terms

    def __getitem__(self, idx):
        return PointJacobian(self.blocks[idx], [tuple(t[idx] for t in term) for term in self.terms])

    def mean(self, axis):
        return self.blocks.mean(axis=axis)

    @property
    def shape(self):
        return self.blocks.shape


def prepare(p, core, U, e, B: int, N: int, jacobian: bool):
    """Set each operator's memory in ``core`` (the collocation's core repeated over the B N
    points) from the periodic state on the heights of the states ``U`` (B, N, n) at inputs ``e``
    (B, N); with ``jacobian`` the low-rank terms ``(beta, C, L, a)`` per operator: ``beta`` (B,
    m_red, N) the kept equations' rates per unit of resisting force, ``C`` (B, N, R) and ``L``
    (B, R, N) the coupling and interpolation weights, ``a`` (B, m) the height's derivative by
    the components."""
    n = U.shape[-1]
    z = np.broadcast_to(core.height(U.reshape(B * N, n), e.reshape(B * N)), (B * N,)).reshape(B, N)
    terms = []
    for k in p.hyst:
        base = p.core.elements.laws[k]
        law = base if B == p.B else base.take(np.arange(B))
        loop = law.periodic(z, jacobian=jacobian)
        core.elements.laws[k].set_memory(tuple(np.ascontiguousarray(m).reshape(B * N) for m in loop.memory))
        if jacobian:
            terms.append((_beta(p, core, U, e, B, N), loop.coupling, interpolation_weights(loop.phases, N),
                          _height_gradient(p, B)))
    return terms


def _beta(p, core, U, e, B, N):
    """``d(rates)/dF_f`` projected on the kept equations, (B, m_red, N): the element's force
    ``F_e = -F_f`` enters the rig's rates linearly (:meth:`Rig.rates`' ``d/dforce``)."""
    n = U.shape[-1]
    L = core.layout.rig
    ur = [U.reshape(B * N, n)[:, j] for j in range(L.start, L.stop)]
    d_force = core.rig.rates(ur, e.reshape(B * N), 0.0 * e.reshape(B * N))[2]
    g = np.zeros((B * N, n))
    for j, v in enumerate(d_force):
        g[:, L.start + j] = -np.broadcast_to(v, (B * N,))
    # the residual is D W - rates . Lt: its change with F_f is -(d rates/dF_f) . Lt
    return -(g.reshape(B, N, n) @ p.Lt[:B]).transpose(0, 2, 1)


def _height_gradient(p, B):
    """``dz/dW`` (B, m): the height's derivative by the components of the unknowns (the rigs'
    heights are linear in their states)."""
    L = p.core.layout.rig
    nr = L.stop - L.start
    grad = p.core.rig.height([np.zeros(p.B) for _ in range(nr)], np.zeros(p.B))[1]
    g = np.zeros((p.B, p.n))
    for j, v in grad.items():
        g[:, L.start + j] = v
    return np.einsum("bmn,bn->bm", p.Sq, g)[:B]


def _through(terms, dz):
    """The operators' low-rank change of the force, ``C (L dz)``, summed as ``beta`` weighs it:
    (B, m_red, N)."""
    out = 0.0
    for beta, C, L, _ in terms:
        out = out + beta * np.einsum("bnr,br->bn", C, np.einsum("brn,bn->br", L, dz))[:, None, :]
    return out


def add_product(terms, W, out) -> None:
    """Add the low-rank terms' product with the components ``W`` (B, m, N) to ``out`` (B, m_red, N)."""
    for term in terms:
        a = term[3]
        out += _through([term], np.einsum("bm,bmn->bn", a, W))


def add_dense(p, terms, J, N: int, D) -> None:
    """Add the low-rank terms to the dense collocation Jacobian ``J`` (B, m_red, N, m_red, N);
    ``D`` the spectral differentiation matrix (a rig velocity is ``alpha D`` of its position)."""
    B, mr = J.shape[0], p.m_red
    for beta, C, L, a in terms:
        G = np.zeros((B, N, mr, N))  # dz_i / dY
        idx = np.arange(N)
        for c, comp in enumerate(p.keep):
            G[:, idx, c, idx] += a[:, comp, None]
        for (x, v), alpha in zip(p.pairs, p.alpha):
            G[:, :, p.keep.index(x), :] += (a[:, v] * alpha[:B])[:, None, None] * D
        CLG = (C @ L) @ G.reshape(B, N, mr * N)  # (B, N, mr N)
        J.reshape(B, mr, N, mr * N)[...] += beta[..., None] * CLG[:, None]
