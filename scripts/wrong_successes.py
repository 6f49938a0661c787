#!/usr/bin/env python3
"""Counts a vo_run output folder's wrong successes (issue 12's rule).

    scripts/wrong_successes.py RUN_DIR [RUN_DIR ...]

RUN_DIR holds vo_run's trajectory_kitti.txt, ground_truth_kitti.txt,
stats.csv and covariance.txt. A frame is a wrong success when stats.csv says
success and its motion T_prev_curr is off the ground truth's by more than 1 deg
of rotation or by more than 10 % of max(true step, 5 cm) of translation; it is
a confident wrong success when, in addition, the error's 6-DoF Mahalanobis
distance under the frame's own covariance exceeds 44 (chi^2_6 at 1 - 1e-7).
The error is delta = log(T_est^-1 T_true) to first order, rotation first, in
the current camera frame (include/vo/types.h's convention). One line per run:
folder, success frames, failed frames, longest failed run, wrong, confident,
then the wrong frames as index:rot_deg/trans_pct/mahalanobis.
"""
import csv
import math
import sys

import numpy as np

ROT_DEG = 1.0
TRANS_FRAC = 0.10
STEP_FLOOR_M = 0.05
CONFIDENT = 44.0


def poses(path):
    out = []
    with open(path) as f:
        for line in f:
            v = [float(x) for x in line.split()]
            if len(v) != 12:
                continue
            t = np.eye(4)
            t[:3, :] = np.array(v).reshape(3, 4)
            out.append(t)
    return out


def rot_log(r):
    c = max(-1.0, min(1.0, (np.trace(r) - 1.0) / 2.0))
    a = math.acos(c)
    w = np.array([r[2, 1] - r[1, 2], r[0, 2] - r[2, 0], r[1, 0] - r[0, 1]])
    if a < 1e-9:
        return 0.5 * w
    return a / (2.0 * math.sin(a)) * w


def covariances(path):
    cov = {}
    try:
        with open(path) as f:
            for line in f:
                v = line.split()
                if len(v) == 37:
                    cov[int(v[0])] = np.array([float(x) for x in v[1:]]).reshape(6, 6)
    except OSError:
        pass
    return cov


def success_flags(path):
    with open(path) as f:
        rows = list(csv.DictReader(f))
    return {int(r["frame"]): r["success"] in ("1", "true") for r in rows}


def analyse(run):
    est = poses(f"{run}/trajectory_kitti.txt")
    gt = poses(f"{run}/ground_truth_kitti.txt")
    ok = success_flags(f"{run}/stats.csv")
    cov = covariances(f"{run}/covariance.txt")
    n = min(len(est), len(gt))
    wrong, confident, failed, longest, streak, succ = [], 0, 0, 0, 0, 0
    for k in range(1, n):
        if not ok.get(k, False):
            failed += 1
            streak += 1
            longest = max(longest, streak)
            continue
        streak = 0
        succ += 1
        m_est = np.linalg.inv(est[k - 1]) @ est[k]
        m_gt = np.linalg.inv(gt[k - 1]) @ gt[k]
        d = np.linalg.inv(m_est) @ m_gt
        rot = rot_log(d[:3, :3])
        trans = d[:3, 3]
        step = np.linalg.norm(m_gt[:3, 3])
        rot_deg = math.degrees(np.linalg.norm(rot))
        trans_rel = np.linalg.norm(trans) / max(step, STEP_FLOOR_M)
        if rot_deg <= ROT_DEG and trans_rel <= TRANS_FRAC:
            continue
        maha = float("nan")
        if k in cov:
            e = np.concatenate([rot, trans])
            try:
                maha = float(e @ np.linalg.solve(cov[k], e))
            except np.linalg.LinAlgError:
                pass
        if maha > CONFIDENT:
            confident += 1
        wrong.append(f"{k}:{rot_deg:.2f}/{100 * trans_rel:.1f}/{maha:.0f}")
    print(run, f"succ={succ} failed={failed} run={longest} wrong={len(wrong)}",
          f"confident={confident}", " ".join(wrong))


def main():
    if len(sys.argv) < 2:
        print(__doc__.strip(), file=sys.stderr)
        return 2
    for run in sys.argv[1:]:
        analyse(run)
    return 0


if __name__ == "__main__":
    sys.exit(main())
