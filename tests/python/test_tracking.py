"""hudor.tracking from Python: .npy tracks in both CoTracker layouts, masks from an HSV range and
from a PNG, query points, and the rigid tracker over numpy frames against the ground truth of a
synthetic object, the C++ tracker, and hudor-track on a real video."""
import struct
import zlib

import numpy as np
import pytest

import hudor
from conftest import SHARED_DIR, app, cpp_reference, run

tr = hudor.tracking
ORANGE_HSV = "5,150,80:22,255,255"


def orange_square_frames(frames=8, size=40, step=(2, 1), seed=0):
    """A textured orange square moving step px per frame over a grey background (BGR uint8), and its
    top-left corner per frame."""
    rng = np.random.default_rng(seed)
    texture = rng.uniform(120, 255, (size // 4, size // 4)).repeat(4, 0).repeat(4, 1)
    texture = (texture + np.roll(texture, 2, 0) + np.roll(texture, 2, 1)) / 3  # smooth corners for Lucas-Kanade
    patch = np.stack([0.1 * texture, 0.5 * texture, texture], axis=2)  # B, G, R: hue about 13 (OpenCV)
    out, corners = [], []
    for t in range(frames):
        frame = np.full((120, 160, 3), 40, np.uint8) + rng.integers(0, 3, (120, 160, 3), dtype=np.uint8)
        x, y = 30 + step[0] * t, 30 + step[1] * t
        frame[y:y + size, x:x + size] = patch.astype(np.uint8)
        out.append(frame)
        corners.append((x, y))
    return np.array(out), np.array(corners, float)


def png_gray(path, image):
    """A minimal 8-bit greyscale PNG writer (no imaging library needed)."""
    h, w = image.shape
    raw = b"".join(b"\x00" + image[r].tobytes() for r in range(h))

    def chunk(kind, data):
        return struct.pack(">I", len(data)) + kind + data + struct.pack(">I", zlib.crc32(kind + data) & 0xFFFFFFFF)

    path.write_bytes(b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", struct.pack(">IIBBBBB", w, h, 8, 0, 0, 0, 0)) +
                     chunk(b"IDAT", zlib.compress(raw)) + chunk(b"IEND", b""))


def test_tracks_round_trip_in_both_cotracker_layouts(tmp_path):
    rng = np.random.default_rng(1)
    positions = rng.uniform(0, 500, (6, 9, 2)).astype(np.float32)
    visible = rng.uniform(size=(6, 9)) > 0.3
    np.save(tmp_path / "batch.npy", positions[None])  # CoTracker's (1, T, N, 2)
    np.save(tmp_path / "batch.vis.npy", visible[None].astype(np.uint8))
    p, v = tr.read_tracks(tmp_path / "batch.npy")
    np.testing.assert_array_equal(p, positions)
    np.testing.assert_array_equal(v, visible)
    assert p.dtype == np.float32 and v.dtype == np.bool_ and not p.flags.owndata  # a view of the C++ tracks
    tr.write_tracks(tmp_path / "out.npy", positions.astype(np.float64), visible, dtype="float64")
    np.testing.assert_array_equal(np.load(tmp_path / "out.npy"), positions)
    np.testing.assert_array_equal(np.load(tr.visibility_path(tmp_path / "out.npy")), visible)
    p64, _ = tr.read_tracks(tmp_path / "out.npy", dtype="float64")
    assert p64.dtype == np.float64
    np.save(tmp_path / "alone.npy", positions)
    assert tr.read_tracks(tmp_path / "alone.npy")[1].all()  # no visibility file: every point visible


def test_bad_track_files_raise_tracking_errors_naming_the_file(tmp_path):
    np.save(tmp_path / "bad.npy", np.zeros((4, 3, 3), np.float32))
    with pytest.raises(hudor.TrackingError, match=r"bad.npy: field 'shape': \(4, 3, 3\) has 3 coordinates per point"):
        tr.read_tracks(tmp_path / "bad.npy")
    np.save(tmp_path / "int.npy", np.zeros((4, 3, 2), np.int32))
    with pytest.raises(hudor.TrackingError, match="dtype"):
        tr.read_tracks(tmp_path / "int.npy")
    with pytest.raises(hudor.Error):
        tr.read_tracks(tmp_path / "missing.npy")
    with pytest.raises(ValueError, match=r"positions: entry \(0, 0, 0\) is nan"):
        tr.write_tracks(tmp_path / "nan.npy", np.full((2, 2, 2), np.nan))


def test_masks_from_hsv_and_png_and_their_query_points(tmp_path):
    frames, corners = orange_square_frames(1)
    mask = tr.mask_from_hsv(frames[0], ORANGE_HSV)
    expected = np.zeros((120, 160), np.uint8)
    expected[30:70, 30:70] = 255
    np.testing.assert_array_equal(mask, expected)
    np.testing.assert_array_equal(tr.mask_from_hsv(frames[0], [[5, 150, 80], [22, 255, 255]]), expected)
    png_gray(tmp_path / "mask.png", expected)
    np.testing.assert_array_equal(tr.read_mask_png(tmp_path / "mask.png"), expected)
    grid = tr.grid_query_points(mask, 20)
    assert grid.shape[1] == 2 and len(grid) > 0
    assert np.all((grid >= 29.5) & (grid <= 70.5))
    sampled = tr.sampled_query_points(mask, 12)
    assert sampled.shape == (12, 2) and np.all(mask[sampled[:, 1].astype(int), sampled[:, 0].astype(int)] == 255)
    with pytest.raises(hudor.TrackingError, match="no pixel of the frame lies in H"):
        tr.mask_from_hsv(np.zeros((10, 10, 3), np.uint8), ORANGE_HSV)
    with pytest.raises(hudor.TrackingError, match="H = 190 is outside"):
        tr.mask_from_hsv(frames[0], "0,0,0:190,255,255")
    with pytest.raises(hudor.TrackingError, match="does not exist"):
        tr.read_mask_png(tmp_path / "none.png")


def test_the_rigid_tracker_follows_the_object_and_matches_cpp(tmp_path):
    frames, corners = orange_square_frames(8)
    mask = tr.mask_from_hsv(frames[0], ORANGE_HSV)
    queries = tr.sampled_query_points(mask, 60)
    queries = queries[(queries[:, 0] > 36) & (queries[:, 0] < 64) & (queries[:, 1] > 36) & (queries[:, 1] < 64)]
    assert len(queries) >= 12  # the tracker trusts its motion from 8 points
    positions, visible = tr.track_frames(frames, queries)
    truth = queries[None] + (corners - corners[0])[:, None, :]
    assert visible.all()
    np.testing.assert_allclose(positions, truth, atol=0.2)
    cpp = cpp_reference("track", tmp_path, frames=frames, queries=queries)
    np.testing.assert_array_equal(positions, cpp["positions"])
    np.testing.assert_array_equal(visible, cpp["visible"])
    tracker = tr.RigidObjectTracker(min_points=4)
    tracker.initialize(frames[0], queries)
    for frame in frames[1:]:
        tracker.update(frame)
    assert tracker.status == "tracking" and tracker.options.min_points == 4
    np.testing.assert_allclose(tracker.positions, truth[-1], atol=0.2)


def test_bad_frames_are_refused():
    tracker = tr.RigidObjectTracker()
    with pytest.raises(ValueError, match=r"shape \(10, 10\), expected \(H, W, 3\)"):
        tracker.initialize(np.zeros((10, 10), np.uint8), np.zeros((1, 2), np.float32))
    with pytest.raises(ValueError, match="call initialize first"):
        tracker.update(np.zeros((10, 10, 3), np.uint8))
    with pytest.raises(TypeError, match="no field 'window'"):
        tr.RigidObjectTracker(window=3)
    with pytest.raises(hudor.TrackingError, match="window_frames"):
        tr.RigidObjectTracker(window_frames=0)


def test_a_real_video_tracks_as_hudor_track_does(tmp_path):
    video = SHARED_DIR / "data" / "real" / "card_sliding_robot.mp4"
    if not video.exists():
        pytest.skip("HUDOR_SKIPPED: ../shared/data/real is absent")
    hsv = "0,120,100:12,255,255"  # docs/real_videos_tracking.md
    run(app("hudor-track"), "--video", video, "--hsv", hsv, "--rate", "5", "--grid", "40", "--out", tmp_path / "app.npy")
    frames, times = tr.read_video(video, 5.0)
    assert frames.ndim == 4 and frames.shape[3] == 3 and len(times) == len(frames)
    queries = tr.grid_query_points(tr.mask_from_hsv(frames[0], hsv), 40)
    positions, visible = tr.track_frames(frames, queries)
    expected_positions, expected_visible = tr.read_tracks(tmp_path / "app.npy")
    np.testing.assert_array_equal(positions, expected_positions)
    np.testing.assert_array_equal(visible, expected_visible)
