"""The cutting-force model as a Python object: :func:`load` a ``force_model.json`` written by
the ``force_model`` study (:mod:`studies.force_model`) and ask it for forces.

::

    from studies.force_model import load
    fm = load("reports/force_model/force_model.json")
    Fc, Ft = fm.forces(0.25e-3, 10.0)      # t0 [m], rake [deg] -> N/m (per unit width)
    fm.coefficients(10.0)                  # {"Ktc", "Kte", "Kfc", "Kfe"} in N/m² and N/m

Per rake the file holds the fitted linear edge-force model ``Fc = Ktc t0 + Kte``,
``Ft = Kfc t0 + Kfe`` (per unit width, SI). Between two fitted rakes each coefficient is
interpolated linearly in the rake angle; a t0 or a rake outside the file's validity range (the
t0 of the steady cases that were fitted, the span of the fitted rakes) is refused with a
:class:`~cutting.errors.SceneError` naming the file and the argument — never extrapolated.
"""

from __future__ import annotations

import json
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from cutting.errors import SceneError

FORMAT = "cutbench-force-model-1"
COEFFS = ("Ktc", "Kte", "Kfc", "Kfe")


@dataclass(frozen=True)
class ForceModel:
    """Fitted coefficients per rake (SI) and the validity range they were fitted over."""

    path: str
    rakes_deg: tuple[float, ...]          # fitted rakes, increasing
    table: dict[str, tuple[float, ...]]   # coefficient -> value at each fitted rake (SI)
    t0_range: tuple[float, float]         # [m]
    data: dict                            # the whole file

    @property
    def rake_range(self) -> tuple[float, float]:
        return self.rakes_deg[0], self.rakes_deg[-1]

    def _check(self, t0: float | None, rake_deg: float) -> None:
        lo, hi = self.rake_range
        if not (lo - 1e-9 <= rake_deg <= hi + 1e-9):
            raise SceneError(f"rake {rake_deg:g}° is outside the validity range [{lo:g}°, "
                             f"{hi:g}°] of the fitted rakes (no extrapolation)", key="rake",
                             file=self.path)
        if t0 is not None:
            a, b = self.t0_range
            if not (a * (1 - 1e-9) <= t0 <= b * (1 + 1e-9)):
                raise SceneError(f"t0 = {t0:.4g} m is outside the validity range [{a:.4g}, "
                                 f"{b:.4g}] m of the fit (no extrapolation)", key="t0",
                                 file=self.path)

    def coefficients(self, rake_deg: float) -> dict[str, float]:
        """Ktc, Kfc [N/m²] and Kte, Kfe [N/m] at ``rake_deg``, linear in the rake between the
        two neighbouring fitted rakes."""
        rake_deg = float(rake_deg)
        self._check(None, rake_deg)
        r = np.asarray(self.rakes_deg)
        return {k: float(np.interp(rake_deg, r, self.table[k])) for k in COEFFS}

    def forces(self, t0: float, rake_deg: float) -> tuple[float, float]:
        """(Fc, Ft) per unit width [N/m] at uncut chip thickness ``t0`` [m] and rake
        ``rake_deg`` [°]; outside the validity range a SceneError."""
        t0 = float(t0)
        self._check(t0, float(rake_deg))
        c = self.coefficients(rake_deg)
        return c["Ktc"] * t0 + c["Kte"], c["Kfc"] * t0 + c["Kfe"]


def load(path) -> ForceModel:
    """Read a ``force_model.json`` (format :data:`FORMAT`); a file that is missing, not JSON,
    of another format or without a fitted rake is one SceneError naming it."""
    p = str(path)
    try:
        data = json.loads(Path(path).read_text())
    except FileNotFoundError:
        raise SceneError("missing", file=p) from None
    except (UnicodeDecodeError, json.JSONDecodeError) as exc:
        raise SceneError(f"not JSON ({type(exc).__name__})", file=p) from None
    if not isinstance(data, dict) or data.get("format") != FORMAT:
        raise SceneError(f"not a cutbench force model (expected format {FORMAT!r})",
                         key="format", file=p)
    try:
        fits = sorted(data["rakes"], key=lambda e: e["rake_deg"])
        rakes = tuple(float(e["rake_deg"]) for e in fits)
        table = {k: tuple(float(e["SI"][k]["value"]) for e in fits) for k in COEFFS}
        t0 = tuple(float(v) for v in data["validity"]["t0_m"])
    except (KeyError, TypeError, ValueError) as exc:
        raise SceneError(f"incomplete force model ({type(exc).__name__}: {exc})", key="rakes",
                         file=p) from None
    if not rakes:
        raise SceneError("no rake was fitted (no steady forces): nothing to interpolate",
                         key="rakes", file=p)
    return ForceModel(path=p, rakes_deg=rakes, table=table, t0_range=(t0[0], t0[1]), data=data)
