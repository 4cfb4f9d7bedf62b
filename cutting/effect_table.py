r"""Effect tables: what each effect means to one engine, declared once.

The registry (:mod:`cutting.effects`) says which effects exist and which parameters a scene may
give them. Each engine keeps one :class:`EffectTable` of :class:`Row` — per effect, the arrays it
allocates, the parameters it reads, the kernels it adds to the step, the arrays it checkpoints,
the energy terms it books and the functions it adds at named phases of the step. The engine
derives everything else from the rows of the effects a scene switches on:

- allocation (:meth:`EffectTable.allocate`): every array of every row, zero-filled, for the rows
  selected; ``None`` for the arrays of the rows that are off (numba compiles the kernels with
  those branches pruned);
- ``kernels`` of the summary (:meth:`Selection.kernels`): the selected rows' kernel names, in the
  engine's step order;
- the checkpoint (:meth:`Selection.checkpoint`): the arrays the selected rows name as state;
- the energy terms (:meth:`Selection.energies`): each term the sum of the arrays (or the value
  of the functions) the selected rows book under it, each array counted once;
- the calls of the step (:meth:`Selection.hooks`): the functions rows attach to a phase, in row
  order.

A row with ``effect=None`` is always on (the engine's core); a row with ``when`` is on only
where ``when(engine)`` is true as well (e.g. contact arrays only when there is a tool). Array
shapes are tuples of ints and size symbols (``"n"`` particles; ``"nc"`` cells, ``"nq"``
quadrature points, ``"nn"`` nodes) resolved by the engine's ``sizes``.

Adding an effect: a registry entry (:func:`cutting.effects.register` or a line in
``REGISTRY``), its kernel, and one row per engine that has it (``TABLE.register(Row(...))``
or a line in the engine's table) — see CONTRIBUTING.md.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from dataclasses import dataclass
from types import MappingProxyType

import numpy as np

_EMPTY = MappingProxyType({})


@dataclass(frozen=True)
class Row:
    """One effect in one engine (see the module docstring).

    ``arrays``: name → (shape, dtype) allocated zero-filled; ``params``: parameter names the
    engine reads from the effect's table; ``kernels``: names of the compiled phases it adds (a
    callable ``f(engine) -> tuple`` when they depend on the set-up); ``checkpoint``: names of
    engine attributes that are state; ``energies``: energy term → array name (summed) or
    ``f(engine) -> float``; ``hooks``: phase → ``f(engine, dt)`` called at that phase of each
    step; ``when``: ``f(engine) -> bool``, an extra condition for the row to be on.
    """

    effect: str | None
    arrays: Mapping[str, tuple] = _EMPTY
    params: tuple[str, ...] = ()
    kernels: tuple[str, ...] | Callable = ()
    checkpoint: tuple[str, ...] = ()
    energies: Mapping[str, str | Callable] = _EMPTY
    hooks: Mapping[str, Callable] = _EMPTY
    when: Callable | None = None
    setup: Callable | None = None


@dataclass
class Selection:
    """The rows one engine instance runs, in table order (its core rows and those of the effects
    switched on)."""

    rows: list[Row]
    order: tuple[str, ...]

    def kernels(self, engine) -> list[str]:
        """Kernel names of the selected rows in the engine's step order (``order``)."""
        names: set[str] = set()
        for r in self.rows:
            names.update(r.kernels(engine) if callable(r.kernels) else r.kernels)
        unknown = names - set(self.order)
        if unknown:
            raise ValueError(f"kernels {sorted(unknown)} have no place in the step order")
        return [k for k in self.order if k in names]

    def checkpoint(self) -> list[str]:
        out: list[str] = []
        for r in self.rows:
            out += [k for k in r.checkpoint if k not in out]
        return out

    def hooks(self, phase: str) -> list[Callable]:
        return [r.hooks[phase] for r in self.rows if phase in r.hooks]

    def energies(self, engine, terms) -> dict[str, float]:
        """Each term in ``terms``: the sum over the rows booking it (arrays summed once)."""
        out = {t: 0.0 for t in terms}
        seen: set[str] = set()
        for r in self.rows:
            for term, src in r.energies.items():
                if callable(src):
                    out[term] += float(src(engine))
                elif src not in seen:
                    seen.add(src)
                    out[term] += float(np.sum(getattr(engine, src)))
        return out

    def setup(self, engine, effects: dict) -> None:
        """Call each selected row's ``setup`` with the parameters the row declares (its
        ``params``, taken from its effect's resolved table): a set-up that reads a parameter
        its row does not declare fails, so the declaration stays true; one the table leaves
        out takes its registry default."""
        for r in self.rows:
            if r.setup is not None:
                given = effects.get(r.effect, {}) if r.effect else {}
                r.setup(engine, {k: given[k] if k in given else _default(r.effect, k)
                                 for k in r.params})


def _default(effect: str, param: str):
    """The registry default of a parameter left out of an effect's table (an engine built
    directly, not from a scene, may give ``{}``)."""
    from .effects import REGISTRY

    for params in REGISTRY[effect].params.values():
        if param in params:
            return params[param].default
    raise KeyError(f"effect {effect!r} has no parameter {param!r}")


class EffectTable:
    """The effect table of one engine: rows, the step order of its kernels, its phases."""

    def __init__(self, engine: str, rows, *, order, phases=()):
        self.engine = engine
        self.order = tuple(order)
        self._builtin_order = self.order
        self.phases = tuple(phases)
        self._rows: list[Row] = []
        for r in rows:
            self.register(r)

    @property
    def rows(self) -> tuple[Row, ...]:
        return tuple(self._rows)

    def effects(self) -> tuple[str, ...]:
        """Names of the effects this engine has (rows of core and conditions excluded)."""
        return tuple(dict.fromkeys(r.effect for r in self._rows if r.effect is not None))

    def register(self, row: Row, *, kernels_after: str | None = None) -> Row:
        """Add a row (the recipe of CONTRIBUTING.md). Kernel names not yet in the step order
        are placed after ``kernels_after`` (default: before the final time-integration
        kernels). Returns the row."""
        for phase in row.hooks:
            if phase not in self.phases:
                raise ValueError(f"{self.engine}: unknown phase {phase!r} "
                                 f"(phases: {', '.join(self.phases)})")
        new = [] if callable(row.kernels) else [k for k in row.kernels if k not in self.order]
        if new:
            order = list(self.order)
            at = order.index(kernels_after) + 1 if kernels_after else len(order) - 2
            self.order = tuple(order[:at] + new + order[at:])
        self._rows.append(row)
        return row

    def unregister(self, effect: str) -> None:
        """Remove an effect's rows (tests and plug-ins that registered one), and the kernel
        names they brought into the step order that no remaining row names."""
        self._rows = [r for r in self._rows if r.effect != effect]
        named = {k for r in self._rows if not callable(r.kernels) for k in r.kernels}
        self.order = tuple(k for k in self.order if k in self._builtin_order or k in named)

    def select(self, effects: dict, engine) -> Selection:
        """The rows for the effects ``effects`` (``{name: params}``); an effect with no row is
        an error naming it."""
        have = set(self.effects())
        unknown = set(effects) - have
        if unknown:
            raise ValueError(f"the {self.engine} engine has no effect(s) {sorted(unknown)} "
                             f"(known: {', '.join(self.effects())})")
        rows = [r for r in self._rows if (r.effect is None or r.effect in effects)
                and (r.when is None or r.when(engine))]
        return Selection(rows, self.order)

    def allocate(self, sel: Selection, engine, sizes: dict[str, int]) -> None:
        """Set every array of the table on ``engine``: zeros for the selected rows' arrays,
        ``None`` for the others (an array listed by a selected row is never None)."""
        on: dict[str, tuple] = {}
        for r in sel.rows:
            on.update(r.arrays)
        names = []
        for r in self._rows:
            for name in r.arrays:
                if name not in names:
                    names.append(name)
        for name in names:
            if name in on:
                shape, dtype = on[name]
                shape = tuple(sizes[s] if isinstance(s, str) else int(s) for s in shape)
                setattr(engine, name, np.zeros(shape, dtype=dtype))
            else:
                setattr(engine, name, None)
