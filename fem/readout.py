"""The read-out and checkpoint of :class:`fem.model.ExplicitModel` (for the run driver,
:mod:`cutting.driver`): its energy terms, and the state a resumed run restores."""

from __future__ import annotations

import numpy as np

from cutting.results import ENERGY_TERMS, balance_error
from cutting.threads import ChosenThreads


class Readout(ChosenThreads):
    """Mixed into :class:`fem.model.ExplicitModel` (reads its state arrays, energies, table)."""

    def energies(self) -> dict:
        """Energy terms [J/m] of the result format at :attr:`energy_time`: the model's own
        bookkeeping (:meth:`Energies.as_row`) plus what the effect table's rows book, and the
        balance error; then the parts of 'other' (contact ``penalty`` energy, ``mass_lost``,
        ``released`` by failing points, ``remesh``: lost in state transfers) and the
        ``internal_work`` of the stress (summary only)."""
        out = self.energy.as_row()
        for k, v in self.table.energies(self, ("external_work", *ENERGY_TERMS)).items():
            out[k] += v
        out["balance_error"] = balance_error(out["external_work"], out)
        e = self.energy
        out.update(penalty=e.penalty, mass_lost=e.mass_lost, released=e.released,
                   remesh=e.remesh, internal_work=e.internal_work)
        return out

    def state_dict(self) -> dict:
        """What a resumed run needs on a model freshly built from the same scene: the table's
        checkpoint arrays, accumulators, energies, time, steps, previous step, external power
        and the energies pending for t_{n+1}."""
        d = {name: np.array(getattr(self, name)) for name in self.table.checkpoint()}
        d["acc"] = np.array(self.acc)
        d.update({f"energy_{k}": v for k, v in vars(self.energy).items()})
        d.update(time=self.time, step_count=self.step_count, dt_prev=self.dt_prev,
                 energy_time=self.energy_time, power=self._power,
                 pending=np.array(self._pending))
        return d

    def load_state(self, d) -> None:
        """Restore :meth:`state_dict` in place (``x`` and ``sig_force`` are views of dolfinx
        arrays); then the contact candidates follow the live cells."""
        for name in self.table.checkpoint():
            getattr(self, name)[...] = d[name]
        self.acc[...] = d["acc"]
        for k in vars(self.energy):
            # a checkpoint written before the remesh term existed had no remesh: 0 exactly
            setattr(self.energy, k, float(d[f"energy_{k}"]) if f"energy_{k}" in d
                    or k != "remesh" else 0.0)
        self.time, self.dt_prev = float(d["time"]), float(d["dt_prev"])
        self.step_count = int(d["step_count"])
        self.energy_time, self._power = float(d["energy_time"]), float(d["power"])
        self._pending = tuple(float(p) for p in d["pending"])
        self.refresh_contact()

    def cell_means(self):
        """(ε̄p, T, σ) means per cell for output (0 for a field whose effect is off)."""
        z = np.zeros(self.nc)
        return (self.eqps.mean(axis=1) if len(self.eqps) else z,
                self.T.mean(axis=1) if len(self.T) else z, self.sig.mean(axis=1))

    def triangles(self) -> np.ndarray:
        """Each quad split into two triangles (0, 1, 3), (0, 3, 2) for the VTK frames."""
        c = self.cells
        return np.vstack([c[:, [0, 1, 3]], c[:, [0, 3, 2]]])
