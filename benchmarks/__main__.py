"""``python -m benchmarks [sph|fem|rings|all]`` (default all): print the performance figures.

``python -m benchmarks effects [OPTIONS]``: the per-step cost of each effect, interleaved in one
process (:mod:`benchmarks.effect_bench`; ``--help`` for its options, ``--json``)."""

import sys


def main(argv=None) -> int:
    which = (argv if argv is not None else sys.argv[1:]) or ["all"]
    if which[0] == "effects":
        from benchmarks import effect_bench

        effect_bench.main(which[1:])
        return 0
    if any(w in ("sph", "all") for w in which):
        from benchmarks import sph_bench

        sph_bench.main()
    if any(w in ("rings", "all") for w in which):
        from benchmarks import rings_bench

        rings_bench.main()
    if any(w in ("fem", "all") for w in which):
        from benchmarks import fem_bench

        fem_bench.main()
    return 0


if __name__ == "__main__":
    sys.exit(main())
