"""hudor.reward from Python against the C++ results (the library and the hudor-reward app) and
against independent numpy implementations of the paper's formulas (numpy_reference.py): the object
motion (centroid translation, mean cross-product rotation term), r_t = -scale |W (T_R^t - T_H^t)|
dense or on the last k frames, Sinkhorn (and POT's ot.sinkhorn where POT is installed), Point-OT
and Image-OT."""
import json

import numpy as np
import pytest

import hudor
import numpy_reference as ref
from conftest import app, cpp_reference, run

rw = hudor.reward


def moving_tracks(frames, points, seed, angle_per_frame=0.02, shift=(1.5, -0.8), hidden=0.0):
    rng = np.random.default_rng(seed)
    base = rng.uniform(100, 300, (points, 2))
    centre = base.mean(0)
    out = []
    for t in range(frames):
        c, s = np.cos(angle_per_frame * t), np.sin(angle_per_frame * t)
        R = np.array([[c, -s], [s, c]])
        out.append((base - centre) @ R.T + centre + np.array(shift) * t + rng.normal(0, 0.2, (points, 2)))
    visible = rng.uniform(size=(frames, points)) >= hidden
    visible[0] = True
    return np.array(out, np.float32), visible


# --- the tests ---

def test_object_motion_matches_the_papers_formula_and_cpp(tmp_path):
    positions, visible = moving_tracks(12, 40, 1, hidden=0.3)
    np.testing.assert_allclose(rw.object_motion(positions, visible), ref.object_motion(positions, visible), rtol=1e-5, atol=1e-3)
    only_visible = rw.MotionOptions(points=rw.PointSelection(use_occluded_estimates=False))
    np.testing.assert_allclose(rw.object_motion(positions, visible, only_visible), ref.object_motion(positions, visible, False),
                               rtol=1e-5, atol=1e-3)
    normalised = rw.MotionOptions(normalisation=rw.ImageNormalisation())
    np.testing.assert_allclose(rw.object_motion(positions.astype(np.float64), visible, normalised),
                               ref.object_motion(positions, visible, normalise=(640, 480, 2 * np.pi)), atol=1e-12)
    for flag, options in [(1, None), (0, only_visible)]:
        cpp = cpp_reference("motion", tmp_path / str(flag), positions=positions, visible=visible, options=np.array([flag, 3.0]))
        np.testing.assert_array_equal(rw.object_motion(positions, visible, options), cpp["motion"])


def test_a_point_tracks_object_is_read_in_place():
    positions, visible = moving_tracks(5, 10, 2)
    tracks = hudor.tracking.PointTracks(positions, visible)
    view = tracks.positions
    assert not view.flags.owndata and view.base is not None
    np.testing.assert_array_equal(view, positions)
    np.testing.assert_array_equal(rw.object_motion(tracks), rw.object_motion(positions, visible))
    view[3] += 10.0  # the view is the C++ buffer
    np.testing.assert_allclose(rw.object_motion(tracks)[3, :2], rw.object_motion(positions, visible)[3, :2] + 10, atol=1e-4)


def test_dense_and_last_k_rewards_match_the_papers_formula():
    human = ref.object_motion(*moving_tracks(15, 30, 3))
    robot = ref.object_motion(*moving_tracks(12, 30, 4, angle_per_frame=0.01, shift=(1.0, 0.2)))
    assert rw.object_rewards(human, robot).dtype == np.float64
    np.testing.assert_allclose(rw.object_rewards(human, robot), ref.object_rewards(human, robot), rtol=1e-12)
    np.testing.assert_allclose(rw.object_rewards(human, robot, rotation=True, last_frames=5, scale=2.5),
                               ref.object_rewards(human, robot, rotation=True, last=5, scale=2.5), rtol=1e-12)
    options = rw.RewardOptions(alignment=rw.Alignment.resample, axis_weights=[0, 1, 2], rotation=True)
    np.testing.assert_allclose(rw.object_rewards(human, robot, options), ref.object_rewards(human, robot, True, weights=(0, 1, 2), resample=True),
                               rtol=1e-12)
    dense = rw.object_rewards(human, robot)
    assert dense.shape == (12,) and np.all(dense <= 0)


def test_rewards_from_tracks_match_the_hudor_reward_app(tmp_path):
    h_pos, h_vis = moving_tracks(14, 25, 5)
    r_pos, r_vis = moving_tracks(14, 25, 6, shift=(0.5, 0.5))
    hudor.tracking.write_tracks(tmp_path / "human.npy", h_pos, h_vis)
    hudor.tracking.write_tracks(tmp_path / "robot.npy", r_pos, r_vis)
    out = run(app("hudor-reward"), "--human", tmp_path / "human.npy", "--robot", tmp_path / "robot.npy", "--rotation", "--last", "6", "--json")
    expected = json.loads(out.stdout)
    # The app reads the tracks as float64 and scores them so.
    motion = [rw.object_motion(*hudor.tracking.read_tracks(tmp_path / f"{w}.npy", dtype="float64")) for w in ("human", "robot")]
    rewards = rw.object_rewards(motion[0], motion[1], rotation=True, last_frames=6)
    np.testing.assert_array_equal(rewards, expected["rewards"])
    assert rewards.sum() == pytest.approx(expected["total"], rel=1e-12)
    in_float32 = rw.object_rewards(motion[0].astype(np.float32), motion[1].astype(np.float32), rotation=True, last_frames=6)
    assert in_float32.dtype == np.float32
    np.testing.assert_allclose(in_float32, rewards, rtol=1e-5)


def test_rewards_match_cpp(tmp_path):
    human = ref.object_motion(*moving_tracks(10, 20, 7))
    robot = ref.object_motion(*moving_tracks(10, 20, 8, shift=(2, 0)))
    cpp = cpp_reference("rewards", tmp_path, human=human, robot=robot, options=np.array([1.0, 4.0]))
    np.testing.assert_array_equal(rw.object_rewards(human, robot, rotation=True, last_frames=4), cpp["rewards"])


def test_axis_importance_and_the_episode_scale():
    human = np.stack([np.linspace(0, 1, 20), np.linspace(0, 5, 20), np.linspace(0, 0.1, 20)], axis=1)
    np.testing.assert_array_equal(rw.axis_importance_weights(human, True), [1, 2, 0])  # ranked by spread
    scaler = rw.EpisodeRewardScaler()
    assert not scaler.calibrated
    np.testing.assert_array_equal(scaler.apply(np.zeros(4)), np.zeros(4))
    scaled = scaler.apply(np.array([-1.0, -3.0]))
    assert scaler.calibrated and scaled.sum() == pytest.approx(-10.0) and scaler.scale == pytest.approx(2.5)
    np.testing.assert_allclose(scaler.apply(np.array([-2.0])), [-5.0])


@pytest.mark.filterwarnings("ignore:Sinkhorn did not converge")  # POT's, after the same 100 iterations as hudor's
def test_sinkhorn_matches_numpy_pot_and_cpp(tmp_path):
    rng = np.random.default_rng(9)
    a = rng.uniform(0.5, 1.5, 7)
    a /= a.sum()
    b = rng.uniform(0.5, 1.5, 5)
    b /= b.sum()
    cost = rng.uniform(0, 1, (7, 5))
    plan, result = rw.sinkhorn(a, b, cost)
    np.testing.assert_allclose(plan, ref.sinkhorn(a, b, cost), rtol=1e-9, atol=1e-14)
    np.testing.assert_allclose(plan.sum(1), a, atol=1e-12)
    assert result.iterations >= 1
    cpp = cpp_reference("sinkhorn", tmp_path, a=a, b=b, cost=cost)
    np.testing.assert_array_equal(plan, cpp["plan"])
    ot = pytest.importorskip("ot")
    np.testing.assert_allclose(plan, ot.sinkhorn(a, b, cost, 0.01, numItermax=100, stopThr=1e-9), atol=1e-8)
    # Costs far above epsilon: no underflow, no NaN (the log-domain path), still a transport plan.
    far, _ = rw.sinkhorn(a, b, 50 * cost, epsilon=0.01)
    assert np.isfinite(far).all()
    np.testing.assert_allclose(far.sum(1), a, atol=1e-9)


def test_point_ot_matches_numpy_and_cpp(tmp_path):
    h_pos, h_vis = moving_tracks(6, 30, 10, hidden=0.2)
    r_pos, r_vis = moving_tracks(6, 30, 11, shift=(3, 1), hidden=0.2)
    rewards = rw.point_ot_rewards(h_pos, r_pos, h_vis, r_vis)
    np.testing.assert_allclose(rewards, ref.point_ot_rewards(h_pos, r_pos), rtol=1e-4)
    cpp = cpp_reference("point_ot", tmp_path, human_positions=h_pos, human_visible=h_vis, robot_positions=r_pos, robot_visible=r_vis)
    np.testing.assert_array_equal(rewards, cpp["rewards"])


def test_image_ot_and_features_match_numpy_and_cpp(tmp_path):
    rng = np.random.default_rng(12)
    frames = rng.uniform(0, 255, (4, 48, 40, 3)).astype(np.float32)
    features = rw.hog_features(frames)
    assert features.shape == (4, 1764)
    cpp = cpp_reference("hog", tmp_path / "hog", frames=frames)
    np.testing.assert_array_equal(features, cpp["features"])
    robot = rng.uniform(0.1, 1, (6, 8))
    human = rng.uniform(0.1, 1, (5, 8))
    rewards = rw.image_ot_rewards(robot, human)
    np.testing.assert_allclose(rw.cost_matrix(robot, human), ref.cosine_cost(robot, human), atol=1e-14)
    np.testing.assert_allclose(rewards, ref.image_ot_rewards(robot, human), rtol=1e-9)
    cpp = cpp_reference("image_ot", tmp_path / "image_ot", robot=robot, human=human)
    np.testing.assert_array_equal(rewards, cpp["rewards"])
    gray = rw.gray_features(frames, width=4, height=4)
    np.testing.assert_allclose(np.linalg.norm(gray, axis=1), 1, atol=1e-6)


def test_bad_reward_inputs_raise_with_the_cpp_message():
    positions, visible = moving_tracks(5, 4, 13)
    visible[2] = False
    with pytest.raises(hudor.RewardError, match="frame 2 has 0 points visible"):
        rw.object_motion(positions, visible, rw.MotionOptions(points=rw.PointSelection(use_occluded_estimates=False)))
    held = rw.object_motion(positions, visible, rw.MotionOptions(points=rw.PointSelection(use_occluded_estimates=False)), hold_unknown=True)
    np.testing.assert_array_equal(held[2], held[1])
    assert rw.unknown_frames(positions, visible, rw.MotionOptions(points=rw.PointSelection(use_occluded_estimates=False))) == [(2, 0)]
    with pytest.raises(hudor.RewardError, match="last_frames"):
        rw.object_rewards(np.zeros((3, 3)), np.zeros((3, 3)), last_frames=-1)
    with pytest.raises(hudor.RewardError, match="sums to"):
        rw.sinkhorn([0.5, 0.6], [1.0], np.zeros((2, 1)))
    with pytest.raises(ValueError, match=r"human_motion: shape \(3, 2\), expected \(T, 3\)"):
        rw.object_rewards(np.zeros((3, 2)), np.zeros((3, 3)))
    bad = positions.copy()
    bad[1, 1, 0] = np.nan
    with pytest.raises(ValueError, match=r"positions: entry \(1, 1, 0\) is nan"):
        rw.object_motion(bad)
    with pytest.raises(hudor.RewardError, match="norm 0"):
        rw.cost_matrix(np.zeros((2, 3)), np.ones((2, 3)))
