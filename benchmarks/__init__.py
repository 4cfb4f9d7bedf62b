"""Performance harness (not timed tests): ``python -m benchmarks [sph|fem|rings|effects|all]``."""
