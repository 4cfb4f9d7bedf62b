r"""The run driver (:mod:`cutting.driver`) on a stand-in engine with known loads.

The engine's step grows geometrically (``dt_n = dt_0 · 1.001^n``) and its loads are
``(Fc, Ft, M) = (t, 2, 0)`` [N/m, N/m, N]: each history row must hold the time-weighted mean
``Σ Fc(t_i)(t_i − t_{i−1}) / Σ (t_i − t_{i−1})`` over the steps of its interval (k = 1 here),
not the plain mean of the samples. A run stopped after some steps (``max_steps``) and resumed
gives the same history and summary; a checkpoint of another scene is refused.
"""

import numpy as np
import pytest

from cutting import driver, results, steady
from cutting import scene as sc
from cutting.errors import SceneError


class LinearLoads:
    """A stand-in :class:`cutting.driver.Engine`: t advances by a growing step, loads (t, 2, 0)."""

    method = "sph"
    EXTRA_COLUMNS = ("n_step",)

    def __init__(self, scene):
        self.t = 0.0
        self.steps = 0
        self.dt = scene.process.duration / 300

    def step(self):
        self.t += self.dt
        self.steps += 1
        self.dt *= 1.001

    def loads(self):
        return (self.t, 2.0, 0.0)

    def energies(self):
        return {"external_work": self.t, "kinetic": self.t, "balance_error": 0.0}

    def history_extras(self):
        return {"n_step": self.steps}

    def check(self):
        pass

    def write_frame(self, folder):
        folder.frame(self.t, np.zeros((1, 2)))

    def state_dict(self):
        return {"t": self.t, "steps": self.steps, "dt": self.dt}

    def load_state(self, d):
        self.t, self.steps, self.dt = float(d["t"]), int(d["steps"]), float(d["dt"])

    def summary_fields(self, wall_time_s):
        return {"n_particles": 1, "mass_lost_fraction": 0.0, "versions": {"engine": "test"}}


def _scene(**kw):
    return sc.load("baseline", ["outputs.history_samples=20", "outputs.frames=4",
                                *[f"{k}={v}" for k, v in kw.items()]])


def test_rows_hold_time_weighted_means(tmp_path):
    scene = _scene()
    summ = driver.drive(scene, tmp_path, LinearLoads, progress=False)
    assert summ["status"] == "complete" and not results.validate_summary(summ)
    assert summ["versions"]["engine"] == "test" and "numpy" in summ["versions"]
    # replay the steps: the row closing at step n averages Fc = t over its steps, weighted by dt
    eng = LinearLoads(scene)
    times = [0.0]
    while eng.t < scene.process.duration * (1 - 1e-12):
        eng.step()
        times.append(eng.t)
    times = np.array(times)
    h = results.read_history(tmp_path / "history.csv")
    assert len(h["time"]) == 21 and h["time"][0] == 0.0 and h["Fc"][0] == 0.0
    rows = np.searchsorted(times, h["time"])  # the step that closed each row
    plain = []
    for j in range(1, len(rows)):
        t = times[rows[j - 1]:rows[j] + 1]
        assert h["Fc"][j] == pytest.approx(np.sum(t[1:] * np.diff(t)) / np.sum(np.diff(t)),
                                           rel=1e-12)
        plain.append(np.mean(t[1:]))
    assert not np.allclose(h["Fc"][1:], plain, rtol=1e-9, atol=0)
    np.testing.assert_allclose(h["Ft"][1:], 2.0)


def test_stop_and_resume_reproduce_the_run(tmp_path):
    scene = _scene()
    ref = driver.drive(scene, tmp_path / "ref", LinearLoads, progress=False)
    assert driver.drive(scene, tmp_path / "cut", LinearLoads, progress=False,
                        max_steps=ref["steps"] * 2 // 3) is None
    assert results.read_summary(tmp_path / "cut") is None
    res = driver.drive(scene, tmp_path / "cut", LinearLoads, progress=False, resume=True)
    assert res["steps"] == ref["steps"] and res["time"] == ref["time"]
    h_ref = results.read_history(tmp_path / "ref" / "history.csv")
    h = results.read_history(tmp_path / "cut" / "history.csv")
    for k in h_ref:
        np.testing.assert_array_equal(h[k], h_ref[k])
    assert res["frames"] == ref["frames"] == 5


def test_checkpoint_of_another_scene_is_refused(tmp_path):
    a = _scene()
    driver.drive(a, tmp_path, LinearLoads, progress=False, max_steps=200)
    b = _scene(**{"process.friction": 0.3})
    with pytest.raises(driver.ResumeError, match="another scene") as err:
        driver.drive(b, tmp_path, LinearLoads, progress=False, resume=True)
    assert isinstance(err.value, SceneError)  # the CLI's one-line message, exit status 2
    assert str(err.value).startswith(str(tmp_path / driver.CHECKPOINT))
    # without resume the other scene starts afresh in the same folder
    assert driver.drive(b, tmp_path, LinearLoads, progress=False)["status"] == "complete"


def test_sampling_interval_and_steady_threshold():
    assert driver.sampling_interval(1.0, 1.0 / 10) == 1  # short rows: every step
    assert driver.sampling_interval(1.0, 1.0 / 1000) == 1000 // driver.SAMPLES_PER_ROW
    t = np.linspace(0, 1, steady.MIN_ROWS - 1)
    flat = {"time": t, "Fc": np.ones_like(t), "Ft": np.ones_like(t), "M": np.zeros_like(t)}
    assert steady.steady_forces(flat) is None


def test_work_shares_divide_each_term_by_the_external_work():
    """Where the input work went: energies {external 10, plastic 6, friction 3, viscous 1} J/m
    and an itemised dissipation {artificial_viscosity 0.5} give shares 0.6, 0.3, 0.1 and 0.05;
    no external work gives no shares."""
    from cutting.driver import work_shares

    e = {"external_work": 10.0, "plastic": 6.0, "friction": 3.0, "viscous": 1.0,
         "balance_error": 0.0}
    w = work_shares(e, {"artificial_viscosity": 0.5})
    assert w == {"plastic": 0.6, "friction": 0.3, "viscous": 0.1,
                 "dissipation.artificial_viscosity": 0.05}
    assert work_shares({"external_work": 0.0, "plastic": 1.0}) == {}


class TwoReadings(LinearLoads):
    """Loads of two readings: clamp (t, 2, 0), contact (2t, 1, −t)."""

    def loads(self):
        return {"clamp": (self.t, 2.0, 0.0), "contact": (2 * self.t, 1.0, -self.t)}


def test_both_readings_are_averaged_by_the_one_rule(tmp_path):
    """The contact reading's columns are the time-weighted means of the same samples: with
    contact = (2 Fc, 1, −Fc) every row holds exactly Fc_contact = 2 Fc, M_contact = −Fc; the
    steady entry has both readings with their spread and standard error. A plain (Fc, Ft, M)
    engine (LinearLoads) writes it as both readings."""
    summ = driver.drive(_scene(), tmp_path / "two", TwoReadings, progress=False)
    h = results.read_history(tmp_path / "two" / "history.csv")
    np.testing.assert_allclose(h["Fc_contact"], 2 * h["Fc"], rtol=1e-14, atol=0)
    np.testing.assert_allclose(h["M_contact"], -h["Fc"], rtol=1e-14, atol=0)
    np.testing.assert_array_equal(h["Ft_contact"], 1.0)
    st = summ["steady"]
    assert st is None or {"Fc_contact", "Fc_contact_spread", "Fc_contact_se"} <= set(st)
    driver.drive(_scene(), tmp_path / "one", LinearLoads, progress=False)
    h1 = results.read_history(tmp_path / "one" / "history.csv")
    np.testing.assert_array_equal(h1["Fc_contact"], h1["Fc"])


class BlowsUp(LinearLoads):
    """Constant loads (2, 2, 0) — steady by any test — until the state blows up at 90 % of the
    duration (``FloatingPointError``, as the engines' speed and finiteness guards raise)."""

    def __init__(self, scene):
        super().__init__(scene)
        self.t_end = scene.process.duration

    def step(self):
        super().step()
        if self.t > 0.9 * self.t_end:
            raise FloatingPointError("particle speed exceeds 20 V")

    def loads(self):
        return (2.0, 2.0, 0.0)


def test_a_failed_run_reports_no_steady_forces(tmp_path):
    """A run that failed has no steady state (its loads before the blow-up are flat here, and
    would pass the drift test); it says why and keeps the marked last-window means."""
    summ = driver.drive(_scene(), tmp_path, BlowsUp, progress=False)
    assert summ["status"] == "failed" and summ["steady"] is None
    assert summ["steady_reason"].startswith("the run failed (particle speed exceeds 20 V)")
    assert summ["last_window"]["steady"] is False and summ["last_window"]["Fc"] == 2.0
    h = results.read_history(tmp_path / "history.csv")
    assert steady.steady_forces(h) is not None  # the history alone would have passed
