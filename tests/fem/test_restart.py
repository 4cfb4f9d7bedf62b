r"""A run that goes on after one remesh (:func:`fem.restart.restart`): load and energy books."""

import math

import numpy as np
import pytest

from tests.fem.helpers import al, block_model, platen_bcs, platen_compression, smooth_ramp

pytestmark = pytest.mark.fem

H = 1e-3
SY = 300e6
BOTTOM_TAG, TOP_TAG = 11, 12


def _run(remesh_at):
    """The locking problem of ``tests/fem/test_plastic_contact.py`` (perfectly plastic
    σ_y = 300 MPa, ν = 0.49, plane strain, 8×8 distorted quads, bottom stuck, top pressed by
    a frictionless platen to 1.5 %), remeshed once when the time passes ``remesh_at`` × t_end
    (None: never) at 0.11 mm and restarted with the transferred state. Returns (mean top
    pressure over the last 20 % / (2σ_y/√3), largest |balance error| (a fraction of the
    external work) over the second half of the run, the energies at the end, the restart's report)."""
    from cutting.laws import material_row
    from fem import remesh as R
    from fem import restart as RS

    mat = al(yield_stress=SY, hardening_coefficient=0.0, luders_strain=0.0, poisson_ratio=0.49,
             critical_tearing=None)
    m = block_model(8, 8, H, H, mat, perturb=0.2, seed=3)
    bottom, top, V0 = platen_compression(m, mat, H)
    t_end = 0.015 * H / V0 / 0.85
    loads, worst, report = [], 0.0, None
    while m.time < t_end:
        if remesh_at is not None and report is None and m.time > remesh_at * t_end:
            b = R.remesh(m.x, m.cells, m.sign0, {1: np.arange(m.nc)}, lambda x, y: 0.11 * H,
                         {BOTTOM_TAG: bottom, TOP_TAG: top})
            sets = {}

            def setup(new, bundle, sets=sets):
                bt = new.nodes_of_facets(bundle.facet_tags.find(BOTTOM_TAG))
                tp = new.nodes_of_facets(bundle.facet_tags.find(TOP_TAG))
                platen_bcs(new, bt, tp)
                sets.update(top=tp, bottom=bt)

            m.v_bc[top, 1] = -V0 * smooth_ramp(m.time, 0.3 * t_end)
            m, _, report = RS.restart(m, b, [material_row(mat, plastic=True)], setup=setup)
            top, bottom = sets["top"], sets["bottom"]
        m.v_bc[top, 1] = -V0 * smooth_ramp(m.time, 0.3 * t_end)
        assert m.step()
        if m.time > 0.5 * t_end:  # after the remesh; early on W_ext ≈ 0 scales the error up
            worst = max(worst, abs(m.energies()["balance_error"]))
        if m.time > 0.8 * t_end:
            width = m.area.sum() / m.x[top, 1].mean()
            loads.append(-m.reaction[top, 1].sum() / width)
    return float(np.mean(loads)) / (2 * SY / math.sqrt(3)), worst, m.energies(), report


def test_run_goes_on_after_a_remesh_with_its_energy_booked():
    """Exact problem: the locking test's compression (limit load P = 2σ_y/√3 × width, see
    ``tests/fem/test_plastic_contact.py``) remeshed once at 40 % of its time — inside the
    plastic flow — and carried on to the end on the new, unstructured mesh.

    Checks: the limit load after the remesh is within 3 % of the exact one (the locking
    test's tolerance: the restarted B-bar model neither locks nor loses the load); the energy
    lost by the transfer is booked (``Energies.remesh``, in 'other') and is below 1 % of the
    stored energy; over the second half of the run the balance error of the remeshed run
    stays within 0.2 % (of the external work) of the straight run's (the books close across
    the restart: an unbooked transfer change or lost pending work would show there); the
    interpolated mass is within 1e-5 of the old (the issue allows 1e-3), the corrected mass
    equal to it (1e-12)."""
    ratio0, worst0, e0, _ = _run(None)
    ratio, worst, e, rep = _run(0.4)
    print({"straight": (ratio0, worst0), "remeshed": (ratio, worst), "report": rep.as_dict(),
           "remesh_term": e["other"] - e["penalty"] - e["mass_lost"] - e["released"]})
    assert ratio == pytest.approx(1.0, abs=0.03)
    assert abs(rep.energy_lost) < 0.01 * (rep.elastic_old + rep.kinetic_old)
    assert abs(rep.mass_change) < 1e-5
    assert rep.mass_new == pytest.approx(rep.mass_old, rel=1e-12)
    assert worst < worst0 + 0.002


def test_baseline_cut_goes_on_past_a_remesh():
    """The baseline scene at 4 cells across t0 with the parting-row separation and no element
    deletion (``fem.effects.element_deletion=false``, ``fem.separation.model=cut_line``: the
    set-up whose Q1 mesh inverts in front of the tool, see ``cutting/scenes/baseline.toml``),
    cut until the minimum scaled Jacobian falls below 0.2 (:func:`fem.remesh.needs_remesh`),
    remeshed once (:func:`fem.remesh_scene.remesh_engine`) and cut on for 2000 more steps.

    Checks: the remesh restores the quality (> 0.35: a fresh gmsh mesh); the run goes on
    without distortion; the transfer's energy change is booked in ``Energies.remesh`` and is
    at most 0.2 η of the stored (kinetic + elastic) energy, η the stress variation within the
    old cells (:func:`tests.fem.test_transfer.stress_variation`; the transfer is exact for a
    stress linear per cell, so its error is O(η) — the bound and constant of the plastic-block
    test there). Measured here: η = 0.106; energy change 1.02 % of the stored energy with the
    limiter (:mod:`fem.transfer`), 0.57 % without it — the limiter clips the stress
    components the DG-Q1 evaluation carried beyond their old patch's range, which removes
    elastic energy (−1.5 % against −0.8 % unlimited); the interpolated mass (both bodies)
    is within 1e-3 of the chip layer's mass, ρ t0 × the workpiece length (the issue's limit),
    and after the per-body correction of :mod:`fem.restart` the mass is the old one (1e-12);
    the energy
    balance error stays below 1 % of the external work; the clamp force is finite and pushes
    the tool back (Fc > 0)."""
    from cutting import scene as sc
    from fem import remesh as R
    from fem.remesh_scene import remesh_engine
    from fem.run import FEEngine
    from tests.fem.test_transfer import stress_variation

    scene = sc.load("baseline", ["resolution.cells_across_t0=4",
                                 "fem.effects.element_deletion=false",
                                 "fem.separation.model=cut_line"])
    eng = FEEngine(scene)
    for _ in range(40000):
        due, q = R.needs_remesh(eng.model)
        if due:
            break
        assert eng.step() is None
    assert due
    eta = stress_variation(eng.model)
    rep = remesh_engine(eng)
    assert R.needs_remesh(eng.model)[1] > 0.35
    assert eng.model.energy.remesh == pytest.approx(rep.energy_lost, rel=1e-12)
    assert abs(rep.energy_lost) <= 0.2 * eta * (rep.kinetic_old + rep.elastic_old)
    chip = scene.material.density * scene.t0 * scene.workpiece.length
    assert abs(rep.mass_interpolated - rep.mass_old) < 1e-3 * chip
    assert rep.mass_new == pytest.approx(rep.mass_old, rel=1e-12)
    assert eng.model.total_mass() == pytest.approx(rep.mass_old, rel=1e-12)
    for _ in range(2000):
        assert eng.step() is None
    e = eng.energies()
    print({"report": rep.as_dict(), "energies": e, "loads": eng.loads()["clamp"]})
    assert abs(e["balance_error"]) < 0.01
    fc = eng.loads()["clamp"][0]
    assert math.isfinite(fc) and fc > 0.0
