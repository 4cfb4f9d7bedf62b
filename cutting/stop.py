r"""Stop at steady: the one rule by which a run (either engine) may end before its travel.

A run with ``[outputs] stop_at_steady = true`` ends at the first history row where all three
hold (:func:`stop_decision`, called by the run driver :func:`cutting.driver.drive` at every
row; the driver owns no other stopping rule):

1. **the chip has formed** — the travel done is at least :func:`chip_formed_travel`;
2. **the forces are steady** — the run's own steady detector,
   :func:`cutting.steady.steady_state` on Fc over the history so far (the drift test: line
   change and half-mean gap within 2 % of the mean plus two standard errors), finds a window,
   and that window spans at least ``steady_travel_t0`` · t0 of travel;
3. **the steady values are known well enough** — over that window the batch-means standard
   error of Fc (:func:`cutting.steady.batch_means_se`) is at most ``steady_tolerance`` × |F̄c|,
   and that of Ft at most ``steady_tolerance`` × |F̄| with |F̄| = √(F̄c² + F̄t²) (Ft is measured
   against the force's magnitude: at +30° rake F̄t is near zero, and a relative error of a value
   near zero says nothing about how well the force is known).

The window and its values are exactly those the run's summary then reports under ``steady``
(:func:`cutting.steady.steady_forces` on the same rows), so a stopped run's steady Fc is the one
the rule accepted.

**The chip-formed travel.** The chip is formed when it covers the tool–chip contact and reaches
past the band in which :mod:`cutting.chip` measures its thickness. By volume, a chip of
thickness t_c = t0 / r has length L = r·x along the rake face after a travel x. It must cover

* the tool–chip contact length, l_c ≈ 2 t_c (an engineering estimate: contact lengths of
  continuous chips are of the order of one to two chip thicknesses; the upper end is taken;
  SAND97-1961 gives none), and
* the far end of the chip-thickness band, :data:`CHIP_BAND_T0` = 3.5 t0 up the rake face
  (:func:`cutting.chip.chip_thickness`, ``b``),

so ``x_chip = max(2 t0 / r, 3.5 t0) / r`` with r Merchant's chip ratio for the scene's rake
and friction (:func:`cutting.theory.merchant`: the theory the reports put beside the runs). At
μ = 0.5 this is 4.6 t0 at +30° rake, 5.7 t0 at 0° and 11.4 t0 at −30°. Merchant's r is above
the simulated one (0.76 against 0.64–0.71 at +30°: r = 0.64 would give 5.5 t0), so the travel
is if anything short; the drift test and the standard errors of 2. and 3. are the other guards.

**Defaults** (:class:`cutting.scene.Outputs`): off for a scene as written (a plain
``cutbench run`` goes the whole travel); the studies switch it on through their case overrides
(:func:`studies.base.level_scene`), except those whose figures need the report's travel.

* ``steady_travel_t0 = 2`` — the steady window spans at least 2 t0 of travel: more than the
  shear plane's horizontal extent t0 cot φ (0.9 t0 at +30°, 1.6 t0 at 0°, Merchant), so the
  window holds the passage of at least one whole shear zone of material and a force that
  oscillates with the chip's formation over about t0 shows in the drift test.
* ``steady_tolerance = 0.02`` — 2 % of the force. Replayed on the 42 histories of a fresh
  clone's quick studies (``python -m benchmarks.steady_replay``): at 3 %, 22 runs would stop,
  9 of them with a steady Fc more than one standard error from the full-travel value; at 2 %,
  14 stop, 5 more than one standard error off and 1 more than two. The full-travel runs
  themselves reach 1.2–3.4 % (6–12 cells across t0), so 2 % stops a run only where its window
  is at least as well resolved as a typical whole run.

**What the rule cannot see.** A force that is flat over the window and changes later: the SPH
run with tearing everywhere (separation ``material``, fig2) is flat at 4.6 t0 and rises by 8 %
after 4.5 t0 as its chip comes apart; stopped, its Fc is 6 standard errors below the
full-travel value. fig2 runs the whole travel for its own reasons; a scene of that kind
should too.
"""

from __future__ import annotations

import math

import numpy as np

from . import steady, theory

#: far end of the chip-thickness band of :func:`cutting.chip.chip_thickness`, in t0
CHIP_BAND_T0 = 3.5
#: tool–chip contact length over the chip thickness (l_c ≈ 2 t_c, module doc)
CONTACT_PER_TC = 2.0


def chip_formed_travel(scene) -> float:
    """Travel [m] after which the chip has formed (module doc):
    ``max(2 t0 / r, 3.5 t0) / r`` with Merchant's chip ratio r of the scene."""
    mu = scene.process.friction if "friction" in scene.effects else 0.0
    r = theory.merchant(scene.tool.rake, mu, scene.t0, 1.0)["r"]
    return max(CONTACT_PER_TC * scene.t0 / r, CHIP_BAND_T0 * scene.t0) / r


def stop_decision(t, signals: dict, *, speed: float, chip_travel: float, window: float,
                  tol: float) -> tuple[bool, str, dict | None]:
    """Whether a run with the history ``t`` [s], ``signals`` (``{"Fc": …, "Ft": …}`` [N/m],
    rows so far) may stop now (module doc). ``speed`` [m/s] the cutting speed, ``chip_travel``
    [m] :func:`chip_formed_travel`, ``window`` [m] the least travel the steady window spans,
    ``tol`` the largest standard error accepted (a fraction).

    Returns ``(stop, why, steady)``: ``why`` names the condition that is not yet met (or that
    all are); ``steady`` is the :func:`cutting.steady.steady_state` entry when one was found."""
    t = np.asarray(t, dtype=float)
    done = speed * (t[-1] - t[0]) if len(t) else 0.0
    if done < chip_travel:
        return False, (f"the chip has not formed (travel {done:.4g} m < {chip_travel:.4g} m)"
                       ), None
    if len(t) < steady.MIN_ROWS:
        return False, f"fewer than {steady.MIN_ROWS} history rows", None
    st = steady.steady_state(t, signals)
    if st is None:
        return False, "Fc drifts (no steady window)", None
    span = speed * (st["t_end"] - st["t_start"])
    if span < window:
        return False, f"the steady window spans {span:.4g} m < {window:.4g} m", st
    fc, ft = st["Fc"], st.get("Ft", 0.0)
    mag = math.hypot(fc, ft)
    se_fc, se_ft = st.get("Fc_se"), st.get("Ft_se", 0.0)
    if se_fc is None or se_ft is None or mag == 0.0:
        return False, "no standard error over the window", st
    if se_fc > tol * abs(fc) or se_ft > tol * mag:
        rel = se_fc / abs(fc) if fc else math.inf
        return False, (f"standard errors {rel:.3g} (Fc, of F̄c) and {se_ft / mag:.3g} (Ft, of "
                       f"|F̄|) above {tol:g}"), st
    return True, "chip formed, forces steady over the window, standard errors below tolerance", st


class StopAtSteady:
    """The rule of :func:`stop_decision` for one scene, fed one history row at a time.

    ``StopAtSteady(scene)`` reads the options of ``scene.outputs`` (``stop_at_steady``,
    ``steady_travel_t0``, ``steady_tolerance``); :meth:`add` books a row and returns True
    when the run may stop. :meth:`prime` books the rows of a history read back from disk
    (a resumed run)."""

    def __init__(self, scene):
        o = scene.outputs
        self.enabled = bool(o.stop_at_steady)
        self.speed = scene.process.cutting_speed
        self.travel = scene.process.travel
        self.chip_travel = chip_formed_travel(scene)
        self.window = o.steady_travel_t0 * scene.t0
        self.tol = o.steady_tolerance
        self.rows: list[tuple[float, float, float]] = []
        self.why = "stop_at_steady is off"

    def prime(self, history: dict) -> None:
        for row in zip(history["time"], history["Fc"], history["Ft"], strict=True):
            self.rows.append(tuple(map(float, row)))

    def add(self, t: float, fc: float, ft: float) -> bool:
        self.rows.append((float(t), float(fc), float(ft)))
        if not self.enabled:
            return False
        a = np.asarray(self.rows)
        stop, self.why, _ = stop_decision(a[:, 0], {"Fc": a[:, 1], "Ft": a[:, 2]},
                                          speed=self.speed, chip_travel=self.chip_travel,
                                          window=self.window, tol=self.tol)
        return stop

    def summary(self, stopped: bool, t_end: float, t_start: float = 0.0) -> dict:
        """The summary's entries: ``stopped_at_steady``, ``travel_done`` [m],
        ``travel_saved`` [m], ``travel_saved_fraction`` (of the scene's travel),
        ``chip_formed_travel`` [m] and ``stop_rule`` (the options in force)."""
        done = self.speed * (t_end - t_start)
        saved = max(self.travel - done, 0.0) if stopped else 0.0
        return {"stopped_at_steady": bool(stopped), "travel_done": done,
                "travel_saved": saved, "travel_saved_fraction": saved / self.travel,
                "chip_formed_travel": self.chip_travel,
                "stop_rule": {"stop_at_steady": self.enabled, "steady_travel": self.window,
                              "steady_tolerance": self.tol, "last_check": self.why}}
