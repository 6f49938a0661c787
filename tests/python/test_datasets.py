# Copyright (c) 2026 The vo authors. BSD-3-Clause.
"""vo.KittiSequence, vo.EurocSequence, vo.Frame and vo.StereoCamera."""
import numpy as np
import pytest

import vo
from conftest import BEST


def test_kitti_sequence(kitti06):
    seq = vo.KittiSequence(kitti06)
    assert len(seq) == 51
    cam = seq.camera
    assert (cam.width, cam.height) == (1226, 370) and cam.baseline == pytest.approx(0.537, abs=1e-3)
    assert cam == vo.StereoCamera.from_kitti_calib(kitti06 / "calib.txt")
    gt = seq.ground_truth
    assert gt.shape == (51, 4, 4)
    np.testing.assert_allclose(gt[0], np.eye(4), atol=1e-12)
    left, right, t, T = seq[10]
    assert left.shape == right.shape == (370, 1226) and left.dtype == np.uint8
    assert not left.flags.owndata  # shares the reader's buffer
    np.testing.assert_array_equal(T, gt[10])
    assert t == pytest.approx(seq.timestamps[10])
    frames = list(vo.KittiSequence(kitti06, first=4, last=12, step=4))
    assert [f.index for f in frames] == [0, 1, 2]
    np.testing.assert_array_equal(frames[1].left, seq[8].left)


def test_camera_from_kitti_calib_with_explicit_size(kitti06):
    cam = vo.StereoCamera.from_kitti_calib(kitti06 / "calib.txt", width=1000, height=300)
    assert (cam.width, cam.height) == (1000, 300)
    K = cam.K
    assert K[0, 0] == cam.fx and K[1, 2] == cam.cy
    assert "vo.StereoCamera(fx=" in repr(cam)


def test_euroc_sequence(euroc_static):
    seq = vo.EurocSequence(euroc_static)
    assert len(seq) > 10 and seq.has_imu
    f = seq[0]
    assert f.left.shape == (seq.camera.height, seq.camera.width)
    assert not f.has_prior  # imu_prior=False, as vo_run's default
    assert vo.EurocSequence(euroc_static, imu_prior=True)[1].has_prior
    pipe = vo.Pipeline.from_config(BEST, seq.camera)
    for i in range(3):
        assert pipe.process(seq[i]).success


def test_docstrings_everywhere():
    for obj in (vo, vo.Pipeline, vo.Pipeline.process, vo.Pipeline.from_config, vo.MotionResult,
                vo.StereoCamera, vo.KittiSequence, vo.EurocSequence, vo.Frame, vo.run,
                vo.evaluate, vo.stages, vo.Error):
        assert obj.__doc__ and len(obj.__doc__) > 30, obj
