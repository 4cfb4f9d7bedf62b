"""``cutbench report``: every study at one level, then ``reports/README.md``, the index that
puts the report's figure captions beside the reproduced figures. A study with
``in_report = False`` (:class:`studies.base.Study`) is not built here, only linked: it is built
by ``cutbench study NAME``.

The cases of all studies run first, in one pool of ``jobs`` workers, longest estimated first
(:func:`studies.runner.run_cases`); each study then reads its cases from the cache, runs its
other measurements and writes its folder."""

from __future__ import annotations

import os
import sys
import time
from pathlib import Path

from studies.base import LEVELS, report_study
from studies.registry import studies
from studies.runner import run_cases


def build_all(level: str, *, jobs: int = 1, root="runs/cache", reports="reports",
              report_only: bool = False, executor=None) -> dict:
    reg = studies()
    heads = {}
    t0 = time.perf_counter()
    skipped = {n: st for n, st in reg.items() if not st.in_report}
    reg = {n: st for n, st in reg.items() if st.in_report}
    if not report_only:
        # every study's cases in one pool, longest first, so the workers stay busy across the
        # studies (a study's own cases are then read from the cache); its other measurements
        # (Study.measure, e.g. a benchmark) run afterwards, with no case beside them
        pool: dict = {}
        for st in reg.values():
            for c in st.cases(level):
                pool.setdefault(c.folder(Path(root)), c)
        print(f"[report] {len(pool)} cases of {len(reg)} studies", file=sys.stderr, flush=True)
        run_cases(list(pool.values()), root, jobs=jobs, executor=executor,
                  name=f"report/{level}")
    for k, (name, st) in enumerate(reg.items()):
        print(f"[report {k + 1}/{len(reg)}] {name}: {st.title}", file=sys.stderr, flush=True)
        if not report_only:  # its cases ran in the pool (a crashed one is not run again)
            st.measure(level, Path(root))
        heads[name] = report_study(st, level, root=root, reports=reports)
    lines = ["# cutbench reports", "",
             f"Level **{level}**; this build took {time.perf_counter() - t0:.0f} s (cases already "
             "in the cache are read, not rerun) with "
             f"`cutbench report --level {level}`. Each study folder holds its README (figures, "
             "tables, provenance), the PNGs and the CSV tables.", "",
             "| study | reproduces (SAND97-1961 caption) | report |", "|---|---|---|"]
    for name, st in reg.items():
        cap = st.figure or f"— ({st.title})"
        lines.append(f"| {name} | {cap} | [{name}/README.md]({name}/README.md) |")
    for name, st in skipped.items():
        lines.append(f"| {name} | — ({st.title}; not built here: `cutbench study {name} "
                     f"--level {level}`) | [{name}/README.md]({name}/README.md) |")
    # the levels' trees: quick at the top, the others in sub-folders named by level
    top = Path(reports) if level == "quick" else Path(reports).parent
    others = {lv: top if lv == "quick" else top / lv for lv in LEVELS if lv != level}
    links = [f"[{lv}]({os.path.relpath(p / 'README.md', reports)})"
             for lv, p in others.items() if (p / "README.md").exists()]
    if links:
        lines += ["", "Other levels: " + ", ".join(links) + "."]
    lines.append("")
    Path(reports).mkdir(parents=True, exist_ok=True)
    (Path(reports) / "README.md").write_text("\n".join(lines))
    return heads
