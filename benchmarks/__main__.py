"""``python -m benchmarks [sph|fem|rings|all]`` (default all): print the performance figures."""

import sys


def main(argv=None) -> int:
    which = (argv if argv is not None else sys.argv[1:]) or ["all"]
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
