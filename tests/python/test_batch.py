# Copyright (c) 2026 The vo authors. BSD-3-Clause.
"""python3 -m vo.batch on a local Dask cluster of 2 single-thread workers:
outputs equal vo_run's, a broken sequence is a row while the others
complete, a rerun skips completed sequences, and a worker killed mid-run
does not lose or corrupt a sequence."""
import csv
import os
import pathlib
import signal
import subprocess
import sys
import time

import pytest

from conftest import BEST, copy_kitti, program
from test_pipeline import assert_same_outputs

distributed = pytest.importorskip("distributed")


def batch(*args, **kw):
    return subprocess.run([sys.executable, "-m", "vo.batch", "--config", str(BEST), *map(str, args)],
                          capture_output=True, text=True, timeout=240, **kw)


def summary_rows(out):
    with open(out / "summary.csv", newline="") as f:
        return {r["sequence"]: r for r in csv.DictReader(f)}


def vo_run(seq, out):
    subprocess.run([program("VO_RUN"), "--config", str(BEST), "--kitti", str(seq), "--out", str(out),
                    "--quiet"], check=True, capture_output=True)
    return out


@pytest.fixture(scope="module")
def short_sequences(tmp_path_factory):
    from conftest import data
    k = data("kitti-06-000-050")
    root = tmp_path_factory.mktemp("seqs")
    seqs = [copy_kitti(k, root / name, frames) for name, frames in
            (("k06a", range(0, 12)), ("k06b", range(12, 24)), ("k06c", range(24, 36)))]
    refs = [vo_run(s, root / "ref" / s.name) for s in seqs]
    return seqs, refs


def test_local_cluster_outputs_equal_vo_run_and_a_broken_sequence_is_a_row(short_sequences, tmp_path):
    seqs, refs = short_sequences
    broken = tmp_path / "broken"
    (broken / "image_0").mkdir(parents=True)  # no image_1, no calib.txt
    out = tmp_path / "out"
    r = batch("--out", out, "--workers", 2, seqs[0], broken, seqs[1], seqs[2])
    assert r.returncode == 1, r.stderr  # one sequence failed
    for s, ref in zip(seqs, refs):
        assert_same_outputs(ref, out / s.name)
    rows = summary_rows(out)
    assert list(rows) == ["k06a", "broken", "k06b", "k06c"]  # command-line order
    assert rows["broken"]["status"] == "failed" and "broken" in rows["broken"]["message"]
    assert not (out / "broken").exists()
    for s in seqs:
        row = rows[s.name]
        assert row["status"] == "ok" and row["frames"] == "12" and row["failed_frames"] == "0"
        assert 0 < float(row["t_err_pct"]) < 5 and float(row["ms_per_frame"]) > 0
    assert not [p for p in out.iterdir() if ".tmp-" in p.name]

    # A rerun skips the completed sequences (no cluster needed) and keeps their files.
    stamp = (out / "k06a" / "trajectory_kitti.txt").stat().st_mtime_ns
    again = batch("--out", out, "--workers", 2, *seqs)
    assert again.returncode == 0, again.stderr
    rows2 = summary_rows(out)
    assert [rows2[s.name]["status"] for s in seqs] == ["skipped"] * 3
    assert rows2["k06a"]["t_err_pct"] == rows["k06a"]["t_err_pct"]
    assert (out / "k06a" / "trajectory_kitti.txt").stat().st_mtime_ns == stamp


def test_a_killed_worker_loses_nothing(tmp_path):
    """Three sequences on an existing cluster (--scheduler); the worker running
    the first task is killed (SIGKILL) once it has started writing. Dask runs the
    task again; every output equals vo_run's and no temporary folder is left."""
    from conftest import data
    k = data("kitti-06-000-050")
    seqs = [copy_kitti(k, tmp_path / "seqs" / n, range(0, 51)) for n in ("s1", "s2", "s3")]
    ref = vo_run(seqs[0], tmp_path / "ref")  # the three hold the same frames
    out = tmp_path / "out"
    cluster = distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                                       dashboard_address=None, silence_logs=50)
    client = distributed.Client(cluster)
    try:
        proc = subprocess.Popen([sys.executable, "-m", "vo.batch", "--config", str(BEST), "--out",
                                 str(out), "--scheduler", cluster.scheduler_address, *map(str, seqs)],
                                stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
        killed = None
        deadline = time.monotonic() + 120
        while killed is None and time.monotonic() < deadline and proc.poll() is None:
            started = [p for p in out.glob(".*.tmp-*") if not p.name.startswith(".summary")] \
                if out.exists() else []
            if started:
                name = started[0].name[1:].split(".tmp-")[0]
                for worker, keys in client.processing().items():
                    if any(key.startswith(f"vo-batch-{name}-") for key in keys):
                        killed = client.run(os.getpid, workers=[worker])[worker]
                        os.kill(killed, signal.SIGKILL)
                        break
            time.sleep(0.01)
        stdout, stderr = proc.communicate(timeout=180)
        assert killed is not None, f"no task was seen running: {stderr}"
        assert proc.returncode == 0, stderr
    finally:
        client.close()
        cluster.close()
    rows = summary_rows(out)
    assert [rows[s.name]["status"] for s in seqs] == ["ok"] * 3
    for s in seqs:
        assert_same_outputs(ref, out / s.name)
    assert not [p for p in out.iterdir() if ".tmp-" in p.name]


def test_duplicate_names_are_refused(tmp_path):
    (tmp_path / "a" / "seq").mkdir(parents=True)
    (tmp_path / "b" / "seq").mkdir(parents=True)
    r = batch("--out", tmp_path / "out", tmp_path / "a" / "seq", tmp_path / "b" / "seq")
    assert r.returncode == 2 and "both write 'seq/'" in r.stderr
