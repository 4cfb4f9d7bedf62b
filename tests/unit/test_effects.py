"""The effects registry: every name DESIGN.md lists, with a meaning and its engines."""

from cutting import effects as fx

DESIGN_NAMES = ["plasticity", "failure", "element_deletion", "friction", "elastic_tool",
                "artificial_viscosity", "conservative_smoothing", "artificial_stress",
                "kernel_correction", "mass_scaling"]


def test_registry_has_every_design_effect_with_meaning_and_engines():
    for name in DESIGN_NAMES:
        e = fx.REGISTRY[name]
        assert e.meaning and e.engines
        for eng in e.engines:
            for p in e.params[eng].values():
                assert p.doc
    assert fx.REGISTRY["element_deletion"].engines == ("fem",)
    # the FE element (B-bar Q1, full 2×2 deviatoric integration) has no hourglass modes
    assert "hourglass_control" not in fx.REGISTRY
    for sph_only in ("conservative_smoothing", "artificial_stress", "kernel_correction"):
        assert fx.REGISTRY[sph_only].engines == ("sph",)


def test_resolve_fills_defaults_and_checks_requires():
    out = fx.resolve({"plasticity": {}, "mass_scaling": {"factor": 4}}, {}, "sph")
    assert out["mass_scaling"] == {"factor": 4.0}
    try:
        fx.resolve({"failure": {}}, {}, "fem")
    except fx.SceneError as e:
        assert "plasticity" in str(e)
    else:
        raise AssertionError("failure without plasticity must be refused")


def test_engine_tables_match_the_registry():
    """Each engine's effect table has a row for exactly the effects the registry gives it;
    an effect row checkpoints only arrays it allocates itself, reads only parameters the
    registry gives the effect in that engine, and names only kernels that have a place in the
    engine's step order."""
    from fem.effects import TABLE as FEM
    from sph.effects import TABLE as SPH

    for table in (SPH, FEM):
        want = {n for n, e in fx.REGISTRY.items() if table.engine in e.engines}
        assert set(table.effects()) == want, table.engine
        for row in table.rows:
            if row.effect is not None:
                assert set(row.checkpoint) <= set(row.arrays), row.effect
                declared = set(fx.REGISTRY[row.effect].params[table.engine])
                assert set(row.params) <= declared, (table.engine, row.effect)
            for k in ([] if callable(row.kernels) else row.kernels):
                assert k in table.order, (table.engine, k)
