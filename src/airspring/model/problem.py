"""The problem an engine solves: designs on a rig, their model built once.

A :class:`Problem` holds the designs (single-pipe suspensions or closed springs, each with its
laws and force elements) and the rig (:mod:`airspring.model.rigs`), and builds the model core
(:class:`~airspring.model.core.Model`) once per group of designs that share a structure
(:func:`~airspring.model.core.group_by_structure`), on first use. The engines
(:func:`~airspring.solvers.steady.steady_states`, :func:`~airspring.solvers.harmonic.harmonic_balance`,
:class:`~airspring.solvers.simulate.NonlinearModel` and so :func:`~airspring.solvers.simulate.simulate`)
take one in place of ``(list[Suspension], rig)`` and ask it for the model of the designs they
solve (:meth:`Problem.core`); a part of a problem (:meth:`Problem.select`) shares its built models,
so that one analysis builds each model once however its engines cut the work.
"""

from __future__ import annotations

import numpy as np

from ..errors import InputError
from .core import Model, group_by_structure
from .rigs import Rig, rig_class

__all__ = ["Problem", "as_problem"]


class Problem:
    """Designs on a rig, with their model cores built once.

    Parameters
    ----------
    suspensions : Suspension or sequence of Suspension
        Single-pipe suspensions (or closed springs), as the rig drives them (see
        :meth:`Rig.on_rig`); designs of different structure are allowed (a model per structure).
    rig : str or Rig subclass
        ``"mass"``, ``"stiffness"``, ``"quarter"`` or a :class:`~airspring.model.rigs.Rig` subclass.

    Attributes
    ----------
    suspensions : list of Suspension
    rig : type of Rig
    builds : int
        Model cores built so far for this problem and its parts (each structure once).
    """

    def __init__(self, suspensions, rig: "str | type[Rig]" = "mass") -> None:
        if not isinstance(suspensions, (list, tuple)):
            suspensions = [suspensions]
        self.suspensions = list(suspensions)
        self.rig = rig_class(rig)
        self._root, self._index = self, np.arange(len(self.suspensions))
        self._where: list | None = None  # per design: (its group, its position in the group's model)
        self._models: dict = {}  # group -> Model (or a callable building it)
        self.builds = 0

    @classmethod
    def from_model(cls, model: Model) -> "Problem":
        """The problem of an already built model core (its designs and rig; no build)."""
        new = cls(model.suspensions, type(model.rig))
        new._where = [(0, k) for k in range(model.B)]
        new._models = {0: model}
        return new

    def __len__(self) -> int:
        return len(self.suspensions)

    def select(self, indices) -> "Problem":
        """The designs ``indices`` (repeats allowed) as a problem sharing this one's built models."""
        indices = np.asarray(indices, int).reshape(-1)
        new = object.__new__(Problem)
        new.suspensions = [self.suspensions[i] for i in indices]
        new.rig, new._root, new._index = self.rig, self._root, self._index[indices]
        return new

    def groups(self) -> list[list[int]]:
        """Indices of the designs grouped by structure (each group one model)."""
        return group_by_structure(self.suspensions, self.rig)

    def core(self, indices=None) -> Model:
        """The model core of the designs ``indices`` (default all; one structure; repeats
        allowed), taken from its group's model, which is built on first use."""
        root = self._root
        root._locate()
        idx = self._index if indices is None else self._index[np.asarray(indices, int).reshape(-1)]
        where = [root._where[i] for i in idx]
        group = {g for g, _ in where}
        if len(group) != 1:
            raise InputError(f"{len(idx)} designs of {len(group)} structures: a model core has one structure "
                             "(select the designs of one group, Problem.groups)")
        g = group.pop()
        model = root._models[g]
        if not isinstance(model, Model):
            model = root._models[g] = Model(model, root.rig)
            root.builds += 1
        pos = np.array([k for _, k in where], int)
        if pos.size == model.B and np.array_equal(pos, np.arange(model.B)):
            return model
        return model.take(pos)

    def single(self) -> tuple:
        """(suspension, model core) of a one-design problem."""
        if len(self.suspensions) != 1:
            raise InputError(f"a problem of {len(self.suspensions)} designs where one is needed "
                             "(select one, Problem.select)")
        return self.suspensions[0], self.core()

    def _locate(self) -> None:
        """Assign each design its group and its position in the group's model (the distinct
        design objects of a group, in order of appearance)."""
        if self._where is not None:
            return
        self._where = [None] * len(self.suspensions)
        for g, idx in enumerate(group_by_structure(self.suspensions, self.rig)):
            first: dict[int, int] = {}
            for i in idx:
                self._where[i] = (g, first.setdefault(id(self.suspensions[i]), len(first)))
            self._models[g] = list({id(self.suspensions[i]): self.suspensions[i] for i in idx}.values())


def as_problem(x, rig: "str | type[Rig] | None" = "mass") -> Problem:
    """A :class:`Problem` from a problem (as is), a built :class:`~airspring.model.core.Model`
    (its designs and rig), or a suspension or list of suspensions on ``rig``."""
    if isinstance(x, Problem):
        return x
    if isinstance(x, Model):
        return Problem.from_model(x)
    if rig is None:
        raise InputError("rig = None: a list of suspensions needs its rig (\"mass\", \"stiffness\", \"quarter\" "
                         "or a Rig subclass), or pass a Problem")
    return Problem(x, rig)
