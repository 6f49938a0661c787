# Copyright (c) 2026 The vo authors. BSD-3-Clause.
"""Bad input raises a Python exception carrying the library's message; never a crash."""
import numpy as np
import pytest

import vo
from conftest import BEST, copy_kitti


@pytest.fixture(scope="module")
def camera():
    return vo.StereoCamera(fx=700.0, fy=700.0, cx=320.0, cy=240.0, baseline=0.5, width=640,
                           height=480)


@pytest.fixture
def pipe(camera):
    return vo.Pipeline.from_config(BEST, camera)


def gray(h=480, w=640, value=0):
    rng = np.random.default_rng(value)
    return rng.integers(0, 255, size=(h, w), dtype=np.uint8)


@pytest.mark.parametrize("bad, message", [
    (np.zeros((480, 640), np.float32), "dtype float32, expected uint8"),
    (np.zeros((480, 640), np.uint16), "dtype uint16, expected uint8"),
    (np.zeros((480, 640), bool), "expected uint8"),
    (np.zeros((480, 640, 3), np.uint8), "cv2.cvtColor"),
    (np.zeros((480 * 640,), np.uint8), "expected (height, width)"),
    (np.zeros((480, 1280), np.uint8)[:, ::2], "not C-contiguous"),
    (np.zeros((640, 480), np.uint8).T, "not C-contiguous"),
    (np.zeros((0, 640), np.uint8), "empty image"),
    ([[0, 1], [2, 3]], "expected a numpy array"),
])
def test_bad_image_raises_value_error(pipe, bad, message):
    with pytest.raises(ValueError, match=None) as e:
        pipe.process(bad, gray())
    assert message in str(e.value)
    assert str(e.value).startswith("left: ")
    assert isinstance(e.value, vo.InvalidArgumentError)


def test_image_of_another_size_than_the_camera(pipe):
    with pytest.raises(ValueError, match="does not match the calibration 640x480"):
        pipe.process(gray(240, 320), gray(240, 320))
    with pytest.raises(ValueError):
        pipe.process(gray(), gray(240, 320))
    # The pipeline is still usable afterwards.
    assert pipe.process(gray(), gray()).frame_index == 0


def test_bad_camera_names_the_field():
    with pytest.raises(ValueError, match="baseline"):
        vo.StereoCamera(fx=700.0, fy=700.0, cx=320.0, cy=240.0, baseline=-0.5, width=640, height=480)
    with pytest.raises(ValueError, match="cx"):
        vo.StereoCamera(fx=700.0, fy=700.0, cx=900.0, cy=240.0, baseline=0.5, width=640, height=480)
    with pytest.raises(TypeError):
        vo.StereoCamera(700.0, 700.0, 320.0, 240.0, 0.5, 640, 480)  # keyword-only


def test_bad_config(camera, tmp_path):
    with pytest.raises(ValueError, match="unknown key 'detectr'"):
        vo.Pipeline.from_yaml("detectr: {name: forstner}", camera)
    with pytest.raises(LookupError, match="unknown detector 'nope'"):
        vo.Pipeline.from_yaml("detector: {name: nope}", camera)
    with pytest.raises(ValueError, match="min_inliers"):
        vo.Pipeline.from_yaml("pipeline: {min_inliers: 0}", camera)
    with pytest.raises(FileNotFoundError, match="none.yaml"):
        vo.Pipeline.from_config(tmp_path / "none.yaml", camera)
    (tmp_path / "broken.yaml").write_text("detector: [unclosed\n")
    with pytest.raises(vo.Error, match="broken.yaml"):
        vo.Pipeline.from_config(tmp_path / "broken.yaml", camera)
    with pytest.raises(vo.Error, match="camera"):
        vo.Pipeline.from_config(BEST)  # no camera given, none in the config
    with pytest.raises(TypeError):
        vo.Pipeline()  # only the factories build one


def test_bad_datasets(tmp_path, kitti06):
    with pytest.raises(FileNotFoundError, match="nope"):
        vo.KittiSequence(tmp_path / "nope")
    with pytest.raises(ValueError, match="step"):
        vo.KittiSequence(kitti06, step=0)
    seq = vo.KittiSequence(kitti06, last=2)
    with pytest.raises(IndexError):
        seq[3]
    assert seq[-1].index == 2
    with pytest.raises(FileNotFoundError):
        vo.EurocSequence(tmp_path)
    with pytest.raises(FileNotFoundError, match="calib"):
        vo.StereoCamera.from_kitti_calib(tmp_path / "calib.txt")


def test_unreadable_image_raises_naming_the_file(tmp_path, kitti06):
    d = copy_kitti(kitti06, tmp_path / "k", range(3))
    (d / "image_0" / "000001.png").unlink()
    (d / "image_0" / "000001.png").write_bytes(b"")
    seq = vo.KittiSequence(d)
    with pytest.raises(vo.Error, match="000001.png"):
        seq[1]
    assert seq[2].left.shape == (370, 1226)


def test_run_stop_on_bad_frame_is_passed_on(tmp_path, kitti06):
    d = copy_kitti(kitti06, tmp_path / "k", range(4))
    (d / "image_0" / "000002.png").unlink()  # a symbolic link into the shared data
    (d / "image_0" / "000002.png").write_bytes(b"")
    skipped = vo.run(BEST, kitti=d)
    assert skipped["frames"] == 4 and skipped["unusable"] == 1 and not skipped["stopped"]
    stopped = vo.run(BEST, kitti=d, stop_on_bad_frame=True)
    assert stopped["stopped"] and stopped["frames"] == 2
    assert "000002.png" in stopped["stop_reason"]


def test_run_bad_options(tmp_path, kitti06):
    with pytest.raises(ValueError, match="only one of"):
        vo.run(BEST, kitti=kitti06, simulate="drive")
    with pytest.raises(ValueError, match="step"):
        vo.run(BEST, kitti=kitti06, step=0)
    with pytest.raises(FileNotFoundError, match="nope"):
        vo.run(BEST, kitti=tmp_path / "nope")
    with pytest.raises(vo.Error, match="no_such_world"):
        vo.run(BEST, simulate="no_such_world", out=tmp_path / "x")


def test_evaluate_bad_input(tmp_path):
    poses = np.tile(np.eye(4), (5, 1, 1))
    with pytest.raises(ValueError, match="5 poses but est has 4"):
        vo.evaluate(poses, poses[:4])
    bad = poses.copy()
    bad[2, :3, :3] *= 2.0
    with pytest.raises(ValueError, match=r"est\[2\].*orthonormal"):
        vo.evaluate(poses, bad)
    with pytest.raises(ValueError, match="shape"):
        vo.evaluate(poses, np.zeros((5, 7)))
    with pytest.raises(ValueError, match="format"):
        vo.evaluate(poses, poses, format="csv")
    with pytest.raises(FileNotFoundError):
        vo.evaluate(tmp_path / "gt.txt", poses)
