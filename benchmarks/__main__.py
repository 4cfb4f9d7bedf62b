"""``python -m benchmarks [NAME] [OPTIONS]``: print the performance figures.

NAME is one of :data:`BENCHMARKS` (``sph``, ``fem``, ``rings``) or ``all`` (the default: each in
turn, with its default sizes). OPTIONS go to that benchmark alone (``python -m benchmarks NAME
--help`` lists them); every benchmark takes ``--json``: print one JSON object instead of the
table (``all --json``: one object keyed by benchmark name).

``python -m benchmarks effects [OPTIONS]``: the per-step cost of each effect, interleaved in one
process (:mod:`benchmarks.effect_bench`, ``--help`` for its options, ``--json``); not in ``all``.

``python -m benchmarks mpi [OPTIONS]``: the FE step's cell-steps/s serially and on ``--ranks``
MPI ranks, and the speed-up (:mod:`benchmarks.mpi_bench`); not in ``all``.

Each benchmark module offers ``parser()`` (its ``argparse`` options), ``measure(args) -> dict``
(the figures, JSON-ready) and ``show(result)`` (the table); :func:`bench_main` is their common
``main``.
"""

import importlib
import json
import sys

#: benchmark name → module (add a line to add a benchmark)
BENCHMARKS = {
    "sph": "benchmarks.sph_bench",
    "rings": "benchmarks.rings_bench",
    "fem": "benchmarks.fem_bench",
}


def bench_main(mod, argv=None) -> int:
    """Parse ``argv`` with ``mod.parser()``, measure, and print the table or (``--json``) one
    JSON object."""
    args = mod.parser().parse_args(argv)
    result = mod.measure(args)
    if args.json:
        print(json.dumps(result, allow_nan=False, default=float))
    else:
        mod.show(result)
    return 0


def main(argv=None) -> int:
    argv = list(sys.argv[1:] if argv is None else argv)
    name = argv.pop(0) if argv and not argv[0].startswith("-") else "all"
    if name == "effects":
        from benchmarks import effect_bench

        return effect_bench.main(argv) or 0
    if name == "mpi":
        from benchmarks import mpi_bench

        return bench_main(mpi_bench, argv)
    if name not in BENCHMARKS and name != "all":
        print(f"benchmarks: error: unknown benchmark {name!r} (benchmarks: "
              f"{', '.join(BENCHMARKS)}, all)", file=sys.stderr)
        return 2
    if name != "all":
        return bench_main(importlib.import_module(BENCHMARKS[name]), argv)
    if argv not in ([], ["--json"]):
        print("benchmarks: error: 'all' takes only --json (give a benchmark's name to pass it "
              "options)", file=sys.stderr)
        return 2
    mods = {n: importlib.import_module(m) for n, m in BENCHMARKS.items()}
    if argv:
        print(json.dumps({n: mod.measure(mod.parser().parse_args([])) for n, mod in mods.items()},
                         allow_nan=False, default=float))
        return 0
    for mod in mods.values():
        bench_main(mod, [])
    return 0


if __name__ == "__main__":
    sys.exit(main())
