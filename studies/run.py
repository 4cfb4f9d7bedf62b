"""Run one scene with one method: the single entry point the CLI and the study runner call.

``run_scene(scene, method, out)`` dispatches to ``sph.run`` or ``fem.run`` (imported only when
asked for: the FE import wall), which write the result folder of :mod:`cutting.results` and
return its summary. Each engine module exposes::

    run(scene: cutting.Scene, out: pathlib.Path, *, resume: bool = False,
        progress: bool = True) -> dict        # the summary written to out/summary.json

Both are adapters over the one run driver, :func:`cutting.driver.drive`, and each offers
``estimated_dt(scene)``, its first stable step by its own rule, for :func:`estimate`.
"""

from __future__ import annotations

import importlib
from pathlib import Path

from cutting.errors import SceneError
from cutting.ranks import check_ranks


def default_out(scene, method: str) -> Path:
    """``runs/<scene>-<method>-r<cells>-<hash>`` under the current folder."""
    return Path("runs") / f"{scene.name}-{method}-r{scene.resolution.cells_across_t0}-{scene.hash}"


def engine(method: str):
    """The engine module for ``method`` (raises SceneError when it is not available)."""
    if method not in ("sph", "fem"):
        raise SceneError(f"unknown method {method!r} (methods: sph, fem)", key="--method")
    try:
        mod = importlib.import_module(f"{method}.run")
    except ModuleNotFoundError as exc:
        if exc.name in (f"{method}.run", method):
            raise SceneError(f"the {method} engine is not built yet", key="--method") from None
        raise
    return mod


def run_scene(scene, method: str, out=None, *, resume: bool = False, progress: bool = True
              ) -> dict:
    """Run ``scene`` with ``method`` into ``out`` (default :func:`default_out`)."""
    scene.check_method(method)
    check_ranks(scene, method, resume=resume)  # under mpiexec: what stays serial is refused
    out = Path(out) if out is not None else default_out(scene, method)
    return engine(method).run(scene, out, resume=resume, progress=progress)


#: where each engine's ``estimated_dt(scene)`` is (modules without dolfinx: a study runner
#: estimating its cases stays small, and so do the workers it starts)
STEP_RULES = {"sph": "sph.run", "fem": "fem.timestep"}


def estimate(scene, method: str):
    """The run's size and time before it starts (:func:`cutting.estimate.estimate`), its step by
    the engine's own rule (``estimated_dt`` of :data:`STEP_RULES`)."""
    from cutting.estimate import estimate as estimate_run

    if method not in STEP_RULES:
        engine(method)  # raises the unknown-method error
    rule = importlib.import_module(STEP_RULES[method]).estimated_dt
    return estimate_run(scene, method, rule(scene))
