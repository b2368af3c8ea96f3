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
