"""accuracy_cost's memory panel (:func:`studies.accuracy_cost.memory_worth_plotting`)."""

from cutting.estimate import MEMORY
from studies.accuracy_cost import memory_worth_plotting


def test_memory_is_plotted_only_above_the_process_floor():
    """Problem: a ladder whose runs' own memory (count × the measured bytes per particle,
    :data:`cutting.estimate.MEMORY`) is a share q of the peak. With 5,730 particles at
    1.541 KiB each (8.6 MiB) and a 224.5 MiB peak, q = 3.8 %: not plotted, and the reason names
    that share. With 300,000 particles (451 MiB) and a 700 MiB peak, q = 64 % ≥ 25 %: plotted."""
    per = MEMORY["sph"][1] / 1024 ** 2  # MiB per particle
    small = {"sph": [(12, {"n_particles": 5730, "peak_rss_mb": 224.5})]}
    ok, why = memory_worth_plotting(small)
    q = 5730 * per / 224.5
    assert not ok and f"{100 * q:.1f} %" in why and "process floor" in why
    big = {"sph": [(12, {"n_particles": 5730, "peak_rss_mb": 224.5}),
                   (90, {"n_particles": 300_000, "peak_rss_mb": 700.0})]}
    assert 300_000 * per / 700.0 >= 0.25
    assert memory_worth_plotting(big) == (True, "")
