"""FE-remesh through the command line: ``cutbench run ... --method fem --set
fem.effects.remeshing...`` runs with remeshing through the shared driver and reports it."""

import json
import subprocess
import sys

import pytest

pytestmark = pytest.mark.fem

EVERY = 2000
BASE = ["--method", "fem", "--resolution", "4", "--quiet", "--set", "outputs.frames=2",
        "--set", "fem.separation.model=cut_line", "--set", "process.travel=0.005 in"]


def cutbench(*args):
    return subprocess.run([sys.executable, "-m", "studies.cli", *args], capture_output=True,
                          text=True)


def test_run_with_remeshing_reports_its_remeshes(tmp_path):
    """Exact problem: the baseline at 4 cells across t0 (cut_line, element deletion off), cut
    for 0.005 in (the chip starts to form), remeshed every 2000 steps
    (``fem.effects.remeshing.every``), with the quality trigger at its default 0.2. The step
    rule fires before each multiple of 2000 steps (3 of them in the 7624 steps the run took
    while the tool was meshed again at every remesh; with the tool kept from the second remesh
    on, fem.remesh_scene.KEEP_MESH, the run takes 8270 steps: 4, and the quality rule fires
    once, at step 7871, where a cell fell below 0.2).

    Checks: status complete. The summary's ``remeshing`` has one event at each multiple of
    2000 steps, every other event had a quality below the threshold before it, and each
    brings the quality to a fresh gmsh mesh's (> 0.35). Its transfer energy equals the
    energy term ``remesh`` (part of 'other') and the sum of the events' ``energy_lost``. That
    energy is below 1 % of the external work, and each transfer's mass change (before the
    per-body correction) is below 1e-3 (the issue's limit on mass). No mass is lost, the
    energy balance stays within 2 % (the issue's limit), gmsh's time is part of the remesh
    wall time, and the tool is loaded (Fc > 0)."""
    out = tmp_path / "r"
    r = cutbench("run", "baseline", *BASE, "--out", str(out),
                 "--set", "fem.effects.element_deletion=false",
                 "--set", f"fem.effects.remeshing.every={EVERY}")
    assert r.returncode == 0, r.stderr
    s = json.loads((out / "summary.json").read_text())
    assert s["status"] == "complete"
    rm = s["remeshing"]
    n = (s["steps"] - 1) // EVERY
    assert n >= 3 and rm["remeshes"] == len(rm["events"])
    steps = [e["step"] for e in rm["events"]]
    assert [k for k in steps if k % EVERY == 0] == [EVERY * (k + 1) for k in range(n)]
    assert all(e["quality_before"] < 0.2 for e in rm["events"] if e["step"] % EVERY)
    assert all(e["quality_after"] > 0.35 for e in rm["events"])
    assert rm["transfer_energy"] == s["energy"]["remesh"]
    assert rm["transfer_energy"] == pytest.approx(sum(e["energy_lost"] for e in rm["events"]),
                                                  rel=1e-12, abs=1e-15)
    assert abs(rm["transfer_energy_share"]) < 0.01
    assert rm["mass_change_max"] < 1e-3
    assert abs(s["mass_lost_fraction"]) < 1e-12
    assert s["max_balance_error"] < 0.02
    assert 0.0 < rm["gmsh_s"] <= rm["wall_s"]
    assert rm["threshold"] == 0.2 and rm["every"] == EVERY
    hist = (out / "history.csv").read_text().splitlines()
    fc = float(hist[-1].split(",")[1])
    assert fc > 0.0


def test_remeshing_with_element_deletion_is_refused_in_one_line(tmp_path):
    """Remeshing replaces element deletion (no chip is deleted). The baseline keeps its element
    deletion here, so the run stops with exit 2 and one line naming the key, with no
    traceback and no result."""
    out = tmp_path / "r"
    r = cutbench("run", "baseline", *BASE, "--out", str(out), "--set",
                 "fem.effects.remeshing=true")
    lines = r.stderr.strip().splitlines()
    assert r.returncode == 2 and "Traceback" not in r.stderr
    assert len(lines) == 1 and "fem.effects.remeshing" in lines[0]
    assert not (out / "summary.json").exists()


def test_studies_label_the_method_fe_remesh():
    """A scene with the ``remeshing`` effect is labelled "FE-remesh" in the movies
    (:func:`studies.animate.run_label`) and in fig7's ladders (:func:`studies.fig7.pair_label`);
    without it the FE labels are unchanged."""
    from types import SimpleNamespace

    from cutting import scene as sc
    from studies.animate import run_label
    from studies.fig7 import pair_label

    rm = sc.load("baseline", ["fem.effects.element_deletion=false",
                              "fem.separation.model=cut_line", "fem.effects.remeshing=true"])
    plain = sc.load("baseline", ["fem.separation.model=cut_line"])
    assert run_label(rm, None, "fem").split(" · ")[1] == "FE-remesh"
    assert pair_label(SimpleNamespace(method="fem", scene=rm)).startswith("FE-remesh ")
    assert run_label(plain, None, "fem").split(" · ")[1] == "FE"
    assert pair_label(SimpleNamespace(method="fem", scene=plain)).startswith("FE separation")


def test_a_remesh_below_the_threshold_is_kept_only_if_better_and_waits(tmp_path):
    """Exact problem: the tiny run of the first test with the trigger at threshold 1.0. Every
    unstructured quad mesh has a smallest scaled Jacobian below 1, so the remesh is due before
    the first step and no new mesh can pass the threshold. The policy
    (:meth:`fem.run.FEEngine._remesh_if_due`): a new mesh replaces the old one only if its
    quality is better (recorded: quality_after > quality_before), a worse one is declined,
    and either way the next try waits until the quality has fallen to half of the better
    one's — so the run goes on to its end (status complete) with a handful of tries, not one
    per step (remeshing at every step compounds the transfers: rake0 at 6 across t0 did 11
    remeshes in 11 steps at quality 0.04, the elastic energy 1.07 → 22 J/m). The energy
    balance stays within the issue's 2 %."""
    out = tmp_path / "r"
    r = cutbench("run", "baseline", *BASE, "--out", str(out),
                 "--set", "fem.effects.element_deletion=false",
                 "--set", "fem.effects.remeshing.threshold=1.0")
    assert r.returncode == 0, r.stderr
    s = json.loads((out / "summary.json").read_text())
    assert s["status"] == "complete"
    rm = s["remeshing"]
    tries = rm["remeshes"] + rm["declined"]
    assert 1 <= tries < 20 and s["steps"] > 7000
    assert all(e["quality_after"] > e["quality_before"] for e in rm["events"])
    assert rm["below_threshold"] == rm["remeshes"]
    assert s["max_balance_error"] < 0.02


def test_resume_after_a_remesh_is_refused_in_one_line(tmp_path):
    """The tiny run of the first test, remeshed every 2000 steps, writes its checkpoint with
    the frame at half its travel (step ≈ 3800, after the first remesh). The checkpoint holds
    the state on the new mesh but not the mesh, so ``--resume`` must refuse it: exit 2, one
    line saying why, no traceback."""
    out = tmp_path / "r"
    args = ("run", "baseline", *BASE, "--out", str(out), "--set",
            "fem.effects.element_deletion=false", "--set", f"fem.effects.remeshing.every={EVERY}")
    assert cutbench(*args).returncode == 0
    assert (out / "checkpoint.npz").exists()
    r = cutbench(*args, "--resume")
    lines = r.stderr.strip().splitlines()
    assert r.returncode == 2 and "Traceback" not in r.stderr
    assert len(lines) == 1 and "cannot resume" in lines[0]
