r"""The remeshing policy of :meth:`fem.run.FEEngine._remesh_if_due` below the quality
threshold (the mesh itself replaced by stubs: only the decisions are tested)."""

import types

import pytest

pytestmark = pytest.mark.fem


class _Report:
    def as_dict(self):
        return {}


def _engine(monkeypatch, qualities, new_meshes):
    """An FEEngine with no model: ``needs_remesh`` reads the next of ``qualities`` (the old
    mesh's smallest scaled Jacobian) and says due below the trigger; ``remesh_engine`` offers
    the next of ``new_meshes`` (its quality) and replaces the model only if it reaches
    ``accept`` (as the real one does)."""
    import fem.remesh as R
    import fem.remesh_scene as RS
    from fem.run import FEEngine

    e = object.__new__(FEEngine)
    e.remeshing = {"threshold": 0.2, "every": None}
    e.remeshes = []
    e.model = types.SimpleNamespace(step_count=0, time=0.0, q=None)
    qs, news = iter(qualities), iter(new_meshes)

    def needs(model, threshold=0.2, every=None):
        if model.q is not None:  # just remeshed: the new mesh's quality
            q, model.q = model.q, None
            return q < threshold, q
        q = next(qs)
        return q < threshold, q

    def remesh(engine, accept=None):
        q = next(news)
        if accept is not None and q < accept:
            return None
        engine.model.q = q
        return _Report()

    monkeypatch.setattr(R, "needs_remesh", needs)
    monkeypatch.setattr(RS, "remesh_engine", remesh)
    return e


def test_a_worse_mesh_is_declined_and_the_next_try_waits(monkeypatch):
    """Exact sequence: the old mesh falls to 0.19 (< 0.2: due); the new mesh would be 0.07,
    worse: declined (no remesh recorded, run goes on), next try below 0.095; at 0.12 not
    due; at 0.09 due, the new mesh 0.15 is better: it replaces the old (recorded), next try
    below 0.075; at 0.07 due, new 0.03 is worse and the old 0.07 is above REMESH_FLOOR 0.05:
    declined, next try below 0.035."""
    e = _engine(monkeypatch, [0.19, 0.12, 0.09, 0.07], [0.07, 0.15, 0.03])
    assert e._remesh_if_due() and e.declined == 1 and not e.remeshes
    assert e._trigger == pytest.approx(0.095)
    assert e._remesh_if_due() and e.declined == 1  # 0.12: not due
    assert e._remesh_if_due() and len(e.remeshes) == 1
    assert e.remeshes[0]["quality_after"] == 0.15 and e._trigger == pytest.approx(0.075)
    assert e._remesh_if_due() and e.declined == 2
    assert e._trigger == pytest.approx(0.035)


def test_a_good_mesh_resets_the_trigger(monkeypatch):
    """Exact sequence: due at 0.19, the new mesh 0.45 ≥ 0.2 replaces the old and the trigger
    is the threshold again (0.2)."""
    e = _engine(monkeypatch, [0.19], [0.45])
    assert e._remesh_if_due() and len(e.remeshes) == 1 and e._trigger == 0.2
