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


# Long convergence and agreement studies, run by the second test command (``-m slow``; the
# README says what each command covers): each is a (module, test name[, parameter id prefix]),
# with its measured duration on 2 busy cores. Together about 880 s of worker time (2026-12-24;
# three FE runs at the resolution their truths need, and from the first command's 920 tests its
# longest studies, 330 s of its 1100 s of worker time: 2026-12-25).
SLOW = {
    ("test_vehicles", "test_a_unilateral_wheel_flies_freely_where_it_loses_contact_and_else_is_the_bilateral_one",
     "fem-"): 43,
    ("test_vehicles", "test_a_light_leading_wheels_landing_throws_the_one_behind_it_off_the_rail"): 66,
    ("test_vehicles", "test_a_feather_wheel_under_a_soft_suspension_is_the_constant_force", "fem"): 13,
    ("test_vehicles", "test_on_a_rigid_track_a_dip_excites_the_vehicle_as_a_base_motion", "spring-fem"): 10,
    ("test_vehicles", "test_on_a_rigid_track_a_dip_excites_the_vehicle_as_a_base_motion", "rigid-fem"): 28,
    ("test_trains", "test_global_modes_half_beams_and_fem_agree_on_a_drawn_train"): 63,
    ("test_trains", "test_the_report_judges_the_envelopes_and_fails_one_that_cannot_resolve"): 40,
    ("test_trains", "test_a_train_sweep_records_each_train_beside_one_axle_and_resumes"): 34,
    ("test_properties", "test_a_drawn_graded_segment_s_staircase_converges_at_second_order"): 10,
    ("test_properties", "test_methods_agree_on_two_segment_cases"): 53,
    ("test_properties", "test_a_drawn_graded_segment_by_global_modes_is_the_fe_s"): 14,
    # every shipped run's estimates against their truths (the train's and the graded case's 95 and
    # 34 s, the other cases' 150 s together, case study 1 the longest at 44 s)
    ("test_estimates", "test_own_estimate_bounds_the_true_error_within_a_factor_10"): 280,
    ("test_spectrum", "test_study_outputs"): 12,
    ("test_sweep", "test_a_vehicle_sweep_keeps_each_tracks_contact_force_as_the_fe_carries_it"): 32,
    ("test_transition", "test_the_global_modes_estimate_covers_the_staircase_against_a_finer_one"): 5,
    ("test_vehicles", "test_on_case_study_2_global_modes_and_fem_carry_the_vehicle_alike"): 72,
    ("test_fem", "test_collocation_of_a_moving_force_converges_to_the_mesh_s_limit_and_beats_newmark_at_its_step"): 24,
    ("test_global_modes", "test_against_50_digit_continuity_determinant"): 26,
    ("test_vehicles", "test_inside_the_unstable_zone_the_fe_run_grows_at_the_characteristic_roots_rate"): 18,
    ("test_vehicles", "test_both_fe_integrators_carry_a_vehicle_on_a_contact_spring_as_the_global_modes_do",
     "newmark"): 14,
    ("test_transition", "test_a_graded_zone_shrinking_to_nothing_converges_to_the_sudden_jump", "fem-"): 11,
    ("test_rates", "test_global_modes_and_the_fem_give_the_same_velocity_envelope_of_a_train"): 14,
}


def _slow(module: str, item) -> bool:
    name = item.originalname if hasattr(item, "originalname") else item.name
    param = item.callspec.id if hasattr(item, "callspec") else ""
    return any(entry[0] == module and entry[1] == name and (len(entry) < 3 or param.startswith(entry[2]))
               for entry in SLOW)


def pytest_collection_modifyitems(items):
    """The slow studies (SLOW) marked ``slow``; and xdist groups (``--dist loadgroup``; ungrouped tests go to whichever worker is free): the
    estimate checks of one run share a group (their truth is cached per run; with the whole
    module on one worker, as ``--dist loadfile`` had it, that module alone took 14 of the
    suite's 17.5 minutes), and a module with a module-scoped fixture stays on one worker."""
    import pytest

    for item in items:
        if getattr(item, "module", None) is None:  # doctests: any worker
            continue
        module = item.module.__name__.rsplit(".", 1)[-1]
        if _slow(module, item):
            item.add_marker(pytest.mark.slow)
        if module == "test_estimates" and hasattr(item, "callspec"):
            group = f"estimates-{item.callspec.params['name']}-{item.callspec.params['i']}"
        elif module in MODULE_FIXTURES:
            group = module
        else:
            continue
        item.add_marker(pytest.mark.xdist_group(group))


MODULE_FIXTURES = ("test_methods",)  # modules whose tests share a module-scoped fixture
