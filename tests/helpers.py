"""Small builders shared by the tests (no expected values live here)."""
import numpy as np

import cases

UIC60x2 = {"E": 210e9, "I": 6110e-8, "mu": 119.87}


def case_dict(segments, supports=("pinned", "pinned"), P=166.8e3, v=100.0, damping=None, **extra):
    d = {"beam": dict(UIC60x2),
         "foundation": [{"length": float(l), "k": float(k)} for l, k in segments],
         "supports": {"left": supports[0], "right": supports[1]},
         "load": {"P": P, "v": v}}
    if damping:
        d["damping"] = damping
    d.update(extra)
    return d


def make_case(segments, **kw):
    return cases.from_dict(case_dict(segments, **kw))


def two_segment_toml(name, lengths, ks, v, c, extra=""):
    """A short two-segment case file (2 x UIC60, pinned ends, viscous damping) as TOML text."""
    return f"""
name = "{name}"
[beam]
E = 210e9
I = 6110e-8
mu = 119.87
[[foundation]]
length = {lengths[0]}
k = {ks[0]}
[[foundation]]
length = {lengths[1]}
k = {ks[1]}
[supports]
left = "pinned"
right = "pinned"
[load]
P = 166.8e3
v = {v}
[damping]
c = {c}
{extra}"""


def fryba(EI, mu, L, P, v, x, t, terms=400):
    """Fryba's simply supported bare beam under a moving force, undamped:
    w = w0 sum 1/(j^2 (j^2 - alpha^2)) [sin j w t - alpha/j sin w_j t] sin(j pi x / L),
    with the resonance limit (sin w t - w t cos w t) / 2 where j = alpha."""
    om1 = (np.pi / L) ** 2 * np.sqrt(EI / mu)
    om, alpha = np.pi * v / L, np.pi * v / L / om1
    j = np.arange(1, terms + 1)[:, None, None]
    tt, xx = np.asarray(t, float)[None, :, None], np.asarray(x, float)[None, None, :]
    with np.errstate(divide="ignore", invalid="ignore"):
        term = (np.sin(j * om * tt) - alpha / j * np.sin(j**2 * om1 * tt)) / (j**2 * (j**2 - alpha**2))
    res = np.isclose(j**2, alpha**2, rtol=1e-12, atol=0)
    limit = (np.sin(om1 * tt) - om1 * tt * np.cos(om1 * tt)) / 2
    term = np.where(res, limit, term)
    return 2 * P * L**3 / (np.pi**4 * EI) * np.sum(term * np.sin(j * np.pi * xx / L), axis=0)


def bare_span_coordinates(EI, mu, L, v, t, terms):
    """Modal coordinates q_j(t) (terms, len(t)) of a unit force crossing a simply supported bare
    span undamped, entering at x = 0 at t = 0: Fryba's forced part while it is on the span,
    q_j = 2 / (mu L) (sin Om t - Om / om sin om t) / (om^2 - Om^2), Om = j pi v / L, and free
    vibration from its state at L / v after it leaves (nothing before it enters).
    w(x, t) = sum_j q_j(t) sin(j pi x / L)."""
    j = np.arange(1, terms + 1)[:, None]
    om = (j * np.pi / L) ** 2 * np.sqrt(EI / mu)
    Om = j * np.pi * v / L
    if np.any(np.isclose(om, Om, rtol=1e-9)):
        raise ValueError("bare_span_coordinates: a resonant speed (om_j = Om_j)")
    a = 2.0 / (mu * L) / (om**2 - Om**2)
    t = np.asarray(t, float)[None, :]
    T = L / v
    on = np.clip(t, 0.0, T)
    q_on = a * (np.sin(Om * on) - Om / om * np.sin(om * on))
    q_T = a * (np.sin(Om * T) - Om / om * np.sin(om * T))
    dq_T = a * Om * (np.cos(Om * T) - np.cos(om * T))
    q_off = q_T * np.cos(om * (t - T)) + dq_T / om * np.sin(om * (t - T))
    return np.where(t < 0.0, 0.0, np.where(t <= T, q_on, q_off))


def bare_span_train(EI, mu, L, v, axles, x, t, terms=100):
    """w (len(t), len(x)) of axles [(offset, P)] crossing the bare span, superposed in closed form."""
    q = sum(P * bare_span_coordinates(EI, mu, L, v, np.asarray(t, float) - off / v, terms) for off, P in axles)
    j = np.arange(1, terms + 1)[:, None]
    return q.T @ np.sin(j * np.pi * np.asarray(x, float)[None, :] / L)


def to_toml(d: dict) -> str:
    """A case dictionary (as :func:`case_dict` builds) as TOML text: scalars, strings, lists
    of numbers or strings, tables, arrays of tables and arrays of tables inside a table."""
    def value(v):
        if isinstance(v, bool):
            return "true" if v else "false"
        if isinstance(v, str):
            return f'"{v}"'
        if isinstance(v, list):
            return "[" + ", ".join(value(x) for x in v) + "]"
        return repr(float(v)) if isinstance(v, float) else str(v)

    def table(name, t):
        lines = [f"[{name}]"] + [f"{k} = {value(v)}" for k, v in t.items() if not _nested(v)]
        for k, v in t.items():
            if isinstance(v, dict):
                lines += table(f"{name}.{k}", v)
            elif _nested(v):
                for item in v:
                    lines += [f"[[{name}.{k}]]"] + [f"{a} = {value(b)}" for a, b in item.items()]
        return lines

    lines = [f"{k} = {value(v)}" for k, v in d.items() if not isinstance(v, dict) and not _nested(v)]
    for k, v in d.items():
        if isinstance(v, dict):
            lines += table(k, v)
        elif _nested(v):
            for item in v:
                lines += [f"[[{k}]]"] + [f"{a} = {value(b)}" for a, b in item.items()]
    return "\n".join(lines) + "\n"


def _nested(v) -> bool:
    return isinstance(v, list) and bool(v) and isinstance(v[0], dict)


def posting_square(item, post):
    """A worker for compare.sweep.execute.in_processes: posts two labels, returns item^2."""
    post(f"{item} a")
    post(f"{item} b")
    return item * item


def refusing_odd(item, post):
    """A worker that refuses an odd item as bad input and returns an even one."""
    from cases import CaseError
    if item % 2:
        raise CaseError(f"item: refused {item}")
    return item
