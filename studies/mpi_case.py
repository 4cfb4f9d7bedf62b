"""One study case under MPI: ``mpiexec -n R python -m studies.mpi_case RUN_FN SCENE.toml METHOD
FOLDER`` (started by :func:`studies.runner._worker` for a case with ``ranks`` > 1). Every rank
runs ``RUN_FN(scene, method, folder, resume=False, progress=False)``; rank 0 writes the result
folder. Bad input or a refusal (SPH, FE-remesh under MPI): one line on stderr, exit 2."""

from __future__ import annotations

import sys

from cutting import scene as sc
from cutting.errors import SceneError
from cutting.ranks import is_root


def main(argv=None) -> int:
    from studies.runner import _load_fn

    run_fn, toml, method, folder = (sys.argv[1:] if argv is None else argv)[:4]
    try:
        _load_fn(run_fn)(sc.load(toml), method, folder, resume=False, progress=False)
    except SceneError as exc:
        if is_root():
            print(f"cutbench: error: {exc}", file=sys.stderr)
        return 2
    return 0


if __name__ == "__main__":
    sys.exit(main())
