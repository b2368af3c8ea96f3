"""FE natural frequencies and mode order against the analytic global modes.

Modes are matched by shape (MAC on the FE nodes, lumped nodal mass weights, optimal
one-to-one assignment), never by sorted index, so a mode-order swap shows as a swap
and not as a frequency error.
"""
from __future__ import annotations

import numpy as np

from analytic import global_modes, staircase
from cases import Case, CaseError
from fem import eigen
from fem import solve as fem_solve

from . import figures, mac

TABLE_MODES = (1, 2, 5, 10, 20, 50, 100, 200, 500)


def match(omega_a, shapes_a, omega_f, shapes_f, weights):
    """Per analytic mode: FE partner index, relative frequency error, MAC; plus the swaps."""
    M = mac.mac(shapes_a, shapes_f, weights)
    partner = mac.assign(M)
    rel = (omega_f[partner] - omega_a) / omega_a
    return partner, rel, M, mac.swaps(partner, M)


def compare(case: Case, results: dict, skipped: dict, folder, figs: list, count: int = 500):
    if "fem" in skipped or "global-modes" in skipped or not results:
        return None
    fe = next(iter(results.values())).get("fem")
    if fe is None:
        return None
    opts = fe.numerics
    sysm = fem_solve.system(case, opts["element_size"], opts["element"], opts["mass"], opts["foundation"])
    mesh = sysm.mesh
    n = int(min(count, sysm.free.size // 3))
    # a graded zone as the global modes' default staircase at the case's speed (its
    # frequencies carry the staircase's O(steps^-2) error beside the FE's own)
    stepped = staircase.staircase(case, staircase.default_steps(case, case.load.v)) if case.graded else case
    try:
        found = global_modes.find(stepped, n)
    except CaseError:
        return None
    spec = eigen.spectrum(sysm, count=min(n + 20, sysm.free.size - 2))
    trib = np.zeros(mesh.x.size)
    np.add.at(trib, np.arange(mesh.n_elements), 0.5 * mesh.h)
    np.add.at(trib, np.arange(1, mesh.n_elements + 1), 0.5 * mesh.h)
    shapes_a = found.modes.shapes(mesh.x)
    partner, rel, M, sw = match(found.omega, shapes_a, spec.omega, spec.w, case.beam.mu * trib)
    table = [{"mode": j, "omega": float(found.omega[j - 1]), "omega_fe": float(spec.omega[partner[j - 1]]),
              "relative_error": float(rel[j - 1]), "mac": float(M[j - 1, partner[j - 1]])}
             for j in TABLE_MODES if j <= n]
    figures.frequency_errors(folder / "frequency_error.png", np.arange(1, n + 1), rel)
    figures.mac_matrix(folder / "mac.png", M)
    figs.append(("frequency_error.png", "Relative FE frequency error of each analytic mode, matched by "
                 "shape: it grows with the mode number as the mesh resolves fewer points per wavelength."))
    figs.append(("mac.png", "MAC between analytic and FE modes: a clean diagonal means no mode-order swaps; "
                 "off-diagonal bright cells are swapped modes."))
    tol = case.tolerances.get("frequency")
    worst = float(np.max(np.abs(rel)))
    return {"count": n, "fe": f"h = {opts['element_size']:.4g} m, {opts['mass']} mass, "
                              f"{opts['foundation']} foundation",
            "relative_error": rel.tolist(), "partner": (partner + 1).tolist(), "table": table, "swaps": sw,
            "worst_relative_error": worst, "tolerance": tol,
            "verdict": None if tol is None else ("pass" if worst <= tol else "fail")}
