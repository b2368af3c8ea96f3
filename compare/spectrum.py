"""FE high-frequency error vs mesh refinement, formulations and mode-order swaps
(Section 4's ANSYS findings), with the smooth-spline discretisation beside it.

``beamjump spectrum CASE... [--out DIR]`` writes ``DIR/spectrum/report.md``,
``metrics.json`` and figures. For every beam, k, mesh and formulation: the relative
error of each FE frequency against eq. (10) (sorted index against mode number), and the
mode-order swaps from the MAC assignment against the exact sine shapes. The two-region
beam of case study 1 is compared with the global modes the same way.
"""
from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from analytic import global_modes  # noqa: E402
from cases import Case, CaseError, Segment, load  # noqa: E402
from fem import eigen  # noqa: E402
from fem import solve as fem_solve  # noqa: E402

from . import frequencies, mac  # noqa: E402
from .figures import _save  # noqa: E402
from .io import write_atomic, write_json  # noqa: E402

FORMULATIONS = (("hermite", "consistent", "consistent"), ("hermite", "lumped", "consistent"),
                ("hermite", "consistent", "nodal"), ("hermite", "lumped", "nodal"),
                ("spline", "consistent", "consistent"))
PAPER = {"full track": (0.259, 0.785), "UIC60": (0.019, 0.290)}


def fe_system(case, h, element, mass, foundation):
    return fem_solve.system(case, h, element, mass, foundation)


def exact_pinned(case: Case, n: int) -> np.ndarray:
    j = np.arange(1, n + 1)
    L, k = case.length, case.foundation[0].k
    return np.sqrt((j * np.pi / L) ** 4 * case.beam.EI / case.beam.mu + k / case.beam.mu)


def one(case: Case, h: float, form) -> dict:
    """Spectrum errors and swaps of one beam / k / mesh / formulation (pinned-pinned, homogeneous)."""
    element, mass, foundation = form
    sysm = fe_system(case, h, element, mass, foundation)
    spec = eigen.spectrum(sysm)
    n = spec.omega.size
    exact = exact_pinned(case, n)
    rel = spec.omega / exact - 1
    # swaps among the modes the nodes can represent (above one mode per element a sampled
    # sine aliases onto a lower one), counting only strong matches (MAC >= 0.9): nearly
    # coincident low modes on stiff foundations mix in any eigen-solver
    x = spec.x
    m = min(n, int(sysm.mesh.h.size), 300)
    j = np.arange(1, m + 1)
    shapes = np.sin(np.outer(j, np.pi * x / case.length))
    M = mac.mac(shapes, spec.w[:m], np.gradient(x))
    partner = mac.assign(M)
    strong = M[np.arange(m), partner] >= 0.9
    sw = mac.swaps(np.where(strong, partner, np.arange(m)), M)
    sw["weak"] = [w for w in sw["weak"]]
    return {"n_elements": int(sysm.mesh.h.size), "dofs": int(sysm.free.size), "k": case.foundation[0].k,
            "EI": case.beam.EI, "mu": case.beam.mu, "length": case.length,
            "supports": [case.supports.left, case.supports.right], "element": element, "mass": mass,
            "foundation": foundation, "h": float(sysm.mesh.h.max()), "relative_error": rel.tolist(),
            "swaps": sw["count"], "lowest_swapped": sw["lowest_swapped"], "weak_matches": len(sw["weak"]),
            "swap_modes_checked": m}


def two_region(form, h=0.25) -> dict:
    """Case study 1 (two regions) against its global modes, matched by MAC."""
    case = load("case_study_1")
    element, mass, foundation = form
    sysm = fe_system(case, h, element, mass, foundation)
    n = 300
    spec = eigen.spectrum(sysm, count=n + 20)
    found = global_modes.find(case, n)
    partner, rel, M, sw = frequencies.match(found.omega, found.modes.shapes(spec.x), spec.omega, spec.w,
                                            np.gradient(spec.x))
    return {"case": "case_study_1", "h": h, "element": element, "mass": mass, "foundation": foundation,
            "modes": n, "swaps": sw["count"], "lowest_swapped": sw["lowest_swapped"],
            "relative_error_100": float(rel[99]), "worst_relative_error": float(np.abs(rel).max())}


def transient() -> list[dict]:
    """Case study 2's runs by the Hermite and the spline FE against the global modes."""
    from .metrics import resample
    case = load("case_study_2")
    rows = []
    for run in case.runs:
        ref = global_modes.solve(case, run, {"points": 2001})
        peak = np.abs(ref.w).max()
        for element in ("hermite", "spline"):
            r = fem_solve.solve(case, run, {"element": element, "estimate": False})
            rows.append({"v": run.v, "element": element, "dofs": r.numerics["dofs"], "dt": r.numerics["dt"],
                         "runtime_s": r.runtime_s,
                         "max_rel": float(np.abs(resample(r, ref.x) - ref.w).max() / peak)})
    return rows


def study(names, out) -> dict:
    folder = Path(out) / "spectrum"
    entries = []
    beams = {}
    for name in names:
        base = load(name)
        spc = base.extra.get("spectrum")
        if not spc:
            raise CaseError(f"spectrum: case {base.name!r} has no [spectrum] section")
        beams[base.name] = base
        for k in spc["k"]:
            case = _with_k(base, k)
            for h in spc["element_sizes"]:
                for form in FORMULATIONS:
                    e = one(case, h, form)
                    e["beam"] = base.name
                    entries.append(e)
    regions = [two_region(f) for f in FORMULATIONS]
    metrics = {"entries": entries, "two_region": regions, "paper": _paper(entries, beams),
               "transient": transient()}
    figs = _figures(folder, entries, beams)
    write_json(folder / "metrics.json", metrics)
    write_atomic(folder / "report.md", _markdown(metrics, figs, beams))
    return metrics


def _with_k(case: Case, k: float) -> Case:
    from dataclasses import replace
    return replace(case, foundation=(Segment(case.foundation[0].length, k),))


def _at(e, mode):
    rel = e["relative_error"]
    return rel[mode - 1] if mode <= len(rel) else None


def _paper(entries, beams) -> dict:
    """Which settings come closest to the paper's 25.9 / 78.5 % and 1.9 / 29.0 %."""
    out = {}
    for beam in beams:
        # ANSYS's BEAM54 is a Hermite element: search those settings only
        mine = [e for e in entries if e["beam"] == beam and e["element"] == "hermite" and _at(e, 500) is not None]
        target = PAPER["full track"] if "full" in beam else PAPER["UIC60"]
        hermite = [e for e in entries if e["beam"] == beam and e["element"] == "hermite"]
        worst = max(max(abs(r) for r in e["relative_error"]) for e in hermite) if hermite else None
        if not mine:
            out[beam] = {"target_100_500": target, "closest": None, "closest_100_500": None,
                         "largest_hermite_error": worst}
            continue
        best = min(mine, key=lambda e: abs(_at(e, 100) - target[0]) + abs(_at(e, 500) - target[1]))
        out[beam] = {"target_100_500": target, "closest": {k: best[k] for k in
                     ("element", "mass", "foundation", "h", "k")},
                     "closest_100_500": [_at(best, 100), _at(best, 500)],
                     "largest_hermite_error": worst}
    return out


def _figures(folder, entries, beams):
    figs = []
    for beam in beams:
        sel = [e for e in entries if e["beam"] == beam and e["k"] == 10e6 and e["element"] == "hermite"
               and e["mass"] == "consistent" and e["foundation"] == "consistent"]
        spl = [e for e in entries if e["beam"] == beam and e["k"] == 10e6 and e["element"] == "spline"]
        fig, axes = plt.subplots(1, 2, figsize=(11, 4))
        for e in sel:
            rel = np.abs(e["relative_error"])
            j = np.arange(1, rel.size + 1)
            axes[0].semilogy(j, np.maximum(rel, 1e-16), lw=0.8, label=f"Hermite h = {e['h']:.3g} m")
            axes[1].semilogy(j / e["dofs"], np.maximum(rel, 1e-16), lw=0.8, label=f"Hermite h = {e['h']:.3g} m")
        for e in spl:
            rel = np.abs(e["relative_error"])
            j = np.arange(1, rel.size + 1)
            axes[0].semilogy(j, np.maximum(rel, 1e-16), lw=0.8, ls="--", label=f"spline h = {e['h']:.3g} m")
            axes[1].semilogy(j / e["dofs"], np.maximum(rel, 1e-16), lw=0.8, ls="--", label=f"spline h = {e['h']:.3g} m")
        axes[0].set_xscale("log")
        axes[0].set_xlabel("mode number")
        axes[1].set_xlabel("mode number / number of DOFs")
        for ax in axes:
            ax.set_ylabel("|omega_FE / omega - 1|")
            ax.grid(True, which="both", lw=0.3)
        axes[0].legend(fontsize=6, ncol=2)
        axes[0].set_title(f"{beam}, k = 10 MN/m^2", fontsize=9)
        name = f"error_{beam}.png"
        _save(fig, folder / name)
        figs.append((name, f"{beam}: left, the error of a fixed mode falls as the mesh is refined; right, "
                           "at a fixed fraction of the spectrum it does not: the Hermite curves jump at the "
                           "acoustic-optical boundary (half the DOFs), the splines have no optical branch."))
    return figs


def _markdown(m, figs, beams) -> str:
    L = ["# FE natural-frequency errors and mode-order swaps", "",
         "Simply supported 100 m beams against eq. (10); Hermite cubic elements (mass consistent or "
         "lumped, foundation consistent or nodal springs) and C^2 cubic splines.", "",
         "## Errors at modes 100 and 500 (relative, FE sorted index against mode number)", "",
         "| beam | k (MN/m^2) | h (m) | element | mass | foundation | mode 100 | mode 500 | swaps | lowest swapped | weak MAC |",
         "|---|---|---|---|---|---|---|---|---|---|---|"]
    for e in m["entries"]:
        a, b = _at(e, 100), _at(e, 500)
        L.append(f"| {e['beam']} | {e['k'] / 1e6:g} | {e['h']:.3g} | {e['element']} | {e['mass']} | "
                 f"{e['foundation']} | {_pct(a)} | {_pct(b)} | {e['swaps']} | {e['lowest_swapped'] or '-'} | "
                 f"{e['weak_matches']} |")
    L += ["", "## The two-region beam of case study 1 (300 global modes, h = 0.25 m)", "",
          "| element | mass | foundation | error at mode 100 | worst error | swaps | lowest swapped |",
          "|---|---|---|---|---|---|---|"]
    for r in m["two_region"]:
        L.append(f"| {r['element']} | {r['mass']} | {r['foundation']} | {_pct(r['relative_error_100'])} | "
                 f"{_pct(r['worst_relative_error'])} | {r['swaps']} | {r['lowest_swapped'] or '-'} |")
    L += ["", "## A transient run with each discretisation (case study 2, default h and dt)", "",
          "| v (m/s) | element | DOFs | dt (s) | run time (s) | max error / peak vs global modes |",
          "|---|---|---|---|---|---|"]
    for r in m["transient"]:
        L.append(f"| {r['v']:g} | {r['element']} | {r['dofs']} | {r['dt']:.3g} | {r['runtime_s']:.2f} | {r['max_rel']:.2e} |")
    L += ["", "Both are limited by Newmark's period error at these steps; the spline space does it with "
          "half the DOFs.", "", "## The paper's numbers", ""]
    for beam, p in m["paper"].items():
        c = p["closest"]
        if c is None:
            L.append(f"- {beam}: no mesh here has 500 modes.")
            continue
        L.append(f"- {beam}: the paper's {100 * p['target_100_500'][0]:.1f} % / {100 * p['target_100_500'][1]:.1f} % "
                 f"at modes 100 / 500. Closest of our settings: {c['element']}, {c['mass']} mass, "
                 f"{c['foundation']} foundation, h = {c['h']:.3g} m, k = {c['k'] / 1e6:g} MN/m^2: "
                 f"{_pct(p['closest_100_500'][0])} / {_pct(p['closest_100_500'][1])}. The largest Hermite "
                 f"error we found for any mode, mesh and formulation: {_pct(p['largest_hermite_error'])}.")
    L += ["", "An Euler-Bernoulli FE error depends on the mesh through kappa h and on the beam only through "
          "the share of bending in omega^2 (EI kappa^4 against k): where bending dominates, both beams give "
          "the same error at the same mode and mesh. A large difference between two beams at the same mesh, "
          "as the paper reports, points to something our model does not have, such as the shear flexibility "
          "of BEAM54 for a deep full-track section; that is a likely cause, not a measurement.", "",
          "## Figures", ""]
    for name, cap in figs:
        L += [f"![{name}]({name})", "", f"*{cap}*", ""]
    return "\n".join(L) + "\n"


def _pct(x):
    return "-" if x is None else f"{100 * x:.3g} %"


def main(names, out) -> int:
    names = names or ["spectrum_uic60", "spectrum_full_track"]
    m = study(names, out)
    for beam, p in m["paper"].items():
        print(f"{beam}: closest to the paper {p['closest']} -> {p['closest_100_500']}")
    print(f"spectrum study written to {Path(out) / 'spectrum'}/")
    return 0
