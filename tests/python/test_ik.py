"""The IK solvers from Python: the same solutions as the C++ solvers, batched or not, reachable
targets reached, options set by keyword, bad targets refused."""
import numpy as np
import pytest

import hudor
from conftest import cpp_reference

Robot = hudor.kinematics.JacoAllegro
STATUS = ["converged", "max_iterations", "stalled", "unreachable"]  # retarget::IkStatus's order


def reachable(count, seed):
    """Tip targets of random configurations near mid-range (reachable), and seeds near them."""
    rng = np.random.default_rng(seed)
    mid = Robot.mid_limits()
    span = np.where(np.isfinite(Robot.upper_limits - Robot.lower_limits), Robot.upper_limits - Robot.lower_limits, 2.0)
    q_true = np.clip(mid + 0.15 * span * rng.uniform(-1, 1, (count, Robot.dof)), Robot.lower_limits, Robot.upper_limits)
    seeds = np.clip(q_true + 0.05 * rng.standard_normal((count, Robot.dof)), Robot.lower_limits, Robot.upper_limits)
    return Robot.tip_positions(q_true), seeds, q_true


@pytest.mark.parametrize("solver,make", [("dls", lambda: Robot.DampedLeastSquaresIk()),
                                         ("gd", lambda: Robot.GradientDescentIk()),
                                         ("table", lambda: Robot.TableClearanceIk(hudor.collision.Table.halfspace([0, 0, 1], -0.3)))])
def test_solutions_match_the_cpp_solver(solver, make, tmp_path):
    targets, seeds, _ = reachable(6, 4)
    extra = {"table": np.array([0.0, 0.0, 1.0, -0.3])} if solver == "table" else {}
    cpp = cpp_reference("ik", tmp_path, "JacoAllegro", solver, targets=targets, seeds=seeds, **extra)
    result = make().solve(targets, seeds)
    np.testing.assert_array_equal(result.q, cpp["q"])
    np.testing.assert_array_equal(result.residual_m, cpp["residual"])
    assert result.status == [STATUS[s] for s in cpp["status"]]


def test_damped_least_squares_reaches_reachable_targets():
    targets, seeds, _ = reachable(5, 9)
    result = Robot.DampedLeastSquaresIk().solve(targets, seeds)
    assert result.status == ["converged"] * 5
    reached = Robot.tip_positions(result.q)
    assert np.max(np.linalg.norm(reached - targets, axis=2)) <= Robot.DampedLeastSquaresOptions().position_tolerance_m
    assert all(Robot.within_limits(q) for q in result.q)


def test_a_batch_equals_one_solve_per_target():
    targets, seeds, _ = reachable(4, 2)
    ik = Robot.DampedLeastSquaresIk()
    batch = ik.solve(targets, seeds)
    for m in range(4):
        one = ik.solve(targets[m], seeds[m])
        np.testing.assert_array_equal(one.q, batch.q[m])
        assert one.status == batch.status[m] and one.iterations == batch.iterations[m]
    shared = ik.solve(targets, seeds[0])  # one seed for every target
    np.testing.assert_array_equal(shared.q[1], ik.solve(targets[1], seeds[0]).q)


def test_bounds_are_honoured():
    targets, seeds, _ = reachable(1, 5)
    lower, upper = Robot.lower_limits.copy(), Robot.upper_limits.copy()
    upper[1] = lower[1] = seeds[0][1]  # the shoulder held where it is
    result = Robot.DampedLeastSquaresIk().solve(targets[0], seeds[0], lower=lower, upper=upper)
    assert result.q[1] == seeds[0][1]
    with pytest.raises(ValueError, match="lower <= upper"):
        Robot.DampedLeastSquaresIk().solve(targets[0], seeds[0], lower=upper + 1, upper=upper)


def test_a_pose_target_is_reached():
    arm = hudor.kinematics.KinovaJ2n6s300
    q_true = arm.mid_limits() + 0.2
    pose = arm.tip_pose(q_true, 0)
    result = arm.DampedLeastSquaresIk().solve_pose(0, pose, arm.mid_limits())
    assert result.status == "converged"
    np.testing.assert_allclose(arm.tip_pose(result.q, 0), pose, atol=1e-3)


def test_options_are_set_by_keyword_and_unknown_fields_refused():
    ik = Robot.DampedLeastSquaresIk(max_iterations=3, posture_gain=0.0)
    assert ik.options.max_iterations == 3 and ik.options.posture_gain == 0.0
    defaults = Robot.DampedLeastSquaresOptions()
    assert defaults.max_iterations == 100 and defaults.rest.shape == (Robot.dof,)
    options = Robot.DampedLeastSquaresOptions(restarts=hudor.ik.RestartOptions(max_restarts=5))
    assert options.restarts.max_restarts == 5
    assert Robot.GradientDescentIk(tolerance_m=2e-3).options.tolerance_m == 2e-3
    with pytest.raises(TypeError, match="no field 'max_iteration'.*max_iterations"):
        Robot.DampedLeastSquaresIk(max_iteration=3)
    with pytest.raises(ValueError, match="tip_weights: entry 1"):
        options.tip_weights = [1, -1, 1, 1]


def test_bad_targets_and_seeds_raise_value_errors():
    ik = Robot.DampedLeastSquaresIk()
    seed = Robot.mid_limits()
    with pytest.raises(ValueError, match=r"targets: shape \(3, 4\), expected \(4, 3\)"):
        ik.solve(np.zeros((3, 4)), seed)
    bad = np.zeros((4, 3))
    bad[2, 1] = np.inf
    with pytest.raises(ValueError, match=r"targets: entry \(2, 1\) is inf"):
        ik.solve(bad, seed)
    with pytest.raises(ValueError, match="2 seeds for 3 targets"):
        ik.solve(np.zeros((3, 4, 3)), np.zeros((2, Robot.dof)))
    with pytest.raises(hudor.RetargetError, match="margin_m"):
        Robot.TableClearanceIk(hudor.collision.Table.halfspace([0, 0, 1], 0.0), hudor.ik.TableClearanceOptions(margin_m=-1.0))
    with pytest.raises(hudor.CollisionError, match="normal"):
        hudor.collision.Table.halfspace([0, 0, 0], 0.0)


def test_table_clearance_keeps_the_hand_above_the_table():
    targets, seeds, q_true = reachable(1, 7)
    # The table 1 cm below the hand's lowest checked link at the configuration the targets come from.
    lowest = Robot.TableClearanceIk(hudor.collision.Table.halfspace([0, 0, 1], 0.0)).clearance_m(q_true[0])
    ik = Robot.TableClearanceIk(hudor.collision.Table.halfspace([0, 0, 1], lowest - 0.01))
    assert ik.clearance_m(q_true[0]) == pytest.approx(0.01, abs=1e-9)
    result = ik.solve(targets[0], seeds[0])
    assert result.status == "converged" and result.clearance_m >= 0
    assert result.clearance_m == pytest.approx(ik.clearance_m(result.q), abs=1e-12)
