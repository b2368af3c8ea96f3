"""The ``beamjump`` command line.

Bad input prints one line on stderr and exits with status 2, without a traceback.
Negative values work as typed: ``--positions -1,7,60``.
"""
from __future__ import annotations

import argparse
import json
import math
import os
import sys
import time
import warnings

from cases import CaseError, ResolutionWarning, bundled_names, critical_velocity, load
from cases.method import train_length
from cases.dispersion import available_theories, critical_velocities

from cases import __version__, budget

from . import methods, vehicles
from .interrupt import Interrupted, interruptible
from .io import check_file, check_folder, write_json

MODES_METHOD = "global-modes"  # whose modes ``beamjump modes`` lists: the exact ones of the whole beam

# options whose value may start with '-' (load positions, velocities, numeric settings)
_VALUE_OPTIONS = {"--positions", "--v", "--envelope-window", "--lengths", "--speeds", "--target", "--margin",
                  "--memory", "--line-speed", "--speed-step", "--min-speed", "--damping-ratio", "--frequency-cutoff"} | {opt.flag for m in methods.REGISTRY.values() for opt in m.options
                                          if opt.kind in ("int", "float")}


def _glue_negative_values(argv: list[str]) -> list[str]:
    out, i = [], 0
    while i < len(argv):
        a = argv[i]
        if a in _VALUE_OPTIONS and i + 1 < len(argv) and argv[i + 1].startswith("-") \
                and argv[i + 1][1:2] in set("0123456789."):
            out.append(f"{a}={argv[i + 1]}")
            i += 2
            continue
        out.append(a)
        i += 1
    return out


def _floats(text: str) -> list[float]:
    try:
        return [float(p) for p in text.split(",") if p.strip()]
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected comma-separated numbers, got {text!r}") from None


class _Parser(argparse.ArgumentParser):
    def error(self, message):  # argparse's own errors: status 2, one line
        self.exit(2, f"beamjump: error: {message}\n")


def _option_flags() -> dict:
    """Every declared option of every registered method, by flag: {flag: (name, kinds, docs)}."""
    flags = {}
    for m in methods.REGISTRY.values():
        for opt in m.options:
            entry = flags.setdefault(opt.flag, (opt.name, set(), []))
            entry[1].add(opt.kind)
            entry[2].append(f"{m.name}: {opt.doc}")
    return flags


def parser() -> argparse.ArgumentParser:
    p = _Parser(prog="beamjump", description="Beams on Winkler foundations with stiffness "
                "changes under a moving force: solvers, cross-checks and reports.")
    p.add_argument("--version", action="version", version=f"beamjump {__version__}")
    sub = p.add_subparsers(dest="command", required=True, parser_class=_Parser)
    # every command takes the memory budget (cases.budget): large arrays are sized against it first
    common = argparse.ArgumentParser(add_help=False)
    common.add_argument("--memory", metavar="SIZE", help="memory budget, bytes or with K, M, G, T (default: "
                        f"${budget.BUDGET_ENV}, else half the machine's memory); requests over it are refused")

    info = sub.add_parser("info", parents=[common], help="print a case and its critical velocities")
    info.add_argument("case", help="a case file path or the name of a bundled case")
    info.add_argument("--json", metavar="PATH")

    lst = sub.add_parser("methods", parents=[common], help="the registered methods, what they represent and their options")
    lst.add_argument("--json", metavar="PATH")
    lst.add_argument("--markdown", action="store_true", help="print the numerics table of docs/guide/numerics.md")

    run = sub.add_parser("run", parents=[common], help="deflection snapshots by one method (the run contract)")
    run.add_argument("case")
    run.add_argument("--method", required=True, help=", ".join(methods.names()))
    run.add_argument("--v", type=float, help="load velocity, m/s (overrides the case's runs)")
    run.add_argument("--positions", type=_floats,
                     help="load positions, m, relative to the first stiffness change")
    # one flag per declared option (validated by the chosen method, which names the field)
    for flag, (name, kinds, docs) in _option_flags().items():
        extra = {"nargs": "?", "const": "true", "metavar": "true|false"} if kinds == {"bool"} else {}
        run.add_argument(flag, dest=f"opt_{name}", help="; ".join(docs), **extra)
    run.add_argument("--envelope", action="store_true",
                     help="also the passage envelope: max down and up w at every point, from the leading "
                     "axle's entry until the last axle leaves (methods declaring envelopes)")
    run.add_argument("--envelope-window", dest="envelope_window", type=_floats, metavar="FIRST,LAST",
                     help="the envelope over these leading-axle positions, m from the first change")
    run.add_argument("--json", metavar="PATH")

    mod = sub.add_parser("modes", parents=[common], help="global natural frequencies and mode shapes (Section 3.1)")
    mod.add_argument("case")
    mod.add_argument("--count", type=int, default=50, help="number of modes (default 50)")
    mod.add_argument("--shapes", type=int, default=0, metavar="M", help="include the first M shapes")
    mod.add_argument("--samples", type=int, default=401, metavar="S", help="shape samples (default 401)")
    mod.add_argument("--json", metavar="PATH")

    swp = sub.add_parser("sweep", parents=[common], help="critical velocities by parametric sweep (Section 5)")
    swp.add_argument("cases", nargs="*", help="cases with a [sweep] section (default: the bundled six)")
    swp.add_argument("--out", default="sweeps")
    swp.add_argument("--workers", type=int, default=2)
    swp.add_argument("--scheduler", metavar="ADDRESS", help="a Dask distributed scheduler (pip install beamjump[cluster])")
    swp.add_argument("--spots", type=int, default=3, help="spot checks by half-beams and FE per case")

    des = sub.add_parser("design", parents=[common], help="graded transition design: the zone length and shape that tame the jump")
    des.add_argument("case", help="a case with a [transition] table")
    des.add_argument("--lengths", type=_floats, default=None, help="zone lengths, m (default 0,5,10,20,30)")
    des.add_argument("--shapes", default=None, help="linear, cosine, stepsN (default linear,cosine,steps3)")
    speeds = des.add_mutually_exclusive_group()
    speeds.add_argument("--v", type=_floats, default=None, help="speeds, m/s (default: the case's runs)")
    speeds.add_argument("--speeds", type=_floats, default=None, metavar="MIN,MAX,COUNT", help="a speed sweep")
    des.add_argument("--target", type=float, default=None, help="allowed amplification over 1 (default 0.1)")
    des.add_argument("--margin", type=float, default=None, help="m either side of the zone (default 10)")
    des.add_argument("--out", default="designs")
    des.add_argument("--workers", type=int, default=2)
    des.add_argument("--scheduler", metavar="ADDRESS", help="a Dask distributed scheduler")

    brg = sub.add_parser("bridge", parents=[common], help="EN 1991-2 dynamic check of a bridge: every HSLM-A "
                         "train up to 1.2 x the line speed, the deck's peak acceleration against its limit")
    brg.add_argument("case", help="a case with a [bridge] table (its values are the defaults of the flags below)")
    brg.add_argument("--line-speed", dest="line_speed", type=float, help="maximum line speed, m/s")
    brg.add_argument("--track", help="ballasted (3.5 m/s^2) or direct (5 m/s^2)")
    brg.add_argument("--trains", help="comma-separated train names (default HSLM-A1..HSLM-A10)")
    brg.add_argument("--speed-step", dest="speed_step", type=float, help="m/s between speeds (default 10 km/h)")
    brg.add_argument("--min-speed", dest="min_speed", type=float, help="lowest speed, m/s (default 40)")
    brg.add_argument("--damping-ratio", dest="damping_ratio", type=float,
                     help="zeta in every mode (EN 1991-2 Table 6.6; default: the case's damping)")
    brg.add_argument("--frequency-cutoff", dest="frequency_cutoff", type=float,
                     help="modes up to this frequency, Hz (default max(30 Hz, 1.5 n0, n3))")
    brg.add_argument("--out", default="bridges")
    brg.add_argument("--workers", type=int, default=2)
    brg.add_argument("--scheduler", metavar="ADDRESS", help="a Dask distributed scheduler")

    spc = sub.add_parser("spectrum", parents=[common], help="FE frequency errors vs mesh and formulation, mode-order swaps")
    spc.add_argument("cases", nargs="*", help="cases with a [spectrum] section (default: the bundled two)")
    spc.add_argument("--out", default="reports")

    rep = sub.add_parser("report", parents=[common], help="run every method on cases and write reports")
    rep.add_argument("cases", nargs="*")
    rep.add_argument("--all", action="store_true", help="every bundled case with runs")
    rep.add_argument("--out", default="reports")
    rep.add_argument("--workers", type=int, default=None,
                     help="processes the cases are shared among (default: one per core)")
    return p


def main(argv=None) -> int:
    argv = _glue_negative_values(list(sys.argv[1:] if argv is None else argv))
    args = parser().parse_args(argv)
    try:
        if getattr(args, "memory", None) is not None:  # the workers a study starts inherit it
            os.environ[budget.BUDGET_ENV] = str(budget.parse(args.memory, "--memory"))
        budget.budget_bytes()  # a bad BEAMJUMP_MEMORY is refused before any work
        # output paths are checked before any work: a refused path has computed nothing
        if getattr(args, "json", None):
            check_file(args.json, "--json")
        if getattr(args, "out", None):
            check_folder(args.out, "--out")
        with interruptible():
            return {"info": _info, "run": _run, "modes": _modes, "report": _report, "methods": _methods,
                    "sweep": _sweep, "spectrum": _spectrum, "design": _design,
                    "bridge": _bridge}[args.command](args)
    except CaseError as exc:
        print(f"beamjump: error: {exc}", file=sys.stderr)
        return 2
    except Interrupted as exc:
        print(f"beamjump: interrupted by {exc.signal_name}; workers stopped, finished results kept "
              "(run again to resume)", file=sys.stderr)
        return 128 + exc.signum
    except BrokenPipeError:  # the output piped into a reader that stopped (head): nothing to say
        sys.stdout = None
        return 0


def _load(name):
    """A case, with its [numerics] checked against the registry's declarations."""
    case = load(name)
    methods.check_numerics(case)
    return case


def _info(args) -> int:
    case = _load(args.case)
    vcr = case.critical_velocities()
    print(f"{case.name}: {case.title}")
    b = case.beam
    print(f"  beam      E = {b.E:g} Pa, I = {b.I:g} m^4, mu = {b.mu:g} kg/m "
          f"(EI = {b.EI:g} N m^2), {b.theory}")
    section = [f"{name} = {getattr(b, name):g}" for name in ("A", "G", "shear_coefficient")
               if getattr(b, name) is not None]
    if section:
        print(f"  section   {', '.join(section)}")
    theories = available_theories(b)
    print(f"  supports  left {case.supports.left}, right {case.supports.right}")
    x = case.from_left(0.0)
    for i, (s, v) in enumerate(zip(case.foundation, vcr)):
        if s.graded:
            v_end = critical_velocity(case.beam, s.k_end)
            print(f"  segment {i}  {x:9.2f} .. {x + s.length:9.2f} m   k = {s.k / 1e3:10.1f} -> "
                  f"{s.k_end / 1e3:.1f} kN/m^2 ({s.shape})   v_cr = {v:7.1f} -> {v_end:.1f} m/s")
        else:
            print(f"  segment {i}  {x:9.2f} .. {x + s.length:9.2f} m   k = {s.k / 1e3:10.1f} kN/m^2   "
                  f"v_cr = {v:7.1f} m/s")
        if len(theories) > 1:
            by_theory = critical_velocities(b, s.k)
            print("              v_cr by theory: " + ", ".join(f"{t} {by_theory[t]:.2f}" for t in theories) + " m/s")
        x += s.length
    if "transition" in case.extra:
        t = case.extra["transition"]
        print(f"  transition {t.label} zone of {t.length:g} m from {t.k_from / 1e3:g} to {t.k_to / 1e3:g} kN/m^2 "
              f"(starts at 0 m, after {t.before:g} m)")
    ld = case.load
    if ld is None:
        print("  load      none")
    elif ld.is_train:
        total = sum(a.P for a in ld.axles)
        print(f"  load      train {ld.train or '(axles)'}: {len(ld.axles)} axles, {train_length(ld):g} m, "
              f"{total / 1e3:g} kN in all, v = {ld.v:g} m/s, moving {'right' if ld.direction > 0 else 'left'} "
              f"from {case.from_left(case.load_start):g} m")
    else:
        print(f"  load      P = {ld.P / 1e3:g} kN, v = {ld.v:g} m/s, moving "
              f"{'right' if ld.direction > 0 else 'left'} from {case.from_left(case.load_start):g} m, "
              f"entering {'from the steady state' if ld.entry == 'steady' else 'at rest'}")
    print(f"  damping   {_damping_text(case.damping)}")
    for r in case.runs:
        print(f"  run       v = {r.v:g} m/s at {', '.join(f'{p:g}' for p in r.positions)} m")
    if args.json:
        write_json(args.json, {
            "name": case.name, "title": case.title, "length": case.length,
            "critical_velocity": vcr,
            "beam": {"E": b.E, "I": b.I, "mu": b.mu, "theory": b.theory, "A": b.A, "G": b.G,
                     "shear_coefficient": b.shear_coefficient},
            "segments": [{"length": s.length, "k": s.k, "critical_velocity": v,
                          "critical_velocity_by_theory": critical_velocities(b, s.k)}
                         | ({"k_end": s.k_end, "shape": s.shape,
                             "critical_velocity_end": critical_velocity(case.beam, s.k_end)} if s.graded else {})
                         for s, v in zip(case.foundation, vcr)],
            "supports": {"left": case.supports.left, "right": case.supports.right},
            "load": None if ld is None else {
                "P": ld.P, "v": ld.v, "start": case.from_left(case.load_start), "direction": ld.direction,
                "entry": ld.entry, "train": ld.train or None,
                "axles": [{"offset": a.offset, "P": a.P} for a in ld.axle_set], "train_length": train_length(ld)},
            "damping": case.damping.__dict__,
            "runs": [{"v": r.v, "positions": list(r.positions)} for r in case.runs],
        })
    return 0


def _damping_text(d) -> str:
    return {"none": "none", "viscous": f"viscous c = {d.c:g} N s/m^2",
            "log_decrement": f"modal, log decrement {d.log_decrement:g}",
            "rayleigh": f"Rayleigh alpha = {d.alpha:g} 1/s, beta = {d.beta:g} s"}[d.kind]


def _methods(args) -> int:
    if args.markdown:
        print(methods.markdown_table())
        return 0
    listing = [m.describe() for m in methods.REGISTRY.values()]
    for d in listing:
        print(f"{d['name']}: {d['summary']}")
        print(f"  supports {', '.join(d['supports']) if d['supports'] else 'any'}; damping "
              f"{', '.join(d['damping'])}; segments {d['segments'][0]}..{d['segments'][1] or 'any'}"
              f"{'; v = 0 (static)' if d['static'] else ''}{'' if d['judged'] else '; a reference (not judged)'}")
        for o in d["options"]:
            default = "computed" if o["default"] is None else json.dumps(o["default"])
            print(f"    --{o['name'].replace('_', '-'):<18} {o['accepts']}; default {default}: {o['doc']}")
    if args.json:
        write_json(args.json, listing)
    return 0


def _given_options(args, method) -> dict:
    """The option flags the user typed, converted for the chosen method (validated there)."""
    m = methods.get(method)
    declared = {o.name: o for o in m.options}
    out = {}
    for key, text in vars(args).items():
        if not key.startswith("opt_") or text is None:
            continue
        name = key[4:]
        out[name] = declared[name].parse(text) if name in declared else text
    return out


def _run(args) -> int:
    case = _load(args.case)
    overrides = _given_options(args, args.method)
    if args.envelope_window is not None and not args.envelope:
        raise CaseError("--envelope-window: applies to the envelope; add --envelope")
    if args.envelope_window is not None and len(args.envelope_window) != 2:
        raise CaseError(f"--envelope-window: must be two positions FIRST,LAST, got {args.envelope_window!r}")
    runs = methods.runs_for(case, args.v, args.positions)
    t0 = time.perf_counter()
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", ResolutionWarning)  # printed below, once, as one line each
        results = [methods.run(case, args.method, r, overrides) for r in runs]
    runtime = time.perf_counter() - t0
    first = results[0]
    for r in results:
        for p, row in zip(r.positions, r.w):
            peak_down, peak_up = float(row.max()), float(-row.min())
            print(f"{args.method}: v = {r.v:g} m/s, load at {p:g} m: max down {peak_down * 1e3:.3f} mm, "
                  f"max up {peak_up * 1e3:.3f} mm")
        if r.vehicle is not None:
            ends = (case.from_left(0.0), case.from_left(case.length))
            print(f"{args.method}: v = {r.v:g} m/s, vehicle: "
                  f"{vehicles.describe(vehicles.summary(r.vehicle, case.load.P, ends))}")
    print(f"{args.method}: {sum(len(r.positions) for r in results)} snapshots in {runtime:.2f} s "
          f"({', '.join(f'{k}={v}' for k, v in first.numerics.items())})")
    envelope = None
    if args.envelope:
        v = runs[0].v
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", ResolutionWarning)
            envelope = methods.envelope(case, args.method, v, overrides, args.envelope_window)
        for which in ("down", "up"):
            pk = envelope.peak(which)
            print(f"{args.method}: envelope at v = {v:g} m/s over leading-axle positions "
                  f"{envelope.window[0]:g} .. {envelope.window[1]:g} m: max {which} {pk['value'] * 1e3:.3f} mm "
                  f"at x = {pk['x']:g} m (leading axle at {pk['leading_axle']:g} m)")
        for quantity, unit in (("velocity", "m/s"), ("acceleration", "m/s^2")):
            if getattr(envelope, quantity) is None:
                continue
            for which in ("down", "up"):
                pk = envelope.peak(which, quantity=quantity)
                print(f"{args.method}: {quantity} envelope: max {which} {pk['value']:.4g} {unit} at x = {pk['x']:g} m "
                      f"(leading axle at {pk['leading_axle']:g} m)")
        print(f"{args.method}: envelope in {envelope.runtime_s:.2f} s")
    warned = list(dict.fromkeys([w for r in results for w in r.warnings] +
                                list(envelope.warnings if envelope else ())))
    for text in warned:
        print(f"beamjump: warning: {text}", file=sys.stderr)
    if args.json:
        parts = [r.to_json() for r in results]
        out = {"case": case.name, **parts[0]}
        out["snapshots"] = [s for part in parts for s in part["snapshots"]]
        out["runtime_s"] = runtime
        out["convergence"] = [part["convergence"] for part in parts]
        out["warnings"] = warned
        if envelope is not None:
            _on_run_grid(envelope, first, out)
        write_json(args.json, out)
    return 0


def _on_run_grid(envelope, first, out: dict) -> None:
    """The envelope in the run JSON: on the snapshots' x (the same grid for the same options)."""
    import numpy as np

    data = envelope.to_json()
    if envelope.x.shape != first.x.shape or not np.allclose(envelope.x, first.x):
        data["x"] = np.asarray(envelope.x, float).tolist()  # a different grid: say which
    out["envelope"] = data


def _modes(args) -> int:
    import numpy as np

    case = _load(args.case)
    if args.count < 1:
        raise CaseError(f"--count: must be >= 1, got {args.count}")
    if not 0 <= args.shapes <= args.count:
        raise CaseError(f"--shapes: must lie in 0..{args.count}, got {args.shapes}")
    if args.samples < 2:
        raise CaseError(f"--samples: must be >= 2, got {args.samples}")
    budget.require_array((max(args.shapes, 1), args.samples), "--samples", f"{args.shapes} shapes at {args.samples} samples")
    t0 = time.perf_counter()
    found = methods.prepare(case, MODES_METHOD).modes(args.count)  # a graded case's: its default staircase's
    runtime = time.perf_counter() - t0
    if found.staircase:
        print(f"{case.name}: graded segments as a staircase of {found.staircase} uniform sub-segments each")
    branch = found.branches  # both Timoshenko branches, merged by frequency
    print(f"{case.name}: {args.count} modes ({case.beam.theory}) in {runtime:.3f} s; {found.n_below_kmax} below "
          f"sqrt(max k / mu) = {np.sqrt(max(s.k for s in case.foundation) / case.beam.mu):.3f} rad/s"
          + (f"; {int(np.sum(branch == 'shear'))} on the shear branch" if case.beam.theory == "timoshenko" else ""))
    for i, w in enumerate(found.omega[:10]):
        print(f"  mode {i + 1:5d}  omega = {w:.10g} rad/s  f = {w / (2 * np.pi):.8g} Hz  {branch[i]}")
    if args.count > 10:
        print(f"  ...   mode {args.count}: omega = {found.omega[-1]:.10g} rad/s  {branch[-1]}")
    if args.json:
        out = {"case": case.name, "theory": case.beam.theory, "omega": found.omega.tolist(),
               "branch": branch.tolist(), "n_below_kmax": found.n_below_kmax,
               "runtime_s": runtime, "staircase": found.staircase}
        if args.shapes:
            x = np.linspace(0.0, case.length, args.samples)
            phi = found.modes.truncated(args.shapes).shapes(x)
            sign = np.sign(phi[np.arange(phi.shape[0]), np.argmax(np.abs(phi), axis=1)])
            out["x"] = x.tolist()
            out["shapes"] = (phi * sign[:, None]).tolist()
        write_json(args.json, out)
    return 0


def _sweep(args) -> int:
    from . import sweep

    for name in args.cases:
        _load(name)
    names = args.cases or [f"sweep_{d}_{r}" for d in ("soft_to_strong", "strong_to_soft") for r in (2, 4, 8)]
    if args.workers < 1:
        raise CaseError(f"--workers: must be >= 1, got {args.workers}")
    if args.scheduler:
        import importlib.util
        if importlib.util.find_spec("dask") is None or importlib.util.find_spec("dask.distributed") is None:
            raise CaseError("--scheduler: dask is not installed (pip install beamjump[cluster])")
    return sweep.main(names, args.out, args.workers, args.scheduler, args.spots)


def _design(args) -> int:
    from . import design

    if args.workers < 1:
        raise CaseError(f"workers: must be >= 1, got {args.workers}")
    speeds = None if args.v is None else design.check_speeds(args.v)
    if args.speeds is not None:
        if len(args.speeds) != 3 or not all(math.isfinite(x) for x in args.speeds) \
                or not args.speeds[2].is_integer() or args.speeds[2] < 2 or not 0 < args.speeds[0] < args.speeds[1]:
            raise CaseError(f"speeds: must be MIN,MAX,COUNT, finite, with 0 < MIN < MAX and an integer COUNT >= 2, "
                            f"got {','.join(f'{x:g}' for x in args.speeds)}")
        budget.require_bytes(args.speeds[2] * design.BYTES_PER_SPEED, "speeds", f"{args.speeds[2]:g} speeds")
        import numpy as np  # finite and sized now: linspace as before (the resumable log keys on the speeds)
        speeds = np.linspace(args.speeds[0], args.speeds[1], int(args.speeds[2])).tolist()
    shapes = [s for s in (args.shapes or ",".join(design.DEFAULT_SHAPES)).split(",") if s.strip()]
    _load(args.case)
    return design.main(args.case, lengths=args.lengths if args.lengths is not None else design.DEFAULT_LENGTHS,
                       shapes=shapes, speeds=speeds,
                       target=design.DEFAULT_TARGET if args.target is None else args.target,
                       margin=design.DEFAULT_MARGIN if args.margin is None else args.margin,
                       out=args.out, workers=args.workers, scheduler=args.scheduler)


def _bridge(args) -> int:
    from . import bridge

    if args.workers < 1:
        raise CaseError(f"workers: must be >= 1, got {args.workers}")
    overrides = {name: getattr(args, name) for name in ("line_speed", "track", "speed_step", "min_speed",
                                                         "damping_ratio", "frequency_cutoff")}
    if args.trains is not None:
        overrides["trains"] = [t.strip() for t in args.trains.split(",") if t.strip()]
    _load(args.case)
    return bridge.main(args.case, overrides, out=args.out, workers=args.workers, scheduler=args.scheduler)


def _spectrum(args) -> int:
    from . import spectrum
    return spectrum.main(args.cases, args.out)


def _report(args) -> int:
    from . import report
    names = bundled_names() if args.all else list(args.cases)
    if not names:
        raise CaseError("report: name at least one case, or --all")
    if args.workers is not None and args.workers < 1:
        raise CaseError(f"--workers: must be >= 1, got {args.workers}")
    for name in names:
        _load(name)
    # 1 when a declared tolerance fails
    return report.main(names, args.out, only_with_runs=args.all, workers=args.workers)


if __name__ == "__main__":
    sys.exit(main())
