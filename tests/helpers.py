"""Small builders shared by the tests (no expected values live here)."""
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
