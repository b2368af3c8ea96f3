"""FE high-frequency error vs mesh refinement, formulations and mode-order swaps
(Section 4's ANSYS findings), with the smooth-spline discretisation beside it.

``beamjump spectrum CASE... [--out DIR]`` writes ``DIR/spectrum/report.md``,
``metrics.json`` and figures. For every beam, k, mesh and formulation: the relative
error of each FE frequency against eq. (10) (sorted index against mode number), and the
mode-order swaps from the MAC assignment against the exact sine shapes. The two-region
beam of case study 1 is compared with the global modes the same way.
"""
from __future__ import annotations

from dataclasses import replace
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from cases import Case, CaseError, Segment, load  # noqa: E402
from cases.dispersion import SHEAR, available_theories, pinned_frequencies  # noqa: E402

from . import frequencies, mac, methods  # noqa: E402
from .figures import _save  # noqa: E402
from .io import write_atomic, write_json  # noqa: E402

FORMULATIONS = (("hermite", "consistent", "consistent"), ("hermite", "lumped", "consistent"),
                ("hermite", "consistent", "nodal"), ("hermite", "lumped", "nodal"),
                ("spline", "consistent", "consistent"))
# The formulation run under the other beam theories (Hermite with rotary inertia, and the
# interdependent Timoshenko element): BEAM54-like consistent matrices.
THEORY_FORMULATION = FORMULATIONS[0]
PAPER = {"full track": (0.259, 0.785), "UIC60": (0.019, 0.290)}
PAPER_MODES = (100, 500)
# The paper's mode-order statements: at k (N/m^2), the first n mode shapes interchanged, and
# where the expected first mode appeared (None: not said).
PAPER_SWAPS = {"full track": {10e6: (3, 3), 100e6: (11, None)}, "UIC60": {100e6: (5, None)}}


# The discretisation studied, and the exact modes of the two-region beam it is matched with.
FE_METHOD, EXACT_METHOD = "fem", "global-modes"


def fe_spectrum(case: Case, h: float, form, count: int | None = None):
    """The FE spectrum of the case on elements of size h in one formulation (element, mass,
    foundation), the lowest ``count`` modes or all. A preparation of its own, not the
    registry's kept one: the study's dozens of dense spectra are used once each."""
    element, mass, foundation = form
    ready = methods.get(FE_METHOD).prepare(case, {"element_size": h, "element": element, "mass": mass,
                                                  "foundation": foundation})
    return ready.modes(count)


def exact_own(case: Case, n: int):
    """The closed form of the case's own theory (both Timoshenko branches merged): (omega, branch)."""
    omega2, _, branch = pinned_frequencies(case.beam, case.foundation[0].k, case.length, n)
    return np.sqrt(omega2), branch


def exact_pinned(case: Case, n: int) -> np.ndarray:
    """Eq. (10): the Euler-Bernoulli frequencies the paper compared ANSYS with."""
    j = np.arange(1, n + 1)
    L, k = case.length, case.foundation[0].k
    return np.sqrt((j * np.pi / L) ** 4 * case.beam.EI / case.beam.mu + k / case.beam.mu)


def one(case: Case, h: float, form) -> dict:
    """Spectrum errors and swaps of one beam / k / mesh / formulation (pinned-pinned, homogeneous),
    under the case's beam theory.

    ``relative_error``: FE sorted index against eq. (10), the Euler-Bernoulli frequencies (what
    the paper measured ANSYS against); ``own_error``: against the closed form of the same
    theory (:mod:`analytic.pinned`, both Timoshenko branches merged), the discretisation's
    own error.
    """
    element, mass, foundation = form
    spec = fe_spectrum(case, h, form)
    n = spec.omega.size
    rel = spec.omega / exact_pinned(case, n) - 1
    own_omega, own_branch = exact_own(case, n)
    # swaps among the modes the nodes can represent (above one mode per element a sampled
    # sine aliases onto a lower one), counting only strong matches (MAC >= 0.9): nearly
    # coincident low modes on stiff foundations mix in any eigen-solver. Below the first
    # shear-branch mode the expected order is the sines' (shear modes reuse the sines).
    x = spec.x
    shear = np.flatnonzero(own_branch == SHEAR)
    m = min(n, int(spec.element_sizes.size), 300, int(shear[0]) if shear.size else n)
    j = np.arange(1, m + 1)
    shapes = np.sin(np.outer(j, np.pi * x / case.length))
    M = mac.mac(shapes, spec.w[:m], np.gradient(x))
    partner = mac.assign(M)
    strong = M[np.arange(m), partner] >= 0.9
    sw = mac.swaps(np.where(strong, partner, np.arange(m)), M)
    return {"n_elements": int(spec.element_sizes.size), "dofs": spec.dofs, "k": case.foundation[0].k,
            "EI": case.beam.EI, "mu": case.beam.mu, "length": case.length, "theory": case.beam.theory,
            "supports": [case.supports.left, case.supports.right], "element": element, "mass": mass,
            "foundation": foundation, "h": float(spec.element_sizes.max()), "relative_error": rel.tolist(),
            "own_error": (spec.omega / own_omega - 1).tolist(),
            "shear_modes_below_500": int(np.sum(own_branch[:PAPER_MODES[1]] == SHEAR)),
            "swaps": sw["count"], "lowest_swapped": sw["lowest_swapped"], "weak_matches": len(sw["weak"]),
            "swap_modes_checked": m}


def rotary_fit(target) -> dict:
    """The radius of gyration r^2 = I / A at which a Rayleigh beam's bending-dominated
    frequencies fall short of eq. (10) by target[0] at mode 100 of a 100 m pinned beam, and
    the shortfall it then predicts at mode 500 (omega_R / omega_EB = (1 + r^2 kappa^2)^(-1/2)
    where EI kappa^4 >> k)."""
    k100, k500 = (j * np.pi / 100.0 for j in PAPER_MODES)
    r2 = ((1.0 / (1.0 - target[0])) ** 2 - 1.0) / k100**2
    return {"r2": r2, "depth_of_rectangle": float(np.sqrt(12.0 * r2)),
            "predicted_500": float(1.0 - 1.0 / np.sqrt(1.0 + r2 * k500**2))}


def two_region(form, h=0.25) -> dict:
    """Case study 1 (two regions) against its global modes, matched by MAC."""
    case = load("case_study_1")
    element, mass, foundation = form
    n = 300
    spec = fe_spectrum(case, h, form, n + 20)
    found = methods.prepare(case, EXACT_METHOD).modes(n)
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
        ref = methods.run(case, EXACT_METHOD, run, {"points": 2001})
        peak = np.abs(ref.w).max()
        for element in ("hermite", "spline"):
            r = methods.run(case, FE_METHOD, run, {"element": element, "estimate": False})
            rows.append({"v": run.v, "element": element, "dofs": r.numerics["dofs"], "dt": r.numerics["dt"],
                         "runtime_s": r.runtime_s,
                         "max_rel": float(np.abs(resample(r, ref.x) - ref.w).max() / peak)})
    return rows


def study(names, out, regions=FORMULATIONS, transients: bool = True) -> dict:
    """The spectrum study of the cases ``names`` into ``out``/spectrum: every entry of their
    [spectrum] tables, the paper's numbers, and the checks on the bundled case studies, which
    cost most of it (some 90 % on a small table): case study 1's two-region spectrum in each
    formulation of ``regions`` and, if ``transients``, case study 2's transient runs."""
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
                for theory in available_theories(base.beam)[1:]:  # Rayleigh, Timoshenko
                    e = one(replace(case, beam=case.beam.with_theory(theory)), h, THEORY_FORMULATION)
                    e["beam"] = base.name
                    entries.append(e)
    for name, base in beams.items():  # the Rayleigh beam at the r^2 the paper's mode-100 number implies
        fit = rotary_fit(PAPER["full track"] if "full" in name else PAPER["UIC60"])
        fitted = replace(base.beam, theory="rayleigh", A=base.beam.I / fit["r2"])
        h = min(base.extra["spectrum"]["element_sizes"])
        e = one(replace(_with_k(base, 10e6), beam=fitted), h, THEORY_FORMULATION)
        e.update(beam=name, fitted_r2=fit["r2"])
        entries.append(e)
    metrics = {"entries": entries, "two_region": [two_region(f) for f in regions], "paper": _paper(entries, beams),
               "transient": transient() if transients else []}
    figs = _figures(folder, entries, beams)
    write_json(folder / "metrics.json", metrics)
    write_atomic(folder / "report.md", _markdown(metrics, figs, beams))
    return metrics


def _with_k(case: Case, k: float) -> Case:
    return replace(case, foundation=(Segment(case.foundation[0].length, k),))


def _at(e, mode):
    rel = e["relative_error"]
    return rel[mode - 1] if mode <= len(rel) else None


def rayleigh_order(EI, mu, r2, k, length=100.0, modes=60) -> tuple[int, int]:
    """For a pinned Rayleigh beam in closed form, omega_j^2 = (EI kappa^4 + k) / (mu (1 + r^2 kappa^2)):
    the highest mode number out of the sines' order (0: none) and the place of mode 1 in
    ascending frequency. Below kappa^2 = k r^2 / EI the frequencies fall with kappa, so the
    lowest modes come in reverse."""
    kappa = np.arange(1, modes + 1) * np.pi / length
    order = np.argsort((EI * kappa**4 + k) / (mu * (1 + r2 * kappa**2)), kind="stable")
    moved = np.flatnonzero(order != np.arange(modes))
    return (int(moved.max()) + 1 if moved.size else 0), int(np.flatnonzero(order == 0)[0]) + 1


def swap_fit(statements: dict, mu: float, r2: float, length: float = 100.0) -> dict:
    """The range of EI (N m^2) over which a Rayleigh beam of this r^2 makes every statement
    of :data:`PAPER_SWAPS` true (None if none), scanned on 2000 values from 1e6 to 1e10."""
    good = []
    for EI in np.geomspace(1e6, 1e10, 2000):
        if all((n, place or rayleigh_order(EI, mu, r2, k, length)[1]) == rayleigh_order(EI, mu, r2, k, length)
               for k, (n, place) in statements.items()):
            good.append(EI)
    return {"EI_range": [float(min(good)), float(max(good))] if good else None, "r2": r2}


def _paper(entries, beams) -> dict:
    """Which settings come closest to the paper's 25.9 / 78.5 % and 1.9 / 29.0 %, per theory
    and overall. The paper gives no sign, so the magnitudes are compared; the signed errors
    are kept (rotary inertia and shear put the FE below eq. (10), Euler-Bernoulli Hermite
    elements above it)."""
    out = {}
    for beam in beams:
        target = PAPER["full track"] if "full" in beam else PAPER["UIC60"]
        hermite = [e for e in entries if e["beam"] == beam and e["element"] == "hermite"
                   and e["theory"] == "euler-bernoulli"]
        worst = max(max(abs(r) for r in e["relative_error"]) for e in hermite) if hermite else None
        by_theory = {}
        for theory in dict.fromkeys(e["theory"] for e in entries if e["beam"] == beam):
            # ANSYS's BEAM54 is a two-node element: search those settings only
            mine = [e for e in entries if e["beam"] == beam and e["theory"] == theory and "fitted_r2" not in e
                    and e["element"] == "hermite" and _at(e, PAPER_MODES[1]) is not None]
            if not mine:
                continue
            best = min(mine, key=lambda e: abs(abs(_at(e, 100)) - target[0]) + abs(abs(_at(e, 500)) - target[1]))
            by_theory[theory] = {"closest": {key: best[key] for key in ("element", "mass", "foundation", "h", "k",
                                                                        "theory")},
                                 "closest_100_500": [_at(best, 100), _at(best, 500)],
                                 "own_error_100_500": [_at_own(best, 100), _at_own(best, 500)]}
        overall = min(by_theory.values(), key=lambda b: abs(abs(b["closest_100_500"][0]) - target[0])
                      + abs(abs(b["closest_100_500"][1]) - target[1])) if by_theory else None
        fitted = next((e for e in entries if e["beam"] == beam and "fitted_r2" in e), None)
        out[beam] = {"target_100_500": target, "by_theory": by_theory,
                     "fitted_rayleigh": None if fitted is None else {
                         "r2": fitted["fitted_r2"], "h": fitted["h"], "k": fitted["k"],
                         "fe_100_500": [_at(fitted, 100), _at(fitted, 500)],
                         "own_error_100_500": [_at_own(fitted, 100), _at_own(fitted, 500)]},
                     "closest": None if overall is None else overall["closest"],
                     "closest_100_500": None if overall is None else overall["closest_100_500"],
                     "theory": None if overall is None else overall["closest"]["theory"],
                     "rotary_fit": rotary_fit(target), "section_r2": _section_r2(beams[beam]),
                     "swap_statements": {f"{k:g}": list(v) for k, v in _statements(beam).items()},
                     "swaps_with_own_section": _own_swaps(beams[beam]),
                     "swap_fit": swap_fit(_statements(beam), beams[beam].beam.mu, rotary_fit(target)["r2"]),
                     "largest_hermite_error": worst}
    return out


def _statements(beam: str) -> dict:
    return PAPER_SWAPS["full track"] if "full" in beam else PAPER_SWAPS["UIC60"]


def _own_swaps(case: Case) -> dict | None:
    """The closed-form Rayleigh order at the paper's k values with the case's own section."""
    if case.beam.A is None:
        return None
    return {f"{k:g}": list(rayleigh_order(case.beam.EI, case.beam.mu, case.beam.I / case.beam.A, k))
            for k in _statements(case.name)}


def _section_r2(case: Case):
    """The case's own r^2 = J / mu (m^2), or None without a section area."""
    return None if case.beam.A is None else case.beam.I / case.beam.A


def _at_own(e, mode):
    rel = e["own_error"]
    return rel[mode - 1] if mode <= len(rel) else None


def _figures(folder, entries, beams):
    figs = []
    for beam in beams:
        sel = [e for e in entries if e["beam"] == beam and e["k"] == 10e6 and e["element"] == "hermite"
               and e["mass"] == "consistent" and e["foundation"] == "consistent" and e["theory"] == "euler-bernoulli"]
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
        figs += _theory_figure(folder, entries, beams[beam], beam)
    return figs


def _theory_figure(folder, entries, case, beam):
    """FE frequencies under each theory against eq. (10), beside each theory's closed form."""
    finest = [e for e in entries if e["beam"] == beam and e["k"] == 10e6 and e["element"] == "hermite"
              and e["mass"] == "consistent" and e["foundation"] == "consistent" and "fitted_r2" not in e]
    if not finest:
        return []
    h = min(e["h"] for e in finest)
    fig, ax = plt.subplots(figsize=(7, 4))
    for e in (e for e in finest if e["h"] == h):
        rel = -np.asarray(e["relative_error"])
        j = np.arange(1, rel.size + 1)
        line, = ax.plot(j, 100 * rel, lw=1.0, label=f"FE {e['theory']}, h = {h:.3g} m")
        n = min(rel.size, 1000)
        exact = exact_own(replace(_with_k(case, 10e6), beam=case.beam.with_theory(e["theory"])), n)[0]
        ax.plot(np.arange(1, n + 1), 100 * (1 - exact / exact_pinned(_with_k(case, 10e6), n)), lw=2.5,
                alpha=0.3, color=line.get_color(), label=f"closed form {e['theory']}")
    target = PAPER["full track"] if "full" in beam else PAPER["UIC60"]
    ax.plot(PAPER_MODES, 100 * np.asarray(target), "k*", ms=10, label="paper (ANSYS)")
    ax.set_xlim(0, 1000)
    ax.set_xlabel("mode number")
    ax.set_ylabel("shortfall below eq. (10), %")
    ax.grid(True, lw=0.3)
    ax.legend(fontsize=7)
    ax.set_title(f"{beam}, k = 10 MN/m^2", fontsize=9)
    name = f"theories_{beam}.png"
    _save(fig, folder / name)
    return [(name, f"{beam}: how far each theory's frequencies fall below eq. (10) (FE thin lines, closed "
                   "forms wide), and the paper's two ANSYS numbers.")]


def _markdown(m, figs, beams) -> str:
    L = ["# FE natural-frequency errors and mode-order swaps", "",
         "Simply supported 100 m beams against eq. (10); Hermite cubic elements (mass consistent or "
         "lumped, foundation consistent or nodal springs) and C^2 cubic splines.", "",
         "## Errors at modes 100 and 500 (relative, FE sorted index against mode number)", "",
         "Against eq. (10), the Euler-Bernoulli frequencies, and (own) against the closed form of the "
         "element's own theory: the discretisation error proper.", "",
         "| beam | theory | k (MN/m^2) | h (m) | element | mass | foundation | mode 100 | mode 500 | own 100 | "
         "own 500 | swaps | lowest swapped | weak MAC |",
         "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|"]
    for e in m["entries"]:
        a, b = _at(e, 100), _at(e, 500)
        L.append(f"| {e['beam']} | {e['theory']} | {e['k'] / 1e6:g} | {e['h']:.3g} | {e['element']} | {e['mass']} | "
                 f"{e['foundation']} | {_pct(a)} | {_pct(b)} | {_pct(_at_own(e, 100))} | {_pct(_at_own(e, 500))} | "
                 f"{e['swaps']} | {e['lowest_swapped'] or '-'} | {e['weak_matches']} |")
    if m["two_region"]:
        L += ["", "## The two-region beam of case study 1 (300 global modes, h = 0.25 m)", "",
              "| element | mass | foundation | error at mode 100 | worst error | swaps | lowest swapped |",
              "|---|---|---|---|---|---|---|"]
    for r in m["two_region"]:
        L.append(f"| {r['element']} | {r['mass']} | {r['foundation']} | {_pct(r['relative_error_100'])} | "
                 f"{_pct(r['worst_relative_error'])} | {r['swaps']} | {r['lowest_swapped'] or '-'} |")
    if m["transient"]:
        L += ["", "## A transient run with each discretisation (case study 2, default h and dt)", "",
              "| v (m/s) | element | DOFs | dt (s) | run time (s) | max error / peak vs global modes |",
              "|---|---|---|---|---|---|"]
    for r in m["transient"]:
        L.append(f"| {r['v']:g} | {r['element']} | {r['dofs']} | {r['dt']:.3g} | {r['runtime_s']:.2f} | {r['max_rel']:.2e} |")
    if m["transient"]:
        L += ["", "Both are limited by Newmark's period error at these steps; the spline space does it with "
              "half the DOFs."]
    L += ["", "## The paper's numbers: a difference of beam theory", ""]
    L += _paper_markdown(m["paper"], beams, m["entries"])
    L += ["## Figures", ""]
    for name, cap in figs:
        L += [f"![{name}]({name})", "", f"*{cap}*", ""]
    return "\n".join(L) + "\n"


def _paper_markdown(paper, beams, entries) -> list[str]:
    """The verdict on Section 4's numbers, per beam: what each theory's closest setting gives."""
    L = []
    for beam, p in paper.items():
        t100, t500 = p["target_100_500"]
        L.append(f"### {beam}: the paper's {100 * t100:.1f} % / {100 * t500:.1f} % at modes 100 / 500")
        L.append("")
        if not p["by_theory"]:
            L += ["No mesh here has 500 modes.", ""]
            continue
        L += ["| theory of the FE | closest setting | mode 100 | mode 500 | own error 100 | own error 500 |",
              "|---|---|---|---|---|---|"]
        for theory, b in p["by_theory"].items():
            c = b["closest"]
            L.append(f"| {theory} | {c['mass']} mass, {c['foundation']} foundation, h = {c['h']:.3g} m, "
                     f"k = {c['k'] / 1e6:g} MN/m^2 | {_pct(b['closest_100_500'][0])} | {_pct(b['closest_100_500'][1])} | "
                     f"{_pct(b['own_error_100_500'][0])} | {_pct(b['own_error_100_500'][1])} |")
        fit, r2 = p["rotary_fit"], p["section_r2"]
        L += ["", f"A Rayleigh beam falls {100 * t100:.1f} % short of eq. (10) at mode 100 when r^2 = I / A = "
              f"{fit['r2']:.4g} m^2 (a rectangle {fit['depth_of_rectangle']:.3g} m deep); the same r^2 then predicts "
              f"{100 * fit['predicted_500']:.2f} % at mode 500 against the paper's {100 * t500:.1f} %."
              + ("" if r2 is None else f" This case's own section has r^2 = {r2:.4g} m^2."), ""]
        f = p["fitted_rayleigh"]
        if f is not None and f["fe_100_500"][1] is not None:
            L += [f"The FE with rotary inertia at that r^2 (h = {f['h']:.3g} m, k = {f['k'] / 1e6:g} MN/m^2): "
                  f"{_pct(f['fe_100_500'][0])} / {_pct(f['fe_100_500'][1])} against eq. (10), its own error "
                  f"{_pct(f['own_error_100_500'][0])} / {_pct(f['own_error_100_500'][1])}.", ""]
        L += [_verdict(p), ""]
        said = "; ".join(f"at {float(k) / 1e6:g} MN/m^2 the first {n} interchanged"
                         + (f", the first mode's shape in place {place}" if place else "")
                         for k, (n, place) in p["swap_statements"].items())
        own = p["swaps_with_own_section"]
        L.append(f"Mode order. The paper: {said}. A Rayleigh beam reverses its lowest modes, those with "
                 "kappa^2 < k r^2 / EI (their frequencies fall with kappa)."
                 + ("" if own is None else " With this case's section (closed form): " + "; ".join(
                     f"at {float(k) / 1e6:g} MN/m^2 " + (f"the first {n} interchanged, mode 1 in place {place}"
                                                         if n else "the sines' order")
                     for k, (n, place) in own.items()) + ".")
                 + (f" With r^2 = {p['swap_fit']['r2']:.3g} m^2 every statement holds for EI from "
                    f"{p['swap_fit']['EI_range'][0]:.3g} to {p['swap_fit']['EI_range'][1]:.3g} N m^2 (this case: "
                    f"{beams[beam].beam.EI:.3g})." if p["swap_fit"]["EI_range"] else
                    f" No EI makes every statement hold at r^2 = {p['swap_fit']['r2']:.3g} m^2."))
        L.append("")
    L += ["### Mode-order swaps by theory (consistent matrices, finest mesh)", "",
          "| beam | theory | k (MN/m^2) | swaps among the modes checked | lowest swapped |", "|---|---|---|---|---|"]
    for e in entries:
        if e["element"] != "hermite" or (e["mass"], e["foundation"]) != ("consistent", "consistent") \
                or "fitted_r2" in e:
            continue
        finest = min(f["h"] for f in entries if f["beam"] == e["beam"])
        if e["h"] == finest:
            L.append(f"| {e['beam']} | {e['theory']} | {e['k'] / 1e6:g} | {e['swaps']} of {e['swap_modes_checked']} | "
                     f"{e['lowest_swapped'] or '-'} |")
    L += ["", "Swaps are counted against the sines' order below the first shear-branch mode (the shear "
          "branch reuses the sines). The paper's swapped low modes on stiff foundations come from lumped "
          "mass (the table above), not from the beam theory: rotary inertia and shear barely move modes "
          "whose frequency is mostly foundation.", ""]
    return L


def _verdict(p) -> str:
    """One sentence per beam: which theory, with which section, reproduces the two numbers."""
    t = p["target_100_500"]
    miss = {theory: max(abs(abs(b["closest_100_500"][i]) - t[i]) for i in (0, 1))
            for theory, b in p["by_theory"].items()}
    best = min(miss, key=miss.get)
    fit = p["rotary_fit"]
    text = (f"Verdict: with this case's section the closest theory is {best}, within "
            f"{100 * miss[best]:.2g} percentage points at both modes")
    if miss[best] <= 0.01:
        others = [t for t in miss if t != best and miss[t] > 0.01]
        return (text + f"; the {best} beam reproduces the paper's numbers"
                + (f" ({', '.join(others)}: off by {', '.join(f'{100 * miss[t]:.2g}' for t in others)} points)"
                   if others else "") + ".")
    return (text + f": no theory reproduces the paper with this section. Rotary inertia at r^2 = {fit['r2']:.3g} m^2 "
            f"reproduces both numbers with one parameter ({100 * fit['predicted_500']:.2f} % against "
            f"{100 * t[1]:.1f} % at mode 500), so the paper's model most likely had a section with that I / A, "
            f"{fit['r2'] / p['section_r2']:.3g} times this case's." if p["section_r2"] else text + ".")


def _pct(x):
    return "-" if x is None else f"{100 * x:.3g} %"


def main(names, out) -> int:
    names = names or ["spectrum_uic60", "spectrum_full_track"]
    m = study(names, out)
    for beam, p in m["paper"].items():
        print(f"{beam}: closest to the paper {p['closest']} -> {p['closest_100_500']}")
    print(f"spectrum study written to {Path(out) / 'spectrum'}/")
    return 0
