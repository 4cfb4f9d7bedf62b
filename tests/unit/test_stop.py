r"""Stop at steady (:mod:`cutting.stop`) on synthetic force histories and through the driver.

The rule on a record of 400 rows over a travel of 12 t0 (V = 10 m/s, t0 = 0.254 mm, one row
every 0.03 t0), chip-formed travel x_chip = 4.6 t0, window ≥ 2 t0, tolerance 2 %:

* **ramp then white noise** — ``Fc = F∞ min(x / t0, 1) + σ ε`` (F∞ = 100 kN/m), Ft = 0.3 Fc
  with noise of its own. The batch-means standard error of white noise over n rows is σ/√n
  (Flegal & Jones 2010), so the rule stops once σ/√n ≤ 0.02 F∞, i.e. n ≥ (σ / 0.02 F∞)²:
  with σ = 0.1 F∞, n ≥ 25 rows, far fewer than the window holds at x_chip — the stop is the
  first row past x_chip, its Fc within 3.5 σ/√n of F∞, and over 20 records the reported
  standard error averages σ/√n within 15 % (measured: 0.92). With σ = 0.3 F∞,
  n ≥ (0.3/0.02)² = 225 rows, more than a window holds at x_chip (at most 0.9 · 153 rows):
  the standard error, not the chip, decides — the stop comes after x_chip with at least half
  that many rows in the window (the estimate of σ/√n is itself noisy, ~1/√(2(b−1)) ≈ 20 %
  with b ≈ 13 batches; measured: a stop at 5.85 t0 with 176 rows).
* **never before the chip** — white noise about F∞ from the first row (steady by any test):
  no stop while x < x_chip, a stop at the first row beyond it.
* **drift** — ``Fc = F∞ (1 + 0.5 x / L)`` (L the travel) with σ = 0.01 F∞: any window of at
  least 2 t0 changes by ≥ 8 % of F∞, four times the drift allowance: never a stop.
* **AR(1)** — ρ = 0.9, same marginal σ = 0.1 F∞: the standard error of the mean is
  σ/√n · √((1+ρ)/(1−ρ)) = 4.4 σ/√n, so the rule needs ≈ 19× the rows of white noise; with
  σ = 0.1 F∞ that is ≈ 480 rows, more than the window holds at x_chip: it stops later than
  white noise of the same σ, or not at all.

Through the driver, a stand-in engine with steady noisy loads on the ``baseline`` (travel
6 t0, x_chip = 4.6 t0 at +30° rake): with ``stop_at_steady`` the run ends, status complete,
at the first row past x_chip, with a closing frame at that time and ``travel_saved`` =
travel − travel_done; without it, the whole travel. A run stopped by ``max_steps`` before the
stop and resumed stops at the same row with the same history and summary values.
"""

import numpy as np
import pytest

from cutting import driver, results
from cutting import scene as sc
from cutting.stop import StopAtSteady, chip_formed_travel, stop_decision

V, T0, F = 10.0, 0.254e-3, 100e3
N, TRAVEL_T0 = 400, 12.0
CHIP_T0, WINDOW_T0, TOL = 4.6, 2.0, 0.02


def _t():
    return np.linspace(0.0, TRAVEL_T0 * T0 / V, N + 1)


def _first_stop(t, fc, ft):
    """(row index of the first stop or None, list of the rows' decisions)."""
    for k in range(1, len(t) + 1):
        stop, _why, st = stop_decision(t[:k], {"Fc": fc[:k], "Ft": ft[:k]}, speed=V,
                                       chip_travel=CHIP_T0 * T0, window=WINDOW_T0 * T0, tol=TOL)
        if stop:
            return k - 1, st
    return None, None


def _ramp_noise(sigma, seed):
    rng = np.random.default_rng(seed)
    t = _t()
    x = V * t / T0
    fc = F * np.minimum(x, 1.0) + sigma * F * rng.standard_normal(len(t))
    ft = 0.3 * F * np.minimum(x, 1.0) + sigma * F * rng.standard_normal(len(t))
    return t, x, fc, ft


def test_white_noise_stops_at_the_chip_formed_travel_when_the_error_is_small():
    ratios = []
    for seed in range(20):
        t, x, fc, ft = _ramp_noise(0.1, seed)
        k, st = _first_stop(t, fc, ft)
        assert k is not None and x[k] >= CHIP_T0 and x[k - 1] < CHIP_T0
        n = int(np.sum(t[:k + 1] >= st["t_start"]))
        exact = 0.1 * F / np.sqrt(n)  # σ/√n
        assert abs(st["Fc"] - F) <= 3.5 * exact
        ratios.append(st["Fc_se"] / exact)
    # one estimate scatters by ~1/√(2(b − 1)) ≈ 22 % (b = 11 batches); the mean of 20 by 5 %
    assert np.mean(ratios) == pytest.approx(1.0, abs=0.15)


def test_a_large_noise_stops_once_the_standard_error_is_below_tolerance():
    sigma = 0.3
    t, x, fc, ft = _ramp_noise(sigma, 2)
    k, st = _first_stop(t, fc, ft)
    assert k is not None and x[k] > CHIP_T0 + 0.5
    n = int(np.sum(t[:k + 1] >= st["t_start"]))
    assert n >= 0.5 * (sigma / TOL) ** 2
    assert st["Fc_se"] <= TOL * abs(st["Fc"])
    assert abs(st["Fc"] - F) <= 3 * st["Fc_se"]


def test_never_before_the_chip_has_formed():
    rng = np.random.default_rng(3)
    t = _t()
    x = V * t / T0
    fc = F * (1 + 0.01 * rng.standard_normal(len(t)))
    ft = 0.3 * fc
    for k in range(1, len(t) + 1):
        stop, why, _ = stop_decision(t[:k], {"Fc": fc[:k], "Ft": ft[:k]}, speed=V,
                                     chip_travel=CHIP_T0 * T0, window=WINDOW_T0 * T0, tol=TOL)
        if x[k - 1] < CHIP_T0:
            assert not stop and why.startswith("the chip has not formed")
        else:
            assert stop  # steady from the start: the chip alone held it back
            break


def test_a_drifting_signal_never_stops():
    rng = np.random.default_rng(4)
    t = _t()
    x = V * t / T0
    fc = F * (1 + 0.5 * x / TRAVEL_T0) + 0.01 * F * rng.standard_normal(len(t))
    assert _first_stop(t, fc, 0.3 * fc)[0] is None


def test_correlated_noise_stops_later_than_white_noise():
    rng = np.random.default_rng(5)
    t, x, white, ft_w = _ramp_noise(0.1, 5)
    rho, sigma = 0.9, 0.1 * F
    e = np.zeros(len(t))
    e[0] = sigma * rng.standard_normal()
    for i in range(1, len(t)):
        e[i] = rho * e[i - 1] + sigma * np.sqrt(1 - rho**2) * rng.standard_normal()
    ar = F * np.minimum(x, 1.0) + e
    k_w, _ = _first_stop(t, white, ft_w)
    k_ar, st = _first_stop(t, ar, 0.3 * F * np.minimum(x, 1.0))
    assert k_w is not None and (k_ar is None or k_ar > k_w)
    if st is not None:
        assert abs(st["Fc"] - F) <= 3 * st["Fc_se"]


def test_chip_formed_travel_by_merchant():
    """x_chip = max(2 t0 / r, 3.5 t0) / r with Merchant's r = sin φ / cos(φ − α),
    φ = 45° − (β − α)/2, β = atan 0.5: at +30° r = 0.7601 → 3.5/0.7601 = 4.605 t0; at −30°
    r = 0.4196 → 2/0.4196² = 11.36 t0."""
    assert chip_formed_travel(sc.load("baseline")) / sc.load("baseline").t0 == pytest.approx(
        3.5 / 0.76011, rel=1e-4)
    s = sc.load("rake-30")
    assert chip_formed_travel(s) / s.t0 == pytest.approx(2 / 0.419566**2, rel=1e-4)


class NoisyLoads:
    """A stand-in engine: steps of duration/3000, loads (F(1 + 0.05 ε_n), 0.3 F, 0) with ε_n a
    fixed standard-normal sequence indexed by the step (so a resumed run sees the same)."""

    method = "sph"
    EXTRA_COLUMNS = ()
    NOISE = np.random.default_rng(7).standard_normal(4096)

    def __init__(self, scene):
        self.t, self.steps = 0.0, 0
        self.dt = scene.process.duration / 3000

    def step(self):
        self.t += self.dt
        self.steps += 1

    def loads(self):
        return (F * (1 + 0.05 * self.NOISE[self.steps % 4096]), 0.3 * F, 0.0)

    def energies(self):
        return {"external_work": self.t, "kinetic": 0.0, "balance_error": 0.0}

    def history_extras(self):
        return {}

    def check(self):
        pass

    def write_frame(self, folder):
        folder.frame(self.t, np.zeros((1, 2)))

    def state_dict(self):
        return {"t": self.t, "steps": self.steps}

    def load_state(self, d):
        self.t, self.steps = float(d["t"]), int(d["steps"])

    def summary_fields(self, wall_time_s):
        return {"n_particles": 1, "mass_lost_fraction": 0.0}


def _scene(on=True):
    return sc.load("baseline", ["outputs.history_samples=200", "outputs.frames=10",
                                f"outputs.stop_at_steady={'true' if on else 'false'}"])


def test_the_driver_stops_at_steady_and_reports_the_travel_saved(tmp_path):
    scene = _scene()
    s = driver.drive(scene, tmp_path / "on", NoisyLoads, progress=False)
    travel, chip = scene.process.travel, chip_formed_travel(scene)
    row = travel / 200
    assert s["status"] == "complete" and s["stopped_at_steady"] and not results.validate_summary(s)
    assert chip <= s["travel_done"] < chip + row * (1 + 1e-6)
    assert s["travel_done"] == pytest.approx(V * s["time"], rel=1e-12)
    assert s["travel_saved"] == pytest.approx(travel - s["travel_done"], rel=1e-12)
    assert s["travel_saved_fraction"] == pytest.approx(s["travel_saved"] / travel, rel=1e-12)
    assert abs(s["steady"]["Fc"] - F) <= 3 * s["steady"]["Fc_se"]
    frames = results.RunFolder(tmp_path / "on")._read_pvd()
    assert frames[-1][0] == pytest.approx(s["time"], rel=1e-12)  # the closing frame
    full = driver.drive(_scene(on=False), tmp_path / "off", NoisyLoads, progress=False)
    assert not full["stopped_at_steady"] and full["travel_saved"] == 0.0
    assert full["travel_done"] == pytest.approx(travel, rel=1e-9)
    assert full["stop_rule"]["last_check"] == "stop_at_steady is off"


def test_a_resumed_run_stops_where_the_uninterrupted_one_did(tmp_path):
    scene = _scene()
    ref = driver.drive(scene, tmp_path / "ref", NoisyLoads, progress=False)
    assert driver.drive(scene, tmp_path / "cut", NoisyLoads, progress=False,
                        max_steps=ref["steps"] * 3 // 4) is None
    res = driver.drive(scene, tmp_path / "cut", NoisyLoads, progress=False, resume=True)
    assert res["stopped_at_steady"] and res["steps"] == ref["steps"]
    for k in ("time", "travel_done", "travel_saved", "steady"):
        assert res[k] == ref[k]
    h_ref = results.read_history(tmp_path / "ref" / "history.csv")
    h = results.read_history(tmp_path / "cut" / "history.csv")
    for k in h_ref:
        np.testing.assert_array_equal(h[k], h_ref[k])


def test_the_options_are_validated_and_off_by_default():
    assert not sc.load("baseline").outputs.stop_at_steady
    assert StopAtSteady(sc.load("baseline")).add(0.0, 1.0, 1.0) is False
    from cutting.errors import SceneError

    with pytest.raises(SceneError, match="steady_tolerance"):
        sc.load("baseline", ["outputs.steady_tolerance=0"])
    with pytest.raises(SceneError, match="stop_at_steady"):
        sc.load("baseline", ["outputs.stop_at_steady=3"])
