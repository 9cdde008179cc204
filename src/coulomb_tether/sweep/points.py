"""The points of a sweep: grid x draws, their random values, their batches.

Random values
-------------
Draw ``j`` takes its numbers from ``numpy.random.default_rng(children[j])`` with
``children = numpy.random.SeedSequence(seed).spawn(count)``: the randomised fields,
sorted by key, each take one number in turn. A draw's values depend on the seed and
its index alone, never on the worker that runs it or the order of the batches. The
same draw index carries the same values at every grid point (common random numbers):
differences across the grid are the parameters', not the sampling's.

Batches
-------
Points that differ only in ``initial.*`` share a template scenario and run together
as one lane ensemble (:func:`coulomb_tether.simulate_ensemble`). The grid axes over
other fields are the *outer* axes: each of their combinations is its own template
(and so, when a draw randomises a non-``initial`` field, is each draw). A *block* is
the unit of work and of storage: one combination of the outer axes, every value of the
``initial.*`` axes, and a run of consecutive draws, sized so that a block holds about
``batch`` points. Blocks are rectangular in the dataset, so each is written whole into
chunks of its own.

Validation
----------
Every point's scenario is built through :meth:`Scenario.replace` (the outer values and
non-initial draws) and every point's initial values go through the single-run checks
(:func:`coulomb_tether.scenario.initial_checker`), before any work: the range checks
are the scenario's own, and the error names the spec key and the point.
"""

import math
from dataclasses import dataclass

import numpy as np

from ..errors import ScenarioError


def draw_values(spec):
    """The random values of every draw: ``{key: array (count,)}`` in SI units.

    Parameters
    ----------
    spec : Spec
    """
    if not spec.draws:
        return {}
    children = np.random.SeedSequence(spec.seed).spawn(spec.count)
    out = {d.key: np.empty(spec.count) for d in spec.draws}
    for j, child in enumerate(children):
        rng = np.random.default_rng(child)
        for d in spec.draws:
            out[d.key][j] = getattr(rng, d.distribution)(*d.params)
    return out


def _initial(key):
    return key.startswith("initial.")


@dataclass(frozen=True)
class Block:
    """One unit of work (see the module docstring).

    Attributes
    ----------
    index : int
        Position in :attr:`Plan.blocks` (and in the store's completion record).
    outer : tuple of int
        Index along each outer axis.
    draws : (int, int)
        First and one-past-last draw.
    """

    index: int
    outer: tuple
    draws: tuple


@dataclass(frozen=True)
class Task:
    """What a worker needs to run one block (picklable, self-contained).

    Attributes
    ----------
    block : Block
    shape : tuple of int
        The block's shape in the dataset (1 along each outer axis).
    groups : list of (Scenario, numpy.ndarray, dict)
        Per template: the flat indices of its points in the block and their
        ``{"initial.*": array}`` values.
    settle_dL : float, m
    """

    block: Block
    shape: tuple
    groups: list
    settle_dL: float


class Plan:
    """Every point of a spec, checked, and its blocks.

    Parameters
    ----------
    spec : Spec
    template : Scenario
        The template as loaded (``remove`` and ``[set]`` go with each point's values).

    Raises
    ------
    ScenarioError
        The first point a scenario check refuses, naming the spec key and the point.
    """

    def __init__(self, spec, template):
        from ..scenario import initial_checker

        self.spec, self.template = spec, template
        self.draws = draw_values(spec)
        axes = spec.axes
        self.outer = [i for i, a in enumerate(axes) if not _initial(a.key)]
        self.inner = [i for i, a in enumerate(axes) if _initial(a.key)]
        self._param_draws = [k for k in self.draws if not _initial(k)]
        inner_size = math.prod(len(axes[i].values) for i in self.inner)
        per_block = max(1, spec.batch // max(inner_size, 1))
        outer_shape = tuple(len(axes[i].values) for i in self.outer)
        blocks = []
        for outer in np.ndindex(*outer_shape):
            for d0 in range(0, spec.count, per_block):
                blocks.append(Block(len(blocks), tuple(int(i) for i in outer),
                                    (d0, min(d0 + per_block, spec.count))))
        self.blocks = blocks
        self.chunks = tuple(1 if i in self.outer else len(a.values)
                            for i, a in enumerate(axes)) + (per_block,)
        self._templates = {}
        # every point through the scenario's own checks, before any work
        for outer in np.ndindex(*outer_shape):
            outer = tuple(int(i) for i in outer)
            for j in (range(spec.count) if self._param_draws else (0,)):
                scenario = self._scenario(outer, j)
                check = initial_checker(scenario)
                if check.all_pass(self._initial_arrays(j)):
                    continue            # all at once; one at a time only to name one
                for inner in np.ndindex(*(len(axes[i].values) for i in self.inner)):
                    for jj in (j,) if self._param_draws else range(spec.count):
                        values = self._initial_values(inner, jj)
                        try:
                            check(values)
                        except ScenarioError as exc:
                            raise self._point_error(exc, outer, inner, jj) from None

    @property
    def shape(self):
        return self.spec.shape

    def _scenario(self, outer, j):
        """The template of outer index ``outer`` (and draw ``j`` for parameter draws)."""
        key = (outer, j if self._param_draws else None)
        if key not in self._templates:
            axes = self.spec.axes
            changes = dict(self.spec.changes)
            changes.update({axes[i].key: axes[i].values[k] for i, k in zip(self.outer, outer)})
            changes.update({k: float(self.draws[k][j]) for k in self._param_draws})
            try:
                scenario = self.template.replace(changes, remove=self.spec.remove)
            except ScenarioError as exc:
                raise self._point_error(exc, outer, None, j) from None
            self._templates[key] = scenario
        return self._templates[key]

    def _initial_arrays(self, j):
        """The ``[initial]`` values of every inner point of draw ``j`` (of every draw,
        without parameter draws), as arrays: what :meth:`_initial_values` gives one
        point at a time."""
        axes = self.spec.axes
        shape = tuple(len(axes[i].values) for i in self.inner)
        draws = np.array([j]) if self._param_draws else np.arange(self.spec.count)
        grids = [g.ravel() for g in
                 np.meshgrid(*[np.arange(n) for n in shape], draws, indexing="ij")]
        values = {axes[i].key.partition(".")[2]: np.asarray(axes[i].values, float)[g]
                  for i, g in zip(self.inner, grids)}
        values.update({k.partition(".")[2]: np.asarray(v, float)[grids[-1]]
                       for k, v in self.draws.items() if _initial(k)})
        return values

    def _initial_values(self, inner, j):
        axes = self.spec.axes
        values = {axes[i].key.partition(".")[2]: float(axes[i].values[k])
                  for i, k in zip(self.inner, inner)}
        values.update({k.partition(".")[2]: float(v[j]) for k, v in self.draws.items()
                       if _initial(k)})
        return values

    def _point_error(self, exc, outer, inner, j):
        axes = self.spec.axes
        key = exc.key
        if any(a.key == key for a in axes):
            where = f"grid.{key}"
        elif key in self.spec.changes:
            where = f"set.{key}"
        elif key in self.draws:
            where = f"draws.{key} (draw {j})"
        else:                      # a cross-field check: name the point's coordinates
            coords = [f"{axes[i].key} = {axes[i].values[k]:g}"
                      for i, k in zip(self.outer, outer)]
            if inner is not None:
                coords += [f"{axes[i].key} = {axes[i].values[k]:g}"
                           for i, k in zip(self.inner, inner)]
            if self.draws:
                coords.append(f"draw {j}")
            where = f"{key} (at {', '.join(coords)})" if coords else key
        return ScenarioError(where, exc.reason, exc.value)

    def task(self, block):
        """The :class:`Task` of ``block``."""
        axes = self.spec.axes
        d0, d1 = block.draws
        shape = tuple(1 if i in self.outer else len(a.values)
                      for i, a in enumerate(axes)) + (d1 - d0,)
        groups = {}
        for flat, index in enumerate(np.ndindex(*shape)):
            inner = tuple(index[i] for i in self.inner)
            j = d0 + index[-1]
            scenario = self._scenario(block.outer, j)
            values = self._initial_values(inner, j)
            positions, initial = groups.setdefault(id(scenario), (scenario, [], {}))[1:]
            positions.append(flat)
            for key, v in values.items():
                initial.setdefault(f"initial.{key}", []).append(v)
        return Task(block, shape, [(s, np.asarray(p), {k: np.asarray(v) for k, v in i.items()})
                                   for s, p, i in groups.values()], self.spec.settle_dL)

    def region(self, block):
        """The block's slices in the dataset, by dimension name."""
        axes = self.spec.axes
        region = {}
        for i, a in enumerate(axes):
            region[a.key] = slice(0, len(a.values)) if i in self.inner else \
                slice(block.outer[self.outer.index(i)], block.outer[self.outer.index(i)] + 1)
        region["draw"] = slice(*block.draws)
        return region
