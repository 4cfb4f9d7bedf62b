"""The speed levers of the SPH step keep the physics: the step's pair geometry, the measured
thread choice (issue 12)."""

from __future__ import annotations

import numba
import numpy as np
import pytest

from cutting import scene as sc
from cutting.threads import ThreadChooser, thread_cap
from sph.builder import build
from sph.smoothing_kernel import grad_factor, w_cubic

TWO = numba.config.NUMBA_NUM_THREADS >= 2


def _baseline(res=4, shift=True):
    """The baseline at ``res`` across t0 (636 particles at 4, with the elastic tool), its
    workpiece moved 1.2 fine spacings nearer the tool at t = 0: contact, friction and plastic
    flow within 200 steps (from the scene's own start, ~2000 steps of free flight first).
    ``shift=False`` switches the scene's particle shifting off: it moves the particles after
    the pair passes of the step, so the pair geometry read back after a step would not be
    that of the positions."""
    scene = sc.load("baseline", [] if shift else ["sph.effects.particle_shifting=false"]
                    ).with_resolution(res)
    sim = build(scene)
    sim.x[sim.body == sim.work, 0] += 1.2 * scene.fine_spacing
    sim.nl.build(sim.x, sim.h, sim.body)
    return sim


def _advance_into_contact(sim, steps):
    for _ in range(steps):
        sim.step()
    return sim


def test_pair_geometry_is_the_support_subset_of_the_list_with_its_kernel_values():
    """Problem: after any step, ``nl.pj[i, :nl.pn[i]]`` must be exactly the entries of
    ``nl.nbr[i, :nl.nn[i]]`` (same order) with ``r < 2 h_ij``, ``h_ij = (h_i + h_j)/2``, and
    ``pF``/``pW`` exactly ``grad_factor(r, h_ij)``/``w_cubic(r, h_ij)`` of those pairs — the
    values internal_force and conservative smoothing computed themselves before; checked
    against a direct evaluation for every particle of the baseline (:func:`_baseline`) after
    200 steps."""
    sim = _advance_into_contact(_baseline(shift=False), 200)
    nl = sim.nl
    gf, wc = grad_factor, w_cubic  # the compiled functions the kernels inline
    for i in range(sim.n):
        want = []
        for j in nl.nbr[i, :nl.nn[i]]:
            ex, ey = sim.x[i, 0] - sim.x[j, 0], sim.x[i, 1] - sim.x[j, 1]
            r = float(np.sqrt(ex * ex + ey * ey))  # as the kernels form it (not ** 2)
            hij = 0.5 * (sim.h[i] + sim.h[j])
            if r < 2.0 * hij:
                want.append((j, gf(r, hij), wc(r, hij)))
        k = nl.pn[i]
        assert k == len(want)
        assert [int(j) for j in nl.pj[i, :k]] == [w[0] for w in want]
        assert np.array_equal(nl.pF[i, :k], [w[1] for w in want])
        assert np.array_equal(nl.pW[i, :k], [w[2] for w in want])


@pytest.mark.skipif(not TWO, reason="needs 2 numba threads")
def test_state_does_not_depend_on_the_thread_count():
    """Problem: the thread chooser runs real steps of the run on different thread counts, so
    the state after a step must be bit for bit the same on 1 and 2 threads (every phase a
    race-free per-particle gather, particle shifting included). Baseline at 4 across t0, 300
    steps (past the first contact with the elastic tool): x, v, σ, ε̄p, T, the force and
    every energy term equal exactly."""
    a, b = _baseline(), _baseline()
    a.threads, b.threads = 1, 2
    _advance_into_contact(a, 300)
    _advance_into_contact(b, 300)
    assert a.energies()["plastic"] > 0.0  # the steps did cut
    for k in ("x", "v", "sig", "eqps", "T", "force", "reaction", "fc"):
        assert np.array_equal(getattr(a, k), getattr(b, k)), k
    assert a.energies() == b.energies()


@pytest.mark.skipif(not TWO, reason="needs 2 numba threads")
def test_a_run_with_the_measured_thread_choice_equals_a_one_thread_run(monkeypatch):
    """Problem: a simulation left to choose its threads (steps alternating 1 and 2 threads
    during calibration and re-checks, then the choice) must reach the same state as one fixed
    at 1 thread: baseline at 4 across t0 (:func:`_baseline`), 300 steps with a re-check every 100 steps."""
    monkeypatch.setenv("CUTBENCH_THREADS", "2")
    a = _baseline()
    a._chooser = ThreadChooser(2, warm=1, samples=3, recheck=100)
    b = _baseline()
    b.threads = 1
    seen = set()
    for _ in range(300):
        a.step()
        b.step()
        seen.add(a._threads)
    assert seen == {1, 2} and a._chooser.checks >= 3
    for k in ("x", "v", "sig", "eqps", "T", "force"):
        assert np.array_equal(getattr(a, k), getattr(b, k)), k
    rep = a.thread_report()
    assert rep["rule"] == "measured" and rep["chosen"] in (1, 2)
    assert set(rep["ms_per_step"]) == {"1", "2"}


def _feed(ch, ms):
    """Run the chooser's plan with step times ``ms[threads]`` [ms]; returns the steps fed."""
    n = 0
    while ch._plan:
        t = ch.threads_for_step()
        ch.record(t, 1e-3 * ms[t])
        n += 1
    return n


def test_thread_chooser_takes_a_second_thread_only_where_it_pays():
    """Problem: with step times 2.0 ms on 1 thread and 1.2 ms on 2, the chooser must pick 2;
    with 2.0 against 1.96 (2 % faster, under the 5 % margin) it must keep 1; with 2 threads
    slower (a loaded machine: 20 ms) it must keep 1. The calibration takes
    2 · (warm + samples) steps, the candidates interleaved."""
    for ms, want in (({1: 2.0, 2: 1.2}, 2), ({1: 2.0, 2: 1.96}, 1), ({1: 2.0, 2: 20.0}, 1)):
        ch = ThreadChooser(2, warm=2, samples=5)
        assert ch.candidates == [1, 2]
        order = [p[0] for p in ch._plan[::-1]]
        assert order[:4] == [1, 2, 1, 2]
        assert _feed(ch, ms) == 2 * (2 + 5)
        assert ch.chosen == want and ch.checks == 1
        assert ch.median_s == pytest.approx({1: 1e-3 * ms[1], 2: 1e-3 * ms[2]})


def test_thread_chooser_times_whole_cycles_of_a_periodic_step():
    """Problem: a step whose cost repeats every 4 steps (particle shifting every 4: the fourth
    step costs 3×; 2.0 ms a plain step on 1 thread, 1.2 ms on 2). With ``block = 4`` each
    sample is 4 consecutive steps on one candidate, so both medians are the cycle's mean,
    (3 + 1 + 1 + 1)/4 = 1.5× the plain step, exactly, and 2 threads are chosen; the plan is
    2 · (warm + samples) · 4 steps, each candidate's block starting where a cycle starts."""
    ch = ThreadChooser(2, warm=1, samples=3, block=4)
    base = {1: 2.0, 2: 1.2}
    i = 0
    while ch._plan:
        t = ch.threads_for_step()
        ch.record(t, 1e-3 * base[t] * (3.0 if i % 4 == 3 else 1.0))
        i += 1
    assert i == 2 * (1 + 3) * 4
    assert ch.chosen == 2
    assert ch.median_s == pytest.approx({1: 1.5e-3 * 2.0, 2: 1.5e-3 * 1.2}, rel=1e-12)
    assert ch.report()["block"] == 4


def test_thread_chooser_rechecks_and_follows_a_change_of_load():
    """Problem: a run that chose 2 threads on an idle machine must go back to 1 when the
    second core becomes busy (2 threads then 10× slower): after ``recheck`` steps on the
    choice the chooser measures again (1 warm + ``samples`` steps per candidate) and
    switches; the slow medians are not needed for more than that one re-check."""
    ch = ThreadChooser(2, warm=1, samples=3, recheck=10)
    _feed(ch, {1: 2.0, 2: 1.0})
    assert ch.chosen == 2
    for _ in range(9):
        ch.record(ch.threads_for_step(), 1e-3)
    assert not ch._plan  # not yet
    ch.record(ch.threads_for_step(), 1e-3)
    assert len(ch._plan) == 2 * (1 + 3)
    _feed(ch, {1: 2.0, 2: 20.0})
    assert ch.chosen == 1 and ch.checks == 2


def test_one_candidate_means_no_measuring(monkeypatch):
    """Problem: with a cap of one thread (``CUTBENCH_THREADS=1``, the study runner's setting
    for parallel cases) the chooser must not measure and always give 1; ``thread_cap`` reads
    the variable and never exceeds numba's threads."""
    monkeypatch.setenv("CUTBENCH_THREADS", "1")
    assert thread_cap() == 1
    ch = ThreadChooser()
    assert ch.candidates == [1] and not ch._plan and ch.threads_for_step() == 1
    ch.record(1, 1.0)
    assert ch.chosen == 1 and ch.report()["checks"] == 0
    monkeypatch.setenv("CUTBENCH_THREADS", "64")
    assert thread_cap() == numba.config.NUMBA_NUM_THREADS


def test_setting_threads_fixes_the_count():
    """Problem: ``sim.threads = n`` (the benchmark's fixed counts) must stop the measuring:
    every later step runs on n threads and the report says ``fixed``."""
    sim = _baseline()
    sim.threads = 1
    for _ in range(5):
        sim.step()
        assert numba.get_num_threads() == 1
    assert sim.thread_report() == {"rule": "fixed", "chosen": 1}


def test_smoothing_pass_equals_its_formula_with_failed_particles():
    """Problem: the branch-free, reassociated conservative-smoothing pass (:mod:`sph.smoothing`)
    must still be the Wen–Hicks–Swegle update it documents. On the baseline at 4 across t0
    after 200 steps (contact, graded spacings, the elastic tool), with a random velocity field,
    a random stress increment Δσ and every seventh particle failed, the reference is the
    direct sum over the step's pairs ``j`` of ``i`` (``nl.pj``, ``W = nl.pW``, S of the pass):

        v'_i = v_i + Σ_j J_ij e_ij / m_i,   J_ij = 2 c_v μ_ij ω_ij ((v_j − v_i)·e_ij) / |e_ij|²,
        e_ij = x_i − x_j,  μ_ij = m_i m_j / (m_i + m_j),  ω_ij = ½ W_ij (V_j/S_i + V_i/S_j);
        σ'_i = σ_i + Σ_j c V_j W_ij / S_i (Δσ_j − Δσ_i) over pairs with neither failed,

    and a failed particle keeps σ' = σ exactly. Agreement to 1e-12 of the largest change
    (the sums are reassociated: only their rounding may differ)."""
    from sph.smoothing import conservative_smoothing

    sim = _advance_into_contact(_baseline(), 200)
    nl, n = sim.nl, sim.n
    rng = np.random.default_rng(11)
    v = rng.normal(size=(n, 2))
    dsig = rng.normal(size=(n, 4)) * 1e6
    failed = (np.arange(n) % 7 == 0).astype(np.uint8)
    cv, c = 0.2, 0.3
    vo, so = np.zeros((n, 2)), np.zeros((n, 4))
    conservative_smoothing(sim.x, v, sim.vol, sim.minert, sim.sig, dsig, sim.S, np.empty(n),
                           nl.pj, nl.pn, nl.pW, cv, c, failed, sim.mat_id, sim.mats, vo, so,
                           np.zeros(n), np.zeros(n))
    m, V, S = sim.minert, sim.vol, sim.S
    dv_ref, ds_ref = np.zeros((n, 2)), np.zeros((n, 4))
    for i in range(n):
        for k in range(nl.pn[i]):
            j = nl.pj[i, k]
            w = nl.pW[i, k]
            e = sim.x[i] - sim.x[j]
            om = 0.5 * w * (V[j] / S[i] + V[i] / S[j])
            mu = m[i] * m[j] / (m[i] + m[j])
            dv_ref[i] += 2 * cv * mu * om * np.dot(v[j] - v[i], e) / np.dot(e, e) * e / m[i]
            if not failed[i] and not failed[j]:
                ds_ref[i] += c * V[j] * w / S[i] * (dsig[j] - dsig[i])
    assert np.abs(vo - (v + dv_ref)).max() <= 1e-12 * np.abs(dv_ref).max()
    assert np.abs(so - (sim.sig + ds_ref)).max() <= 1e-12 * np.abs(ds_ref).max()
    f = failed != 0
    assert np.array_equal(so[f], sim.sig[f])
    assert np.abs(ds_ref[~f]).max() > 0.0  # the blend did act on the others


def test_artificial_stress_tensor_is_the_tensile_part_of_sigma():
    """Problem: Monaghan's artificial stress ``R = −ε Σ_k ⟨σ_k⟩ n_k n_kᵀ / ρ²`` (σ_k, n_k the
    in-plane principal stresses and directions, ⟨·⟩ the positive part) from
    :func:`sph.forces.stress_matrix`, written without angles (``R = r₂ I + (r₁ − r₂) P₁``),
    equals the spectral form from ``numpy.linalg.eigh`` for 400 random in-plane stress states
    (both principal stresses tensile, both compressive, mixed, pure shear, isotropic) to 1e-12
    of |R|; and R = 0 on the particles of the body left out (the engine's tool)."""
    from sph.forces import stress_matrix

    rng = np.random.default_rng(3)
    n = 400
    sig = rng.normal(0.0, 300e6, (n, 4))
    sig[0, :] = [200e6, 200e6, 0.0, 0.0]  # isotropic tension: rr = 0
    sig[1, :] = [-50e6, -50e6, 0.0, 0.0]
    sig[2, :] = [0.0, 0.0, 0.0, 100e6]  # pure shear
    rho = rng.uniform(2600.0, 2800.0, n)
    A = np.zeros((n, 4))
    R = np.zeros((n, 3))
    eps = 0.3
    body = (np.arange(n) % 5 == 4).astype(np.int32)  # every fifth particle on body 1
    stress_matrix(sig, rho, None, A, R, eps, body, 1)
    assert np.all(R[body == 1] == 0.0) and np.abs(R[body == 0]).max() > 0.0
    stress_matrix(sig, rho, None, A, R, eps)
    for i in range(n):
        s = np.array([[sig[i, 0], sig[i, 3]], [sig[i, 3], sig[i, 1]]])
        w, q = np.linalg.eigh(s)
        want = -eps * (q * np.maximum(w, 0.0)) @ q.T / rho[i] ** 2
        got = np.array([[R[i, 0], R[i, 2]], [R[i, 2], R[i, 1]]])
        assert np.allclose(got, want, rtol=0.0, atol=1e-12 * max(np.abs(want).max(), 1.0))


def test_artificial_stress_power_four_equals_the_general_power():
    """Problem: the internal force with the usual exponent n = 4 (``as_n`` None: two
    squarings, compiled apart) equals the one with the general power ``f ** 4.0`` to 1e-12 of
    the largest force, on the baseline at 4 across t0 with artificial stress after 200 steps
    in contact; the artificial-stress term is not zero there, and its work, booked apart in
    ``as_w`` (the summary's ``dissipation.artificial_stress``), is ``−Δt (f_AS · v)`` per
    particle with ``f_AS`` the force with the term less the force without it (to 1e-9 of the
    largest value)."""
    from sph.physics import internal_force

    scene = sc.load("baseline", ["sph.effects.artificial_stress={epsilon = 0.3, exponent = 4.0}"]
                    ).with_resolution(4)
    sim = build(scene)
    sim.x[sim.body == sim.work, 0] += 1.2 * scene.fine_spacing
    sim.nl.build(sim.x, sim.h, sim.body)
    _advance_into_contact(sim, 200)
    nl = sim.nl

    def force(R, as_n, as_w):
        f = np.zeros_like(sim.force)
        internal_force(sim.x, sim.v, sim.vol, sim.mass, sim.rho, sim.h, sim.c0, sim.A, nl.pj,
                       nl.pn, nl.pF, nl.pW, f, sim.av, np.zeros(sim.n), R, as_n,
                       1.0 / sim.h_over_dx, np.zeros(sim.n), sim.dt, None, None, as_w)
        return f

    w = np.zeros(sim.n)
    f4, fg, f0 = force(sim.R, None, w), force(sim.R, 4.0, np.zeros(sim.n)), force(None, None, None)
    scale = np.abs(f4).max()
    assert np.abs(f4 - fg).max() <= 1e-12 * scale
    assert np.abs(f4 - f0).max() > 1e-6 * scale
    want = -sim.dt * np.sum((f4 - f0) * sim.v, axis=1)
    assert np.abs(want).max() > 0.0
    assert np.abs(w - want).max() <= 1e-9 * np.abs(want).max()
