# Copyright (c) 2026 The vo authors. BSD-3-Clause.
"""The Python pipeline reproduces vo_run; vo.run writes vo_run's files;
vo.evaluate gives vo_eval --json's numbers."""
import json
import pathlib
import subprocess
import threading

import numpy as np
import pytest

import vo
from conftest import BEST, program

TIMING_SUFFIX = "_ms"


def read_kitti_trajectory(path):
    rows = np.loadtxt(path, ndmin=2)
    poses = np.tile(np.eye(4), (len(rows), 1, 1))
    poses[:, :3, :] = rows.reshape(-1, 3, 4)
    return poses


def stats_without_timing(path):
    """stats.csv with its wall-clock columns (*_ms) removed: they differ between any two runs."""
    lines = pathlib.Path(path).read_text().splitlines()
    header = lines[0].split(",")
    keep = [k for k, name in enumerate(header) if not name.endswith(TIMING_SUFFIX)]
    # failure_reason may be quoted and contain commas; none does on these runs.
    return [[row.split(",")[k] for k in keep] for row in lines]


def assert_same_outputs(a, b):
    a, b = pathlib.Path(a), pathlib.Path(b)
    names = sorted(p.name for p in a.iterdir())
    assert names == sorted(p.name for p in b.iterdir())
    for name in names:
        if name == "stats.csv":
            assert stats_without_timing(a / name) == stats_without_timing(b / name), name
        else:
            assert (a / name).read_bytes() == (b / name).read_bytes(), name


@pytest.fixture(scope="module")
def vo_run_kitti06(tmp_path_factory):
    from conftest import data
    kitti = data("kitti-06-000-050")
    out = tmp_path_factory.mktemp("vo_run") / "k06"
    subprocess.run([program("VO_RUN"), "--config", str(BEST), "--kitti", str(kitti), "--out",
                    str(out), "--quiet"], check=True, capture_output=True)
    return kitti, out


def test_python_loop_trajectory_equals_vo_run(vo_run_kitti06):
    kitti, out = vo_run_kitti06
    seq = vo.KittiSequence(kitti)
    pipe = vo.Pipeline.from_config(BEST, seq.camera)
    poses = []
    for left, right, t, _ in seq:
        r = pipe.process(left, right, t)
        assert r.success, r.failure_reason
        poses.append(r.T_world_curr)
    expected = read_kitti_trajectory(out / "trajectory_kitti.txt")
    assert len(poses) == len(expected) == 51
    # vo_run's file carries 12 significant digits; the computation is the same.
    assert np.max(np.abs(np.array(poses) - expected)) <= 1e-9
    np.testing.assert_array_equal(pipe.T_world_curr, poses[-1])


def test_run_writes_vo_runs_files(vo_run_kitti06, tmp_path):
    kitti, out = vo_run_kitti06
    summary = vo.run(BEST, kitti=kitti, out=tmp_path / "py")
    assert_same_outputs(out, tmp_path / "py")
    assert summary["frames"] == 51 and summary["failed"] == 0 and not summary["stopped"]
    assert summary["T_world_cam"].shape == (51, 4, 4)
    assert summary["eval"] == json.loads((out / "eval.json").read_text())
    assert summary["mean_ms"] > 0


def test_run_without_out_writes_nothing_and_returns_the_trajectory(vo_run_kitti06, tmp_path):
    kitti, out = vo_run_kitti06
    summary = vo.run(BEST, kitti=kitti, first=0, last=9)
    assert summary["out"] is None and summary["frames"] == 10
    expected = read_kitti_trajectory(out / "trajectory_kitti.txt")[:10]
    assert np.max(np.abs(summary["T_world_cam"] - expected)) <= 1e-9


def test_evaluate_equals_vo_eval_json(vo_run_kitti06):
    kitti, out = vo_run_kitti06
    cli = subprocess.run([program("VO_EVAL"), "--gt", str(kitti / "poses.txt"), "--est",
                          str(out / "trajectory_kitti.txt"), "--json"],
                         check=True, capture_output=True, text=True)
    expected = json.loads(cli.stdout)
    got = vo.evaluate(kitti / "poses.txt", out / "trajectory_kitti.txt")
    assert got == expected
    # vo_run wrote covariance.txt and covariance_world.txt beside the estimate.
    assert got["motion_covariance"]["frames"] > 0 and "world_covariance" in got
    # Arrays instead of files: the same metrics (the GT file is re-orthonormalised
    # in both paths; the estimate is read back from the same file), no covariances.
    arrays = vo.evaluate(read_kitti_trajectory(kitti / "poses.txt"),
                         read_kitti_trajectory(out / "trajectory_kitti.txt"))
    assert arrays.keys() == expected.keys() - {"motion_covariance", "world_covariance"}
    assert arrays["t_err_pct"] == pytest.approx(expected["t_err_pct"], rel=1e-6)


def test_motion_result_fields(kitti06):
    seq = vo.KittiSequence(kitti06, last=1)
    pipe = vo.Pipeline.from_config(BEST, seq.camera)
    first = pipe.process(seq[0])
    assert first.success and first.frame_index == 0
    np.testing.assert_array_equal(first.T_prev_curr, np.eye(4))
    r = pipe.process(seq[1])
    assert r.frame_index == 1 and r.inliers > 20 and r.failure_reason == ""
    assert first.inlier_track_ids.size == 0
    ids = r.inlier_track_ids
    assert ids.dtype == np.int64 and ids.size == r.inliers and np.unique(ids).size == ids.size
    assert r.T_prev_curr.shape == (4, 4) and r.T_prev_curr.dtype == np.float64
    assert r.blur_floor_px == 0.0  # two equally sharp frames (pipeline blur_floor)
    assert r.covariance.shape == (6, 6) and r.covariance_valid
    np.testing.assert_array_equal(first.world_covariance, np.zeros((6, 6)))
    # One motion from the first frame: its own covariance plus best.yaml's
    # common scale error (world_scale_sigma) along the step, never less.
    assert r.world_covariance.shape == (6, 6)
    assert np.all(np.linalg.eigvalsh(r.world_covariance - r.covariance) > -1e-15)
    assert r.world_covariance[5, 5] > r.covariance[5, 5]
    assert 0.5 < r.T_prev_curr[2, 3] < 1.5  # KITTI-06 drives forward ~1 m per frame
    assert set(r.stages) == {"tracker", "detector", "stereo_matcher", "outlier_rejector",
                             "motion_solver"}
    assert r.stages["detector"]["name"] == "fast_grid" and r.stages["detector"]["ms"] > 0
    pipe.reset()
    np.testing.assert_array_equal(pipe.T_world_curr, np.eye(4))
    assert pipe.process(seq[0]).frame_index == 0


def test_process_releases_the_gil(kitti06):
    """While one thread is inside process(), another runs Python and finds the
    pipeline busy (the lock that keeps a second thread out of it)."""
    seq = vo.KittiSequence(kitti06, last=11)
    frames = [seq[i] for i in range(len(seq))]
    pipe = vo.Pipeline.from_config(BEST, seq.camera)
    done = threading.Event()

    def worker():
        for f in frames:
            pipe.process(f.left, f.right, f.timestamp)
        done.set()

    busy = 0
    t = threading.Thread(target=worker)
    t.start()
    while not done.is_set():
        try:
            pipe.T_world_curr
        except vo.FailedPreconditionError as e:
            assert "busy" in str(e)
            busy += 1
    t.join()
    assert busy > 0


def test_stages_lists_the_builtins():
    s = vo.stages()
    assert "forstner" in s["detector"] and "fast_grid" in s["detector"]
    assert "ml" in s["motion_solver"] and "residual_rigidity" in s["outlier_rejector"]


def test_plugin_stage_appears(tmp_path):
    import os
    path = os.environ.get("VO_GFTT_PLUGIN")
    if not path:
        pytest.skip("VO_GFTT_PLUGIN not set (the example plugin target is not built)")
    vo.load_plugin(path)
    assert path in vo.loaded_plugins()
    assert "gftt" in vo.stages()["detector"]


def test_run_with_the_platform_prior(tmp_path):
    # Issue 15: vo.run passes the prior options on (stats.csv gains the slip).
    jpl = BEST.parent / "jpl.yaml"
    summary = vo.run(jpl, simulate="rover_slip", out=tmp_path / "prior", frames=6, seed=2,
                     noise=2.0, prior="scenario", prior_sigma_t=0.2)
    assert summary["frames"] == 6 and summary["failed"] == 0
    header = (tmp_path / "prior" / "stats.csv").read_text().splitlines()[0].split(",")
    assert header[-4:] == ["prior_m", "slip", "stationary", "blur_floor_px"]
    assert (tmp_path / "prior" / "prior_kitti.txt").exists()
    assert "prior_sigma_t: 0.2" not in (tmp_path / "prior" / "config.yaml").read_text()
    with pytest.raises(ValueError, match="prior_frame needs prior"):
        vo.run(jpl, simulate="rover_slip", frames=6, prior_frame=tmp_path / "x.txt")
    with pytest.raises(ValueError, match="rotation_sigma_deg"):
        vo.run(jpl, simulate="rover_slip", frames=6, prior="scenario", prior_sigma_r=0.0)
