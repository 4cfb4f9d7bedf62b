"""The ``cutbench`` command line.

    cutbench scenes                      built-in scenes, one per line: name and description
    cutbench validate PATH|NAME [...]    check scene files; exit 2 with one message if bad
    cutbench show PATH|NAME              the resolved scene in SI, with derived quantities
    cutbench effects                     the effects a scene can ask for, and which engines have them
    cutbench run PATH|NAME --method sph|fem [--resolution N] [--out DIR] [--resume] [--force]
                                         simulate a scene; writes a result folder. Prints the
                                         estimate (memory, steps, wall time) first and refuses
                                         (exit 2) a run whose memory estimate exceeds the
                                         available memory, naming the largest resolution that
                                         fits; --force runs it anyway
    cutbench plot RUN_DIR [--field eqps]  the last frame and the force history of a run as a PNG
    cutbench animate RUN [RUN ...] [--out FILE.mp4|.gif] [--field eqps] [--fps N]
                                         a movie of the runs side by side on one time axis,
                                         the force histories under them
    cutbench study NAME --level quick|standard|full [--jobs N] [--executor local|dask [--scheduler ADDR]]
                                         run a study's missing cases (effect_cost: and its
                                         timing benchmark) and write reports/NAME/
                                         (reports/LEVEL/NAME/ for standard and full)
    cutbench report --level quick|standard|full  every study, then reports/README.md (the index); a study
                                         marked in_report = False (force_model, replicas,
                                         remesh_cost, edge_radius) only via `study`
    cutbench demo                        validate and summarise every built-in scene
    cutbench lobes FORCE_MODEL.json --rake A --fn HZ --zeta Z --k N/M [--dof feed|DEG] [--out STEM]
                                         stability lobes (regenerative chatter, orthogonal turning,
                                         one tool mode) from a force_model study: STEM.png + .csv

``validate`` and ``show`` take ``--set key.path=value`` (repeatable) and ``--method sph|fem``.
Bad input gives one line naming the file and the key, and exit status 2; no traceback: a scene
file or ``--set`` text that is not UTF-8, a damaged file of a finished run given to ``plot``, a
``--resume`` checkpoint of another method, resolution or scene. A damaged case in the study
cache is moved aside and computed again by ``study``/``report``; with ``--report-only`` it is
such an error (``studies/cache.py``).
"""

from __future__ import annotations

import argparse
import math
import sys

from cutting import effects as fx
from cutting import scene as sc
from cutting import theory
from cutting.errors import SceneError
from cutting.ranks import check_ranks, is_root
from cutting.units import INCH, LBF_PER_IN
from studies.base import LEVELS, reports_folder


def _load(ref, args):
    s = sc.load(ref, overrides=args.set or ())
    if getattr(args, "method", None):
        s.check_method(args.method)
    return s


def cmd_scenes(args) -> int:
    for name in sc.builtin_names():
        s = sc.load(name)
        print(f"{name:24s} {s.description}")
    return 0


def cmd_validate(args) -> int:
    refs = sc.builtin_names() if args.all else args.scene
    if not refs:
        raise SceneError("give a scene file or built-in name (or --all)", file="validate")
    for ref in refs:
        s = _load(ref, args)
        methods = [m for m in fx.ENGINES if not args.method or m == args.method]
        print(f"ok  {s.name:24s} hash {s.hash}  methods: {', '.join(methods)}  ({s.source})")
    return 0


def _shown(v) -> str:
    """An effect parameter as `show` prints it: ``default`` for one left to its rule (e.g.
    element deletion's critical value, which then follows the criterion)."""
    return "default" if v is None else str(v)


def _deg(x):
    return f"{math.degrees(x):.6g}°"


def cmd_show(args) -> int:
    s = _load(args.scene, args)
    print(f"# {s.name}: {s.description}")
    print(f"# source: {s.source}")
    print(f"# hash:   {s.hash}")
    print("# resolved scene, SI units")
    print(s.to_toml())
    print("# derived")
    x0, x1, y0, y1 = s.workpiece_box()
    m = s.material
    print(f"#   workpiece box          x [{x0:.6g}, {x1:.6g}] m, y [{y0:.6g}, {y1:.6g}] m")
    print(f"#   fine spacing           {s.fine_spacing:.6g} m ({s.fine_spacing / INCH:.4g} in)")
    print(f"#   estimated cells        {s.estimated_cells()}")
    print(f"#   duration               {s.process.duration:.6g} s")
    print(f"#   P-wave speed           {m.wave_speed:.6g} m/s (workpiece), "
          f"{s.tool.material.wave_speed:.6g} m/s (tool)")
    if m.plastic:
        print(f"#   ρV²/σ_y                {m.density * s.process.cutting_speed**2 / m.yield_stress:.3g}"
              " (inertia measure)")
    for method in fx.ENGINES:
        if args.method and method != args.method:
            continue
        eff = s.effects_for(method)
        print(f"#   {method} effects           " + ", ".join(
            n + (f"({', '.join(f'{k}={_shown(v)}' for k, v in p.items())})" if p else "")
            for n, p in eff.items()))
    if m.plastic:
        th = theory.for_scene(s)
        for name in ("merchant", "lee_shaffer"):
            r = th[name]
            if r is None:
                print(f"#   {name:22s} no solution for this rake and friction")
                continue
            print(f"#   {name:22s} φ {_deg(r['phi'])}, Fc {r['Fc'] / 1e3:.4g} N/mm "
                  f"({r['Fc'] / LBF_PER_IN:.4g} lbf/in), Ft {r['Ft'] / 1e3:.4g} N/mm "
                  f"({r['Ft'] / LBF_PER_IN:.4g} lbf/in), r {r['r']:.3g}  (τ_s = σ_y/√3)")
    return 0


def cmd_run(args) -> int:
    from cutting.estimate import check as check_fits
    from studies.run import default_out, estimate, run_scene

    overrides = list(args.set or ())
    if args.resolution is not None:
        overrides.append(f"resolution.cells_across_t0={args.resolution}")
    s = sc.load(args.scene, overrides=overrides)
    s.check_method(args.method)
    check_ranks(s, args.method, resume=args.resume)
    root = is_root()  # under mpiexec rank 0 prints (every rank runs)
    out = args.out or default_out(s, args.method)
    est = estimate(s, args.method)
    if root:
        print(f"estimate: {est.describe()}", flush=True)
    check_fits(s, args.method, est, force=args.force)
    summary = run_scene(s, args.method, out, resume=args.resume,
                        progress=not args.quiet and root)
    st = summary.get("steady") or {}
    fc = f"Fc {st['Fc'] / 1e3:.4g} N/mm, Ft {st['Ft'] / 1e3:.4g} N/mm" if st else "no steady state"
    last = summary.get("last_window")
    if not st and last:
        fc += (f" (last {100 * (last['t_end'] - last['t_start']) / max(summary['time'], 1e-300):.0f}"
               f" % of travel, not steady: Fc {last['Fc'] / 1e3:.4g} N/mm, drift "
               f"{last['Fc_drift_percent']:.1f} %)")
    if summary.get("stopped_at_steady"):
        fc += (f"; stopped at steady after {summary['travel_done'] / s.t0:.3g} t0 of travel "
               f"({100 * summary['travel_saved_fraction']:.0f} % saved)")
    if root:
        print(f"{summary['status']}: {s.name} ({args.method}) in {summary['wall_time_s']:.1f} s, "
              f"{summary['steps']} steps; {fc}; results in {out}")
    return 0 if summary["status"] in ("complete", "distorted") else 1


def _read_run(run):
    """(last frame, history, summary) of the run folder ``run``
    (:func:`studies.frames.run_files`: bad files are one error naming them)."""
    from studies.frames import read_frame, run_files

    files, h, summ = run_files(run)
    try:
        return (read_frame(*files[-1]) if files else None), h, summ
    except FileNotFoundError:
        raise SceneError("missing (listed in frames.pvd)", file=str(files[-1][1])) from None


def cmd_plot(args) -> int:
    from pathlib import Path

    from studies import plots
    from studies.frames import FIELD_LABELS, draw

    run = Path(args.run)
    if not (run / "scene.toml").exists():
        raise SceneError("not a run folder (no scene.toml)", file=str(run))
    s = sc.load(run / "scene.toml")
    fr, h, summ = _read_run(run)
    if fr is None:
        raise SceneError("the run has no frames yet", file=str(run))
    fig, axes = plots.figure(2, 1, width=5.6, height=4.6)
    try:
        art = draw(axes[0, 0], fr, s, field=args.field,
                   title=f"{s.name}, t = {fr.time * 1e6:.1f} µs")
    except KeyError:
        raise SceneError(f"no field {args.field!r} in the frames", file=str(run)) from None
    fig.colorbar(art, ax=axes[0, 0], label=FIELD_LABELS.get(args.field, args.field), shrink=0.8)
    travel = h["time"] * s.process.cutting_speed / s.t0
    for q in ("Fc", "Ft"):
        plots.history(axes[0, 1], travel, h[q] / 1e3, q)
    axes[0, 1].set_xlabel("tool travel / t0")
    axes[0, 1].set_ylabel("force per unit width [N/mm]")
    axes[0, 1].grid(alpha=0.3)
    axes[0, 1].legend()
    if summ:
        axes[0, 1].set_title(f"{summ['method']}: {summ['status']}, {summ['wall_time_s']:.0f} s",
                             fontsize=9)
    out = Path(args.out) if args.out else run / "final.png"
    plots.save(fig, out)
    print(out)
    return 0


def _executor(args):
    """The executor factory of ``--executor`` (see :mod:`studies.executors`)."""
    import contextlib

    from studies.executors import executor

    if args.report_only:  # nothing runs: no cluster to start
        return contextlib.nullcontext(None)
    return executor(args.executor, jobs=args.jobs, scheduler=args.scheduler, cache=args.cache)


def cmd_study(args) -> int:
    from studies.base import report_study, run_study
    from studies.registry import studies

    reg = studies()
    if args.name not in reg:
        raise SceneError(f"unknown study (studies: {', '.join(reg)})", key=args.name,
                         file="study")
    st = reg[args.name]
    args.reports = args.reports or reports_folder(args.level)
    if args.report_only:
        head = report_study(st, args.level, root=args.cache, reports=args.reports)
    else:
        with _executor(args) as factory:
            head = run_study(st, args.level, jobs=args.jobs, root=args.cache,
                             reports=args.reports, executor=factory)
    print(f"{st.name}: report in {args.reports}/{st.name}/README.md  {head}")
    return 0


def cmd_report(args) -> int:
    from studies.report import build_all

    args.reports = args.reports or reports_folder(args.level)
    with _executor(args) as factory:
        build_all(args.level, jobs=args.jobs, root=args.cache, reports=args.reports,
                  report_only=args.report_only, executor=factory)
    return 0


def cmd_effects(args) -> int:
    for name, engines, meaning in fx.describe():
        print(f"{name:24s} {engines:8s} {meaning}")
    return 0


def cmd_demo(args) -> int:
    """Validate every built-in scene and print one summary line for each."""
    names = sc.builtin_names()
    print(f"cutbench demo: validating and summarising {len(names)} built-in scenes")
    print(f"{'scene':22s} {'rake':>6s} {'t0 in':>6s} {'r in':>7s} {'tool':7s} {'μ':>4s} "
          f"{'N/t0':>4s} {'~cells':>7s} {'Merchant Fc':>12s} {'Ft':>7s} {'φ':>6s}  hash")
    for name in names:
        s = sc.load(name)
        for method in fx.ENGINES:
            s.check_method(method)
        mer = theory.for_scene(s)["merchant"]
        mu = s.process.friction if "friction" in s.effects else 0.0
        print(f"{name:22s} {math.degrees(s.tool.rake):6.0f} {s.t0 / INCH:6.3f} "
              f"{s.tool.edge_radius / INCH:7.4f} {'elastic' if s.tool.elastic else 'rigid':7s} "
              f"{mu:4.2f} {s.resolution.cells_across_t0:4d} {s.estimated_cells():7d} "
              f"{mer['Fc'] / 1e3:8.4g} N/mm {mer['Ft'] / 1e3:7.3g} {math.degrees(mer['phi']):5.1f}°"
              f"  {s.hash}")
    print(f"all {len(names)} scenes valid for both methods (forces per unit width; Merchant with "
          "τ_s = σ_y/√3)")
    return 0


def cmd_lobes(args) -> int:
    from studies.lobes_plot import write_lobes

    r = write_lobes(args.model, args.rake, args.fn_hz, args.zeta, args.k, dof=args.dof, out=args.out,
                    n_lobes=args.lobes)
    print(f"K_θ {r['K_theta'] * 1e-6:.4g} N/mm², b_lim,min {r['b_lim_min_m'] * 1e3:.4g} mm at "
          f"{r['chatter_hz_at_min']:.5g} Hz; {r['png']}, {r['csv']}")
    return 0


def build_parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(prog="cutbench", description=__doc__.split("\n\n")[0],
                                formatter_class=argparse.RawDescriptionHelpFormatter,
                                epilog=__doc__.split("\n\n", 1)[1])
    sub = p.add_subparsers(dest="command", required=True, metavar="COMMAND")

    def with_scene_opts(q):
        q.add_argument("--set", action="append", metavar="KEY.PATH=VALUE",
                       help="override a scene value, e.g. --set 'tool.rake=-45 deg' (repeatable)")
        q.add_argument("--method", choices=fx.ENGINES, help="check the scene for this method only")
        return q

    sub.add_parser("scenes", help="list the built-in scenes").set_defaults(fn=cmd_scenes)
    q = with_scene_opts(sub.add_parser("validate", help="check scene files or built-in names"))
    q.add_argument("scene", nargs="*", help="scene file (.toml) or built-in name")
    q.add_argument("--all", action="store_true", help="validate every built-in scene")
    q.set_defaults(fn=cmd_validate)
    q = with_scene_opts(sub.add_parser("show", help="print the resolved scene in SI"))
    q.add_argument("scene", help="scene file (.toml) or built-in name")
    q.set_defaults(fn=cmd_show)
    q = sub.add_parser("run", help="simulate a scene with one method",
                       description="Simulate a scene with one method: the whole travel, unless "
                       "the scene sets outputs.stop_at_steady = true (some studies do; "
                       "cutting/stop.py).")
    q.add_argument("scene", help="scene file (.toml) or built-in name")
    q.add_argument("--method", choices=fx.ENGINES, required=True)
    q.add_argument("--resolution", type=int, metavar="N",
                   help="cells across t0 in the fine zone (overrides resolution.cells_across_t0)")
    q.add_argument("--out", metavar="DIR", help="result folder (default runs/<scene>-<method>-r<N>-<hash>)")
    q.add_argument("--set", action="append", metavar="KEY.PATH=VALUE", help="override a scene value")
    q.add_argument("--resume", action="store_true", help="continue a killed run from its checkpoint")
    q.add_argument("--quiet", action="store_true", help="no progress line")
    q.add_argument("--force", action="store_true",
                   help="run even when the memory estimate exceeds the available memory")
    q.set_defaults(fn=cmd_run)
    q = sub.add_parser("plot", help="PNG of a run's last frame and force history")
    q.add_argument("run", help="result folder of `cutbench run`")
    q.add_argument("--field", default="eqps", help="frame field to colour by (default eqps)")
    q.add_argument("--out", help="PNG path (default RUN/final.png)")
    q.set_defaults(fn=cmd_plot)
    from studies import animate

    animate.add_parser(sub)
    for name, helptext in (("study", "run one study and write its report"),
                           ("report", "run every study and write reports/README.md")):
        q = sub.add_parser(name, help=helptext)
        if name == "study":
            q.add_argument("name", help="fig2, fig3, fig4, fig5, fig6, fig7, accuracy_cost, "
                                        "effect_cost, force_model, replicas, remesh_cost, edge_radius, "
                                        "theory")
        q.add_argument("--level", choices=LEVELS, default="quick")
        q.add_argument("--jobs", type=int, default=1, help="cases run in parallel")
        q.add_argument("--executor", choices=("local", "dask"), default="local",
                       help="local process pool (default) or Dask distributed")
        q.add_argument("--scheduler", metavar="ADDRESS",
                       help="a running Dask scheduler (tcp://host:port); without it --executor "
                            "dask starts a LocalCluster of --jobs workers")
        q.add_argument("--cache", default="runs/cache", help="result cache (default runs/cache)")
        q.add_argument("--reports", default=None,
                       help="report folder (default: reports for quick, reports/LEVEL else)")
        q.add_argument("--report-only", action="store_true",
                       help="write the report from cached results, run nothing")
        q.set_defaults(fn=cmd_study if name == "study" else cmd_report)
    sub.add_parser("effects", help="list the effects and their engines").set_defaults(
        fn=cmd_effects)
    sub.add_parser("demo", help="validate and summarise every built-in scene").set_defaults(
        fn=cmd_demo)
    q = sub.add_parser("lobes", help="stability lobes of a force model (studies/lobes.py)")
    q.add_argument("model", help="force_model.json of the force_model study")
    q.add_argument("--rake", type=float, required=True, help="rake angle [deg]")
    q.add_argument("--fn", type=float, required=True, dest="fn_hz", metavar="HZ",
                   help="natural frequency of the mode [Hz]")
    q.add_argument("--zeta", type=float, required=True, help="damping ratio of the mode")
    q.add_argument("--k", type=float, required=True, help="modal stiffness [N/m]")
    q.add_argument("--dof", default="feed", help="mode direction: 'feed' (chip-thickness "
                   "direction, K = Kfc; default) or degrees from it toward the cutting speed")
    q.add_argument("--lobes", type=int, default=6, help="lobes n = 0 .. N-1 (default 6)")
    q.add_argument("--out", help="output stem (default lobes_rake<A> beside the model)")
    q.set_defaults(fn=cmd_lobes)
    return p


def main(argv=None) -> int:
    args = build_parser().parse_args(argv)
    try:
        return args.fn(args)
    except SceneError as exc:
        if is_root():  # under mpiexec every rank refuses alike: one line
            print(f"cutbench: error: {exc}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print("cutbench: interrupted", file=sys.stderr)
        return 130


if __name__ == "__main__":
    sys.exit(main())
