"""hudor.kinematics: the generated models from Python give the C++ results, batched or not; the
Jacobian is the derivative of the positions; names and limits are the URDF's; bad input raises."""
import math
import xml.etree.ElementTree as ET

import numpy as np
import pytest

import hudor
import numpy_reference as ref
from conftest import SOURCE_DIR, cpp_reference

MODELS = ["JacoAllegro", "AllegroHandRight", "KinovaJ2n6s300", "KinovaJ2n6s300Gripper"]


def model(name):
    return getattr(hudor.kinematics, name)


def random_q(robot, count, seed):
    return np.stack([robot.random_configuration(seed + k) for k in range(count)])


@pytest.mark.parametrize("name", MODELS)
def test_tip_positions_and_jacobian_match_cpp(name, tmp_path):
    robot = model(name)
    q = random_q(robot, 7, 11)
    cpp = cpp_reference("fk", tmp_path, name, q=q)
    np.testing.assert_array_equal(robot.tip_positions(q), cpp["tips"])
    np.testing.assert_array_equal(robot.tip_jacobian(q), cpp["jacobian"])
    positions, jacobian = robot.tip_positions_and_jacobian(q)
    np.testing.assert_array_equal(positions, cpp["tips"])
    np.testing.assert_array_equal(jacobian, cpp["jacobian"])


URDFS = [("JacoAllegro", "jaco_allegro.urdf"), ("AllegroHandRight", "allegro_hand_right.urdf"), ("KinovaJ2n6s300", "kinova_j2n6s300.urdf")]


@pytest.mark.parametrize("name,urdf", URDFS)
def test_tips_and_jacobian_agree_with_a_numpy_chain_of_the_urdf(name, urdf):
    robot = model(name)
    chain = ref.UrdfKinematics(SOURCE_DIR / "robots" / urdf, robot.joint_names, robot.tip_names)
    q = random_q(robot, 6, 21)
    np.testing.assert_allclose(robot.tip_positions(q), chain.tip_positions(q), atol=1e-12)
    np.testing.assert_allclose(robot.tip_jacobian(q), chain.tip_jacobian(q), atol=1e-12)


@pytest.mark.parametrize("name", MODELS)
def test_batched_calls_equal_single_calls(name):
    robot = model(name)
    q = random_q(robot, 5, 3)
    tips, jac = robot.tip_positions(q), robot.tip_jacobian(q)
    assert tips.shape == (5, robot.num_tips, 3) and jac.shape == (5, 3 * robot.num_tips, robot.dof)
    for m in range(5):
        np.testing.assert_array_equal(robot.tip_positions(q[m]), tips[m])
        np.testing.assert_array_equal(robot.tip_jacobian(q[m]), jac[m])
    assert robot.tip_positions(q[0]).shape == (robot.num_tips, 3)


@pytest.mark.parametrize("name", MODELS)
def test_jacobian_is_the_derivative_of_the_tip_positions(name):
    robot = model(name)
    q = robot.random_configuration(5)
    h = 1e-6
    numeric = np.empty((3 * robot.num_tips, robot.dof))
    for j in range(robot.dof):
        dq = np.zeros(robot.dof)
        dq[j] = h
        numeric[:, j] = ((robot.tip_positions(q + dq) - robot.tip_positions(q - dq)) / (2 * h)).reshape(-1)
    np.testing.assert_allclose(robot.tip_jacobian(q), numeric, atol=1e-8)


@pytest.mark.parametrize("name", MODELS)
def test_tip_pose_frame_jacobian_and_link_poses_agree_with_the_positions(name):
    robot = model(name)
    q = robot.random_configuration(8)
    tips = robot.tip_positions(q)
    links = robot.link_poses(q)
    assert links.shape == (robot.num_links, 4, 4)
    for t in range(robot.num_tips):
        pose = robot.tip_pose(q, t)
        np.testing.assert_allclose(pose[:3, 3], tips[t], atol=1e-12)
        np.testing.assert_allclose(pose[:3, :3].T @ pose[:3, :3], np.eye(3), atol=1e-12)
        np.testing.assert_allclose(links[robot.link_names.index(robot.tip_names[t])], pose, atol=1e-12)
        np.testing.assert_allclose(robot.tip_frame_jacobian(q, t)[:3], robot.tip_jacobian(q)[3 * t:3 * t + 3], atol=1e-12)


def urdf_joints(path):
    """(name, type, lower, upper, velocity) of the URDF's independent joints, in file order."""
    out = []
    for joint in ET.parse(path).getroot().iter("joint"):
        if joint.get("type") == "fixed" or joint.find("mimic") is not None:
            continue
        limit = joint.find("limit")
        lower = float(limit.get("lower", "-inf")) if joint.get("type") != "continuous" else -math.inf
        upper = float(limit.get("upper", "inf")) if joint.get("type") != "continuous" else math.inf
        out.append((joint.get("name"), joint.get("type"), lower, upper, float(limit.get("velocity", "inf"))))
    return out


@pytest.mark.parametrize("name,urdf", URDFS)
def test_names_and_limits_are_the_urdfs(name, urdf):
    robot = model(name)
    joints = urdf_joints(SOURCE_DIR / "robots" / urdf)
    assert robot.joint_names == tuple(j[0] for j in joints)
    assert robot.joint_types == tuple(j[1] for j in joints)
    np.testing.assert_array_equal(robot.lower_limits, [j[2] for j in joints])
    np.testing.assert_array_equal(robot.upper_limits, [j[3] for j in joints])
    np.testing.assert_array_equal(robot.velocity_limits, [j[4] for j in joints])
    assert robot.dof == len(joints) and len(robot.tip_names) == robot.num_tips
    with pytest.raises(ValueError):
        robot.lower_limits[0] = 0.0  # the model's limits are read-only
    assert robot.within_limits(robot.mid_limits())


def test_out_argument_is_written_in_place():
    robot = hudor.kinematics.JacoAllegro
    q = random_q(robot, 3, 1)
    out = np.empty((3, robot.num_tips, 3))
    result = robot.tip_positions(q, out=out)
    assert result is out
    np.testing.assert_array_equal(out, robot.tip_positions(q))
    jac = np.empty((3, 3 * robot.num_tips, robot.dof))
    assert robot.tip_jacobian(q, out=jac) is jac
    with pytest.raises(ValueError, match="out has shape"):
        robot.tip_positions(q, out=np.empty((2, robot.num_tips, 3)))
    with pytest.raises(ValueError, match="dtype"):
        robot.tip_positions(q, out=np.empty((3, robot.num_tips, 3), dtype=np.float32))


def test_bad_configurations_raise_value_errors_naming_the_argument():
    robot = hudor.kinematics.JacoAllegro
    with pytest.raises(ValueError, match=r"JacoAllegro.tip_positions: q: shape \(21,\), expected \(22,\) or \(M, 22\)"):
        robot.tip_positions(np.zeros(21))
    q = robot.mid_limits()
    q[3] = np.nan
    with pytest.raises(ValueError, match=r"q: entry \(3,\) is nan, expected a finite number"):
        robot.tip_jacobian(q)
    with pytest.raises(ValueError, match="cannot be read as an array"):
        robot.tip_positions("not a configuration")
    with pytest.raises(ValueError, match="tip 4 is outside"):
        robot.tip_pose(q * 0, 4)
    assert isinstance(hudor.Error("x"), ValueError)


def test_integer_and_list_configurations_are_converted():
    robot = hudor.kinematics.KinovaJ2n6s300
    q = [0, 3, 3, 0, 0, 0]
    np.testing.assert_array_equal(robot.tip_positions(q), robot.tip_positions(np.array(q, dtype=float)))


def test_a_users_generated_model_is_bound_with_one_macro():
    try:
        import hudor_test_user_robot as user
    except ImportError:
        pytest.skip("HUDOR_SKIPPED: the user-robot module is not built (no hudor-codegen)")
    arm = user.PlanarArm
    assert arm.dof == 2 and arm.joint_names == ("shoulder", "elbow") and arm.tip_names == ("tool",)
    q = np.array([[0.3, -0.7], [1.1, 0.4], [-2.0, 1.5]])
    c1, s1 = np.cos(q[:, 0]), np.sin(q[:, 0])
    c12, s12 = np.cos(q.sum(1)), np.sin(q.sum(1))
    expected = np.stack([0.5 * c1 + 0.4 * c12, 0.5 * s1 + 0.4 * s12, 0 * c1], axis=1)[:, None, :]
    np.testing.assert_allclose(arm.tip_positions(q), expected, atol=1e-14)
    jac = arm.tip_jacobian(q[0])
    np.testing.assert_allclose(jac[:2], [[-0.5 * s1[0] - 0.4 * s12[0], -0.4 * s12[0]], [0.5 * c1[0] + 0.4 * c12[0], 0.4 * c12[0]]],
                               atol=1e-14)
    result = arm.DampedLeastSquaresIk().solve(arm.tip_positions(q[1]), np.zeros(2))
    assert result.status == "converged" and result.residual_m <= 1e-4
    assert not hasattr(arm, "retarget_demonstration")  # one tip that follows no human finger


def test_a_model_bound_already_is_not_bound_twice():
    try:
        import hudor_test_user_robot as one
        import hudor_test_user_robots as two
    except ImportError:
        pytest.skip("HUDOR_SKIPPED: the user-robot modules are not built (no hudor-codegen)")
    assert two.PlanarArm is one.PlanarArm
    assert two.Jaco is hudor.kinematics.KinovaJ2n6s300
