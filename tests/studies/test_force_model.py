"""The force_model study end to end on manufactured forces (tests/studies/fake_force.py):
cases → fits → force_model.json → the ``load`` API and ``cutbench lobes``."""

import concurrent.futures as cf
import csv
import itertools
import json
import math
import subprocess
import sys

import pytest

from cutting.errors import SceneError
from cutting.units import INCH, PSI
from studies import force_model as fmod
from studies.base import run_study
from tests.studies.fake_force import coefficients

FAKE = "tests.studies.fake_force:run"


@pytest.fixture(scope="module")
def built(tmp_path_factory):
    tmp = tmp_path_factory.mktemp("force")
    head = run_study(fmod.ForceModel(), "quick", root=tmp / "cache", reports=tmp / "reports",
                     run_fn=FAKE, executor=lambda: cf.ThreadPoolExecutor(max_workers=1))
    return head, tmp / "reports" / "force_model"


def test_similar_scene_scales_every_length_but_the_edge_radius():
    """Each case is the base scene with all lengths × t0/t0_base (workpiece, tool body,
    travel, grading depths), the edge radius kept, the rake set, the quick level's
    resolution; so every case has the same number of cells."""
    base = fmod.sc.load(fmod.BASE)
    t0 = 0.0045 * INCH
    s = fmod.similar_scene(t0, -10, "quick", fmod.RES["quick"])
    f = t0 / base.t0
    pairs = [(s.workpiece.length, base.workpiece.length), (s.workpiece.height, base.workpiece.height),
             (s.tool.height, base.tool.height), (s.tool.length, base.tool.length),
             (s.process.travel, base.process.travel)]
    pairs += [(a.depth, b.depth) for a, b in zip(s.resolution.grading, base.resolution.grading,
                                                strict=True)]
    for new, old in pairs:
        assert new == pytest.approx(old * f, rel=1e-14)
    assert s.t0 == t0 and s.tool.edge_radius == base.tool.edge_radius
    assert math.degrees(s.tool.rake) == pytest.approx(-10)
    assert s.resolution.cells_across_t0 == fmod.RES["quick"]
    ref = fmod.similar_scene(0.02 * INCH, 30, "quick", fmod.RES["quick"])
    assert s.estimated_cells() == ref.estimated_cells()


def test_no_two_chip_thicknesses_differ_by_a_power_of_two():
    """Scaling a scene by 2^k is exact in floating point and the engine is scale invariant,
    so such a pair would be one run twice (tests/invariants/test_scale_invariance.py)."""
    for a, b in itertools.combinations(fmod.T0_IN, 2):
        r = math.log2(max(a, b) / min(a, b))
        assert abs(r - round(r)) > 0.05, (a, b)
    assert min(fmod.T0_IN) >= 0.002 and max(fmod.T0_IN) <= 0.02 and len(fmod.T0_IN) >= 4
    assert len(fmod.RAKES_DEG) >= 4 and all(-30 <= r <= 30 for r in fmod.RAKES_DEG)


def test_fits_recover_the_manufactured_coefficients(built):
    """Forces exactly on Fc = Ktc t0 + Kte, Ft = Kfc t0 + Kfe: the fitted coefficients are the
    manufactured ones, in SI and inch–pound (Ktc [psi] = Ktc [Pa] / 6894.757...)."""
    head, folder = built
    model = json.loads((folder / "force_model.json").read_text())
    assert model["format"] == "cutbench-force-model-1"
    assert [r["rake_deg"] for r in model["rakes"]] == [-10, 10, 30]
    for r in model["rakes"]:
        want = coefficients(r["rake_deg"])
        for k in fmod.COEFFS:
            assert r["SI"][k]["value"] == pytest.approx(want[k], rel=1e-9, abs=1e-6)
            lo, hi = r["SI"][k]["ci95"]
            assert lo <= r["SI"][k]["value"] <= hi
        assert r["inch_pound"]["Ktc"]["value"] == pytest.approx(want["Ktc"] / PSI, rel=1e-9)
        assert r["fit"]["Fc"]["birge_ratio"] == pytest.approx(0, abs=1e-6)
        u = r["specific_energy_at_handbook_t0"]["value_N_m_per_mm3"]
        assert u == pytest.approx((want["Ktc"] + want["Kte"] / 0.25e-3) * 1e-9, rel=1e-9)
        assert head[r["rake_deg"]]["Ktc"] == pytest.approx(want["Ktc"], rel=1e-9)


def test_runs_without_a_steady_window_are_reported_not_fitted(built):
    _, folder = built
    model = json.loads((folder / "force_model.json").read_text())
    (nf,) = model["not_fitted"]
    assert nf["rake_deg"] == -30 and nf["steady_points"] == 0
    assert all("manufactured build-up" in u["reason"] for u in nf["unusable"])
    assert model["validity"]["rake_deg"] == [-10, 30]
    assert model["validity"]["t0_in"] == pytest.approx([0.002, 0.02], rel=1e-12)
    readme = (folder / "README.md").read_text()
    assert "no (not fitted)" in readme and "rake -30° (0 steady)" in readme
    with open(folder / "force_model.csv") as f:
        rows = list(csv.DictReader(f))
    assert [float(r["rake_deg"]) for r in rows] == [-10, 10, 30]
    assert float(rows[1]["Ktc_N_per_m2"]) == pytest.approx(coefficients(10)["Ktc"], rel=1e-9)
    for name in ("force_model_forces.png", "lobes_example.png", "lobes_example.csv"):
        assert (folder / name).stat().st_size > 1000


def test_load_interpolates_in_rake_and_refuses_outside(built):
    """The manufactured coefficients are linear in the rake, so the interpolation between the
    fitted −10° and +10° reproduces them at 0°; rake −20° and t0 beyond the sweep are refused
    with the file and the argument named."""
    _, folder = built
    path = folder / "force_model.json"
    fm = fmod.load(path)
    want = coefficients(0.0)
    t0 = 0.25e-3
    fc, ft = fm.forces(t0, 0.0)
    assert fc == pytest.approx(want["Ktc"] * t0 + want["Kte"], rel=1e-9)
    assert ft == pytest.approx(want["Kfc"] * t0 + want["Kfe"], rel=1e-9)
    with pytest.raises(SceneError) as e:
        fm.forces(t0, -20.0)
    assert e.value.key == "rake" and e.value.file == str(path) and "validity" in str(e.value)
    with pytest.raises(SceneError) as e:
        fm.forces(0.03 * INCH, 10.0)
    assert e.value.key == "t0"


@pytest.mark.parametrize("content, key", [("{", None), ('{"format": "other"}', "format"),
                                          ('{"format": "cutbench-force-model-1"}', "rakes")])
def test_load_bad_file_is_one_error(tmp_path, content, key):
    p = tmp_path / "m.json"
    p.write_text(content)
    with pytest.raises(SceneError) as e:
        fmod.load(p)
    assert e.value.file == str(p) and e.value.key == key
    with pytest.raises(SceneError):
        fmod.load(tmp_path / "missing.json")


def cutbench(*args):
    return subprocess.run([sys.executable, "-m", "studies.cli", *args], capture_output=True,
                          text=True)


def test_lobes_command_minimum_is_the_closed_form(built, tmp_path):
    """``cutbench lobes`` at rake +10° (Kfc = 3e8 N/m² manufactured), one mode along the
    chip-thickness direction, fn 1200 Hz, ζ 0.04, k 3e7 N/m: the CSV's smallest b_lim is
    2kζ(1+ζ)/Kfc = 8.32 mm (the closed-form point is on the frequency grid; 9 digits in the
    CSV), at fn √(1 + 2ζ) to within one step of the 1000-point geometric frequency grid over a
    factor 3 (relative ln 3 / 1000 = 1.1e-3)."""
    _, folder = built
    out = tmp_path / "lobes"
    r = cutbench("lobes", str(folder / "force_model.json"), "--rake", "10", "--fn", "1200",
                 "--zeta", "0.04", "--k", "3e7", "--out", str(out))
    assert r.returncode == 0, r.stderr
    with open(out.with_suffix(".csv")) as f:
        rows = list(csv.DictReader(f))
    b = [float(x["b_lim_mm"]) for x in rows]
    i = b.index(min(b))
    kfc = coefficients(10)["Kfc"]
    assert min(b) == pytest.approx(2 * 3e7 * 0.04 * 1.04 / kfc * 1e3, rel=1e-8)
    assert float(rows[i]["chatter_hz"]) == pytest.approx(1200 * math.sqrt(1.08), rel=1.1e-3)
    assert out.with_suffix(".png").stat().st_size > 10_000
    assert {int(x["lobe"]) for x in rows} == set(range(6))
    r = cutbench("lobes", str(folder / "force_model.json"), "--rake", "2.5", "--fn", "1200",
                 "--zeta", "0.04", "--k", "3e7", "--lobes", "2")
    assert r.returncode == 0, r.stderr
    assert (folder / "lobes_rake2.5.csv").exists() and (folder / "lobes_rake2.5.png").exists()


@pytest.mark.parametrize("extra, key", [(["--rake", "-25"], "rake"), (["--dof", "95"], "--dof"),
                                        (["--dof", "x"], "--dof"), (["--zeta", "0"], "--zeta")])
def test_lobes_command_bad_input_one_line_exit_2(built, extra, key):
    _, folder = built
    args = {"--rake": "10", "--fn": "1200", "--zeta": "0.04", "--k": "3e7"}
    for a, v in zip(extra[::2], extra[1::2], strict=True):
        args[a] = v
    r = cutbench("lobes", str(folder / "force_model.json"), *itertools.chain(*args.items()))
    assert r.returncode == 2 and "Traceback" not in r.stderr
    (line,) = r.stderr.strip().splitlines()
    assert key in line


def test_report_builds_only_studies_in_report(tmp_path, monkeypatch):
    """``cutbench report`` (make demo) skips a study with ``in_report = False`` and links it
    in the index with the command that builds it; force_model is such a study, and the theory
    study does not take its cases in."""
    from studies import registry, report
    from studies.base import Study

    class Cheap(Study):
        name, title = "cheap", "Cheap"

        def cases(self, level):
            return []

        def write(self, rep, done, root, level):
            return {"ok": 1}

    class Costly(Cheap):
        name, title, in_report = "costly", "Costly", False

        def cases(self, level):
            raise AssertionError("a study not in the report was built")

    monkeypatch.setattr(report, "studies", lambda: {"cheap": Cheap(), "costly": Costly()})
    heads = report.build_all("quick", root=tmp_path / "c", reports=tmp_path / "r")
    assert heads == {"cheap": {"ok": 1}}
    index = (tmp_path / "r" / "README.md").read_text()
    assert "`cutbench study costly --level quick`" in index and "costly/README.md" in index
    reg = registry.studies()
    assert not reg["force_model"].in_report
    theory_scenes = {c.scene.name for c in reg["theory"].cases("quick")}
    assert not any(n.startswith("force-") for n in theory_scenes)


def test_replica_runs_count_once_in_the_fit():
    """Four runs with Fc/t0 and Ft/t0 equal to round-off (a non-chaotic dimensionless problem
    at four t0) carry one run's information: the fit is the weighted line with each standard
    error × √4, and reports one independent run."""
    from studies.force_fit import weighted_line

    t0 = [0.002 * INCH, 0.0045 * INCH, 0.0095 * INCH, 0.02 * INCH]
    pts = [{"t0_m": t, "Fc": 9e8 * t, "Fc_se": 0.02 * 9e8 * t, "Ft": 3e8 * t,
            "Ft_se": 0.03 * 3e8 * t} for t in t0]
    fit = fmod.fit_rake(pts)
    assert fit["independent_runs"] == 1
    ref = weighted_line(t0, [p["Fc"] for p in pts], [2 * p["Fc_se"] for p in pts])
    assert fit["SI"]["Ktc"]["se"] == pytest.approx(ref["slope_se"], rel=1e-12)
    assert fit["SI"]["Ktc"]["value"] == pytest.approx(9e8, rel=1e-12)
