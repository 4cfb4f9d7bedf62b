"""Studies: declared cases, run through the runner, reports that only read results.

A :class:`Study` names the report figure it reproduces, declares its cases for a level
(``quick``: minutes on two cores; ``full``: the report's resolutions, hours) and writes its report
folder from the cached results. Writing a report never runs a simulation: :func:`run_study`
runs the missing cases (and the study's own measurements, :meth:`Study.measure`) first,
:func:`report_study` only reads.
"""

from __future__ import annotations

import csv
import datetime
import json
import os
from dataclasses import dataclass, field
from pathlib import Path

from cutting import integrity, results
from studies.runner import Case, code_version, run_cases

#: Scene overrides applied to every case of a level. Quick: mass scaling ×25 (time step ×5;
#: ρV²/σ_y = 0.023, still quasi-static) so the whole quick report fits in minutes on 2 cores.
#: the levels, cheapest first: ``quick`` (the demo, below the field's routine 10 particles
#: across t0, mass scaling ×25), ``standard`` (10–40 across t0, mass scaling ×4: issue 12),
#: ``full`` (the scenes as written)
LEVELS = ("quick", "standard", "full")


def reports_folder(level: str) -> str:
    """Where a level's reports go by default: ``reports`` for quick (the demo's, committed),
    ``reports/<level>`` for the others, so they stand beside the quick ones."""
    return "reports" if level == "quick" else f"reports/{level}"


LEVEL_OVERRIDES = {"quick": ("effects.mass_scaling={factor = 25}",),
                   "standard": ("effects.mass_scaling={factor = 4}",), "full": ()}


#: The override by which a study's cases stop at steady (:mod:`cutting.stop`: once the chip
#: has formed and Fc, Ft are steady with a standard error below 2 %), on for every level.
#: A study whose report needs the scene's whole travel passes ``stop_at_steady=False``.
STOP_AT_STEADY = "outputs.stop_at_steady=true"


def level_scene(ref: str, level: str, resolution: int, extra=(), *, stop_at_steady=True):
    """Scene ``ref`` at ``resolution`` with the level's overrides, :data:`STOP_AT_STEADY`
    (unless ``stop_at_steady`` is False) and ``extra`` ones."""
    from cutting import scene as sc

    stop = (STOP_AT_STEADY,) if stop_at_steady else ()
    return sc.load(ref, [*LEVEL_OVERRIDES[level], *stop, *extra,
                         f"resolution.cells_across_t0={int(resolution)}"])


def stopped_note(rep, done: dict) -> None:
    """One line in the report naming the runs that stopped at steady, with their travel."""
    runs = [f"{c.label or c.scene.name} at {s['travel_done'] / c.scene.t0:.2g} t0 of "
            f"{c.scene.process.travel / c.scene.t0:.2g}" for c, s in done.items()
            if s.get("stopped_at_steady")]
    if runs:
        rep.text("Stopped at steady (cutting.stop: the chip formed, Fc and Ft steady with a "
                 "standard error under the tolerance; their steady values are over the "
                 "travel run, their pictures at its end): " + "; ".join(runs) + ".")
        rep.text()
#: short names of the numerical dissipation terms of a summary's ``work_shares`` (a negative
#: share is energy the term fed in: the artificial stress, "AS", in plastic flow)
DISSIPATION_NAMES = {"artificial_viscosity": "AV", "conservative_smoothing": "CS",
                     "bulk_viscosity": "bulk visc.", "particle_shifting": "shift",
                     "artificial_stress": "AS"}


def percent(share):
    """A share as a percentage, None when the run has none (the tables leave it blank)."""
    return None if share is None else 100.0 * float(share)


def dissipation(summary: dict) -> str:
    """The share of the input work each numerical term dissipated, e.g. ``AV 12 %, CS 2.1 %``
    (from ``work_shares`` of a run's summary; '—' when it has none)."""
    ws = summary.get("work_shares") or {}
    parts = [f"{DISSIPATION_NAMES.get(k[12:], k[12:])} {100 * v:.3g} %"
             for k, v in ws.items() if k.startswith("dissipation.")]
    return ", ".join(parts) or "—"


def chip_pieces(summary: dict) -> str:
    """Chip continuity of a run: connected pieces and the failed share inside the chip body,
    e.g. ``1 (0.4 % failed)``; '—' without a chip."""
    n = summary.get("chip_components")
    if n is None:
        return "—"
    f = summary.get("failed_in_chip_share")
    return f"{n}" + ("" if f is None else f" ({100 * f:.2g} % failed)")


def steady_value(summary: dict, key: str, scale: float = 1e-3):
    """The steady value of ``key`` × ``scale``; without a steady window the mean of the last
    window, marked, e.g. ``'312 (last window, not steady: Fc drifts 12 %)'``; None without
    either."""
    st = summary.get("steady")
    if st and st.get(key) is not None:
        return st[key] * scale
    last = summary.get("last_window")
    if last and last.get(key) is not None:
        return (f"{last[key] * scale:.4g} (last window, not steady: Fc drifts "
                f"{last['Fc_drift_percent']:.0f} %)")
    return None


CACHE = Path("runs") / "cache"
REPORTS = Path("reports")


@dataclass
class Report:
    """A study's report folder being written: Markdown, figures, tables, provenance."""

    folder: Path
    title: str
    lines: list[str] = field(default_factory=list)

    def __post_init__(self):
        self.folder.mkdir(parents=True, exist_ok=True)

    def text(self, s: str = ""):
        self.lines.append(s)

    def figure(self, name: str, caption: str) -> Path:
        """Path for a PNG and its Markdown entry (the caller saves the image there)."""
        self.lines += [f"![{caption}]({name})", "", f"*{caption}*", ""]
        return self.folder / name

    def table(self, name: str, header: list[str], rows: list[list], caption: str = ""):
        """A Markdown table in the README and the same rows as ``name``.csv."""
        with open(self.folder / f"{name}.csv", "w", newline="") as f:
            w = csv.writer(f)
            w.writerow(header)
            w.writerows(rows)
        if caption:
            self.lines += [f"**{caption}** ([{name}.csv]({name}.csv))", ""]
        self.lines.append("| " + " | ".join(header) + " |")
        self.lines.append("|" + "---|" * len(header))
        for r in rows:
            self.lines.append("| " + " | ".join(_cell(x) for x in r) + " |")
        self.lines.append("")

    def write(self, provenance: dict):
        with open(self.folder / "provenance.json", "w") as f:
            json.dump(provenance, f, indent=2)
        prov = ["", "## Provenance", "",
                f"- level: {provenance.get('level')}",
                f"- git commit: {provenance.get('git_commit')}",
                f"- code versions: {provenance.get('code_versions')}",
                f"- machine: {provenance.get('machine')}",
                f"- written: {provenance.get('written')}",
                f"- cases: {len(provenance.get('cases', []))} (scene hashes and wall times in "
                "[provenance.json](provenance.json))", ""]
        (self.folder / "README.md").write_text("\n".join([f"# {self.title}", "", *self.lines,
                                                          *prov]))


def _cell(x) -> str:
    if isinstance(x, float):
        return f"{x:.4g}" if x == x else "—"
    return "" if x is None else str(x)


class Study:
    """Base class: subclasses set ``name``, ``title``, ``figure`` and implement ``cases`` and
    ``write``."""

    name = "study"
    title = ""
    figure = ""  # the report's caption of the figure reproduced (or '' for extensions)
    methods: tuple[str, ...] = ("sph",)
    #: False: built only by ``cutbench study NAME`` (too costly for ``cutbench report``, i.e.
    #: ``make demo``); the index still links its folder
    in_report: bool = True

    def cases(self, level: str) -> list[Case]:
        raise NotImplementedError

    def write(self, rep: Report, done: dict[Case, dict], root: Path, level: str) -> dict:
        """Fill the report from the finished cases; return headline numbers (for the index)."""
        raise NotImplementedError

    def measure(self, level: str, root: Path) -> None:
        """Measurements other than cases (e.g. a benchmark), run after the cases and stored
        under ``root`` for :meth:`write` to read; none by default."""


def provenance(study: Study, level: str, done: dict[Case, dict], root: Path) -> dict:
    return {
        "study": study.name,
        "level": level,
        "git_commit": results.git_commit(),
        "code_versions": {m: code_version(m) for m in sorted({c.method for c in done})},
        "machine": results.environment(),
        "written": datetime.datetime.now(datetime.UTC).isoformat(timespec="seconds"),
        "cases": [{"scene": c.scene.name, "method": c.method, "hash": c.scene.hash,
                   "resolution": c.scene.resolution.cells_across_t0,
                   "folder": os.path.relpath(c.folder(root)),
                   "status": s.get("status"), "wall_time_s": s.get("wall_time_s")}
                  for c, s in done.items()],
    }


def run_study(study: Study, level: str, *, jobs: int = 1, root=CACHE, reports=REPORTS,
              executor=None, run_fn: str = "studies.runner:run_one") -> dict:
    """Run the missing cases of ``study`` at ``level`` and its other measurements
    (:meth:`Study.measure`), then write its report."""
    cases = study.cases(level)
    run_cases(cases, root, jobs=jobs, executor=executor, name=f"{study.name}/{level}",
              run_fn=run_fn)
    study.measure(level, Path(root))
    return report_study(study, level, root=root, reports=reports)


def report_study(study: Study, level: str, *, root=CACHE, reports=REPORTS) -> dict:
    """Write ``reports/<study>/`` from cached results only (missing cases are listed, never
    run). A damaged case (:mod:`studies.cache`) stops it with the one error naming the file."""
    root = Path(root)
    done: dict[Case, dict] = {}
    missing = []
    for c in study.cases(level):
        try:
            s = integrity.check_run(c.folder(root))
        except integrity.DamagedResult as exc:
            raise integrity.DamagedResult(
                f"{exc.message} (a report from the cache runs nothing; `cutbench study "
                f"{study.name} --level {level}` moves the case aside and computes it again)",
                file=exc.file) from None
        if s is not None:
            done[c] = s
        else:
            missing.append(c)
    rep = Report(Path(reports) / study.name, study.title)
    if study.figure:
        rep.text(f"Reproduces SAND97-1961, {study.figure}")
        rep.text()
    if missing:
        rep.text("Cases without results (run `cutbench study " + study.name + "`): "
                 + ", ".join(f"{c.scene.name} ({c.method})" for c in missing))
        rep.text()
    headline = study.write(rep, done, root, level)
    rep.write(provenance(study, level, done, root))
    return headline
