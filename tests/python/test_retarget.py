"""hudor.retarget and a model's retargeting from Python: a demonstration written and loaded, the
calibration chain a_r = H_RW^-1 H_OW a_o, the 5 Hz alignment, and the retargeted joint trajectory
against hudor-retarget's on the same folder (the same numbers, the same CSV)."""
import csv

import numpy as np
import pytest

import hudor
from conftest import app, run

rt = hudor.retarget
Robot = hudor.kinematics.JacoAllegro


def pose(rz, ry, t):
    cz, sz, cy, sy = np.cos(rz), np.sin(rz), np.cos(ry), np.sin(ry)
    H = np.eye(4)
    H[:3, :3] = np.array([[cz, -sz, 0], [sz, cz, 0], [0, 0, 1]]) @ np.array([[cy, 0, sy], [0, 1, 0], [-sy, 0, cy]])
    H[:3, 3] = t
    return H


def make_demonstration(directory, seconds=3.0):
    """A demonstration whose fingertips are the JACO + Allegro's own tips along a smooth joint path
    (reachable), seen by a headset through a known calibration; 60 Hz fingertips, a 30 Hz camera."""
    calibration = rt.Calibration()
    calibration.H_RW = pose(0.3, 0.0, [0.4, -0.2, 0.0])
    calibration.H_OW = pose(-1.2, 0.4, [0.1, 0.5, 0.3])
    H_WO = np.linalg.inv(calibration.H_OW)
    times = 100.0 + np.arange(int(60 * seconds)) / 60.0
    mid = Robot.mid_limits()
    wave = np.sin(np.outer(times - times[0], np.linspace(0.3, 0.9, Robot.dof)))
    q = np.clip(mid + 0.1 * wave, Robot.lower_limits, Robot.upper_limits)
    tips_robot = Robot.tip_positions(q)  # (K, 4, 3): index, middle, ring, thumb
    homogeneous = np.concatenate([tips_robot, np.ones(tips_robot.shape[:2] + (1,))], axis=2)
    tips_headset = (homogeneous @ (H_WO @ calibration.H_RW).T)[..., :3]
    demo = rt.Demonstration()
    demo.task = "paper_sliding"
    demo.fingertips.time_s = times
    demo.fingertips.positions_m = tips_headset
    demo.pinch.start_s, demo.pinch.end_s = times[12], times[-12]
    demo.frames.time_s = 100.004 + np.arange(int(30 * seconds) - 1) / 30.0
    demo.intrinsics.width_px, demo.intrinsics.height_px = 640, 480
    demo.intrinsics.fx_px = demo.intrinsics.fy_px = 600.0
    demo.intrinsics.cx_px, demo.intrinsics.cy_px = 320.0, 240.0
    demo.calibration = calibration
    rt.write_demonstration(directory, demo)
    (directory / "video.mp4").write_bytes(b"")  # retargeting reads no pixel; the file must exist
    return demo, tips_robot


def read_trajectory_csv(path):
    with open(path, newline="") as f:
        rows = list(csv.DictReader(f))
    q = np.array([[float(r[name]) for name in Robot.joint_names] for r in rows])
    return rows, q


def test_demonstration_files_round_trip(tmp_path):
    demo, _ = make_demonstration(tmp_path / "demo")
    loaded = rt.load_demonstration(tmp_path / "demo")
    assert loaded.task == "paper_sliding" and len(loaded.fingertips) == len(demo.fingertips)
    np.testing.assert_allclose(loaded.fingertips.positions_m, demo.fingertips.positions_m, atol=1e-15)
    np.testing.assert_allclose(loaded.calibration.H_RW, demo.calibration.H_RW, atol=1e-12)
    assert loaded.frames.source == rt.FrameSource.video and str(loaded.frames.path) == "video.mp4"
    rt.save_calibration(tmp_path / "c.json", loaded.calibration)
    np.testing.assert_allclose(rt.load_calibration(tmp_path / "c.json").H_OW, demo.calibration.H_OW, atol=1e-12)


def test_the_calibration_chain_maps_the_headset_to_the_robot_base(tmp_path):
    demo, tips_robot = make_demonstration(tmp_path / "demo")
    c = demo.calibration
    H_OR = np.linalg.inv(c.H_RW) @ c.H_OW
    np.testing.assert_allclose(c.headset_to_robot(), H_OR, atol=1e-14)
    robot = rt.fingertips_in_robot_frame(demo.fingertips, c)
    np.testing.assert_allclose(robot.positions_m, tips_robot, atol=1e-12)
    src = np.random.default_rng(0).uniform(-1, 1, (10, 3))
    H, rms, worst = rt.fit_rigid_transform(src, src @ H_OR[:3, :3].T + H_OR[:3, 3])
    np.testing.assert_allclose(H, H_OR, atol=1e-12)
    assert rms < 1e-12 and worst < 1e-12


def test_alignment_takes_one_camera_frame_per_step_at_5_hz(tmp_path):
    demo, _ = make_demonstration(tmp_path / "demo")
    aligned = rt.align_demonstration(demo)
    t = aligned.time_s
    assert len(aligned) == len(t) > 10
    assert aligned.start_s == demo.pinch.start_s and t[0] >= aligned.start_s and t[-1] <= aligned.end_s
    np.testing.assert_allclose(np.diff(t), 0.2, atol=1 / 30 + 1e-9)
    np.testing.assert_array_equal(demo.frames.time_s[aligned.frame_index], t)
    k = demo.fingertips
    expected = np.stack([np.interp(t, k.time_s, k.positions_m[:, f, a]) for f in range(4) for a in range(3)], axis=1).reshape(-1, 4, 3)
    np.testing.assert_allclose(aligned.fingertips_m, expected, atol=1e-12)
    at_10hz = rt.align_demonstration(demo, rt.AlignmentOptions(rate_hz=10.0, interpolation=rt.Interpolation.nearest))
    assert len(at_10hz) > len(aligned)
    with pytest.raises(hudor.RetargetError, match="rate_hz"):
        rt.align_demonstration(demo, rt.AlignmentOptions(rate_hz=-1.0))


@pytest.mark.parametrize("solver", ["dls", "gd"])
def test_retargeting_gives_hudor_retargets_trajectory(solver, tmp_path):
    make_demonstration(tmp_path / "demo")
    out = tmp_path / "app.csv"
    run(app("hudor-retarget"), "--demo", tmp_path / "demo", "--calibration", tmp_path / "demo" / "calibration.json", "--out", out,
        "--solver", solver, check=False)
    rows, q_app = read_trajectory_csv(out)
    demo = rt.load_demonstration(tmp_path / "demo")
    ik = Robot.DampedLeastSquaresIk() if solver == "dls" else Robot.GradientDescentIk()
    result = Robot.retarget_demonstration(demo, rt.load_calibration(tmp_path / "demo" / "calibration.json"), ik)
    np.testing.assert_array_equal(result.q, q_app)
    assert result.ik_status == [r["ik_status"] for r in rows]
    np.testing.assert_array_equal(result.residual_m, [float(r["residual_max_m"]) for r in rows])
    np.testing.assert_array_equal(result.frame_index, [int(r["frame"]) for r in rows])
    result.write_csv(tmp_path / "python.csv")
    assert (tmp_path / "python.csv").read_text() == out.read_text()


def test_a_reachable_demonstration_is_reached(tmp_path):
    demo, _ = make_demonstration(tmp_path / "demo")
    result = Robot.retarget_demonstration(demo)  # the demonstration's own calibration, the default DLS
    assert result.ik_status.count("converged") == len(result)
    assert np.max(result.tip_residual_m) <= 1e-4
    assert len(result.aligned) == len(result)
    aligned_robot = rt.fingertips_in_robot_frame(demo.fingertips, demo.calibration)
    tips = np.stack([np.interp(result.time_s, aligned_robot.time_s, aligned_robot.positions_m[:, f, a]) for f in range(4) for a in range(3)],
                    axis=1).reshape(-1, 4, 3)
    np.testing.assert_allclose(Robot.tip_positions(result.q), tips, atol=1e-4)
    assert result.velocity_ok.dtype == np.bool_ and result.limiting_joint[0] is None


def test_a_trajectory_is_retargeted_warm_started(tmp_path):
    q = Robot.mid_limits() + 0.05 * np.sin(np.outer(np.arange(6), np.ones(Robot.dof)))
    targets = Robot.tip_positions(q)
    result = Robot.retarget_trajectory(Robot.DampedLeastSquaresIk(), 0.2 * np.arange(6), targets, q[0])
    assert result.ik_status == ["converged"] * 6 and result.aligned is None and result.frame_index is None
    np.testing.assert_allclose(Robot.tip_positions(result.q), targets, atol=1e-4)
    np.testing.assert_array_equal(Robot.robot_tips_from_human(targets[0]), targets[0])
    with pytest.raises(ValueError, match="without a demonstration"):
        result.write_csv(tmp_path / "x.csv")
    with pytest.raises(hudor.RetargetError, match="time_s\\[1\\]"):
        Robot.retarget_trajectory(None, np.array([0.0, 0.0]), targets[:2], q[0])
    with pytest.raises(TypeError, match="solver must be one of this model's IK solvers"):
        Robot.retarget_trajectory(hudor.kinematics.KinovaJ2n6s300.DampedLeastSquaresIk(), 0.2 * np.arange(6), targets, q[0])


def test_bad_demonstration_files_name_the_file_and_the_field(tmp_path):
    make_demonstration(tmp_path / "demo")
    manifest = tmp_path / "demo" / "demonstration.json"
    manifest.write_text(manifest.read_text().replace('"version": 1', '"version": 7'))
    with pytest.raises(hudor.RetargetError, match="demonstration.json.*field 'version': unsupported version 7"):
        rt.load_demonstration(tmp_path / "demo")
    with pytest.raises(hudor.RetargetError, match="not a demonstration folder"):
        rt.load_demonstration(tmp_path / "nowhere")
    c = rt.Calibration()
    with pytest.raises(ValueError, match="not a rotation"):
        c.H_RW = np.diag([1.0, 2.0, 1.0, 1.0])
