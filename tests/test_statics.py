"""The exact static solution: closed forms, reciprocity and equilibrium."""
import numpy as np
import pytest

from analytic import statics
from helpers import make_case

EI = 210e9 * 6110e-8


def test_long_beam_is_hetenyi():
    k = 20e6
    case = make_case([(120.0, k), (80.0, k)])
    x = np.linspace(0, 200, 2001)
    G = statics.green(case, np.array([100.0, 120.0]), x)
    beta = (k / (4 * EI)) ** 0.25
    for row, a in zip(G, (100.0, 120.0)):
        r = np.abs(x - a)
        ref = beta / (2 * k) * np.exp(-beta * r) * (np.cos(beta * r) + np.sin(beta * r))
        assert np.max(np.abs(row - ref)) <= 1e-12 * ref.max()


def test_bare_simply_supported_beam():
    case = make_case([(30.0, 0.0)])
    x = np.linspace(0, 30, 61)
    a, L = 10.0, 30.0
    b = L - a
    ref = np.where(x <= a, b * x * (L**2 - b**2 - x**2), a * (L - x) * (L**2 - a**2 - (L - x) ** 2)) / (6 * EI * L)
    assert np.max(np.abs(statics.green(case, [a], x)[0] - ref)) <= 1e-12 * ref.max()


@pytest.mark.parametrize("supports", [("free", "free"), ("pinned", "clamped"), ("clamped", "free")])
def test_reciprocity_including_nodes(supports):
    case = make_case([(37.0, 2e6), (81.0, 40e6), (23.0, 0.5e6)], supports=supports)
    xs = np.array([0.0, 10.0, 37.0, 50.0, 118.0, 130.0, 141.0])
    G = statics.green(case, xs, xs)
    assert np.max(np.abs(G - G.T)) <= 1e-12 * np.abs(G).max()


def test_free_beam_foundation_carries_the_load():
    case = make_case([(37.0, 2e6), (81.0, 40e6), (23.0, 0.5e6)], supports=("free", "free"))
    g, w = np.polynomial.legendre.leggauss(10)
    e = np.linspace(0, 141, 1411)
    xq = ((e[1:] + e[:-1])[:, None] / 2 + (e[1:] - e[:-1])[:, None] / 2 * g).ravel()
    wq = ((e[1:] - e[:-1])[:, None] / 2 * w).ravel()
    k = np.where(xq < 37, 2e6, np.where(xq < 118, 40e6, 0.5e6))
    G = statics.green(case, np.array([0.0, 12.3, 37.0, 100.0, 141.0]), xq)
    assert np.allclose((G * k * wq).sum(axis=1), 1.0, rtol=1e-10)


@pytest.mark.parametrize("segments,supports,theory", [
    ([(100.0, 20e6), (100.0, 40e6)], ("pinned", "pinned"), None),
    ([(20.0, 0.0), (30.0, 1e7), (10.0, 5e8)], ("clamped", "pinned"), None),
    ([(40.0, 1e7)], ("clamped", "free"), None),
    ([(15.0, 2e7), (15.0, 6e7)], ("pinned", "pinned"), "timoshenko"),
])
def test_the_static_deflection_of_many_forces_is_their_greens_functions_summed(segments, supports, theory):
    import cases
    from helpers import case_dict
    d = case_dict(segments)
    d["supports"] = {"left": supports[0], "right": supports[1]}
    if theory:
        d["beam"].update(theory=theory, A=2 * 76.7e-4, G=81e9, shear_coefficient=0.4)
    case = cases.from_dict(d)
    rng = np.random.default_rng(7)
    edges = np.asarray(case.edges)
    x_load = np.concatenate([edges, rng.uniform(0.0, case.length, 700)])  # the ends and the changes too
    W = rng.uniform(-1.0, 2.0, (3, x_load.size)) * (rng.uniform(size=(3, x_load.size)) > 0.4)
    x = np.concatenate([edges, np.linspace(0.0, case.length, 301)])
    ref = W @ statics.green(case, x_load, x)
    assert np.abs(statics.loaded(case, x_load, W, x) - ref).max() <= 1e-12 * np.abs(ref).max()


@pytest.mark.parametrize("load_step, point_step", [(0.025, 0.1), (0.2, 0.05), (-0.025, 0.1), (0.03, 0.1)])
def test_greens_function_on_two_uniform_grids_equals_it_pair_by_pair(load_step, point_step):
    # commensurate grids take the lattice of differences (one evaluation per distinct x - s,
    # the block a strided view); 0.03 against 0.1 is not commensurate and takes every pair
    case = make_case([(30.0, 20e6), (25.0, 80e6)], supports=("pinned", "clamped"))
    s = (27.5 if load_step < 0 else 1.0) + load_step * np.arange(1000)
    s = s[(s > 0.0) & (s < case.length)]
    x = np.arange(0.0, case.length + 1e-9, point_step)
    for derivative in (0, 1, 2):
        grid = statics.green(case, s, x, derivative)
        pairs = [statics.green(case, s, x[i:i + 1], derivative)[:, 0] for i in range(0, x.size, 37)]
        assert np.abs(grid[:, ::37] - np.stack(pairs, axis=1)).max() <= 1e-12 * np.abs(grid).max()
    S, X = np.meshgrid(s, x, indexing="ij")
    assert np.abs(statics.green(case, s, x) - statics.green_pairs(case, S.ravel(), X.ravel()).reshape(S.shape)).max() \
        <= 1e-12 * np.abs(statics.green(case, s, x)).max()
