import os

# One BLAS thread per test worker: pytest-xdist already runs a worker per core, and OpenBLAS's own
# threads on top of that oversubscribe the cores (measured: 32 min of user time in 18 min on 2 cores).
# Set before numpy is first imported, which is what the thread pool reads.
for _variable in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_variable, "1")

from hypothesis import HealthCheck, settings

# For the same reason a parallel run's workers march the global modes' vehicles without the
# geometry's worker thread (analytic.vehicle_modes.geometry_thread; its own test asks for it).
if os.environ.get("PYTEST_XDIST_WORKER"):
    from analytic import vehicle_modes

    vehicle_modes.GEOMETRY_THREAD = False

settings.register_profile("ci", derandomize=True, max_examples=25, deadline=None,
                          suppress_health_check=[HealthCheck.too_slow], print_blob=True)
settings.register_profile("deep", max_examples=500, deadline=None,
                          suppress_health_check=[HealthCheck.too_slow])
settings.load_profile(os.environ.get("HYPOTHESIS_PROFILE", "ci"))


def pytest_collection_modifyitems(items):
    """xdist groups (``--dist loadgroup``; ungrouped tests go to whichever worker is free): the
    estimate checks of one run share a group (their truth is cached per run; with the whole
    module on one worker, as ``--dist loadfile`` had it, that module alone took 14 of the
    suite's 17.5 minutes), and a module with a module-scoped fixture stays on one worker."""
    import pytest

    for item in items:
        if getattr(item, "module", None) is None:  # doctests: any worker
            continue
        module = item.module.__name__.rsplit(".", 1)[-1]
        if module == "test_estimates" and hasattr(item, "callspec"):
            group = f"estimates-{item.callspec.params['name']}-{item.callspec.params['i']}"
        elif module in MODULE_FIXTURES:
            group = module
        else:
            continue
        item.add_marker(pytest.mark.xdist_group(group))


MODULE_FIXTURES = ("test_methods",)  # modules whose tests share a module-scoped fixture
