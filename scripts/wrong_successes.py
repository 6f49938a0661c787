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

ROT_DEG = 1.0
TRANS_FRAC = 0.10
STEP_FLOOR_M = 0.05
CONFIDENT = 44.0


# Poses as (R, t) with R a list of rows; plain Python, no numpy (the tool and
# scripts/scenarios.sh, which imports these, run on any python3).
def read_kitti(path):
    poses = []
    with open(path) as f:
        for line in f:
            v = [float(x) for x in line.split()]
            if len(v) == 12:
                poses.append(([v[0:3], v[4:7], v[8:11]], [v[3], v[7], v[11]]))
    return poses


def mul(A, B):
    return [[sum(A[i][k] * B[k][j] for k in range(3)) for j in range(3)] for i in range(3)]


def tr(A):
    return [list(r) for r in zip(*A)]


def mulv(A, x):
    return [sum(A[i][k] * x[k] for k in range(3)) for i in range(3)]


def rel(a, b):  # T_a^-1 T_b
    Rat = tr(a[0])
    d = [b[1][i] - a[1][i] for i in range(3)]
    return mul(Rat, b[0]), mulv(Rat, d)


def angle_deg(R):
    c = max(-1.0, min(1.0, 0.5 * (R[0][0] + R[1][1] + R[2][2] - 1.0)))
    return math.degrees(math.acos(c))


def rot_log(R):
    a = math.radians(angle_deg(R))
    w = [R[2][1] - R[1][2], R[0][2] - R[2][0], R[1][0] - R[0][1]]
    k = 0.5 if a < 1e-9 else a / (2.0 * math.sin(a))
    return [k * x for x in w]


def mahalanobis2(C, e):
    """e^T C^-1 e by Cholesky; None when C is not positive definite."""
    n = len(e)
    L = [[0.0] * n for _ in range(n)]
    for i in range(n):
        for j in range(i + 1):
            s = C[i][j] - sum(L[i][k] * L[j][k] for k in range(j))
            if i == j:
                if not s > 0.0:
                    return None
                L[i][i] = math.sqrt(s)
            else:
                L[i][j] = s / L[j][j]
    y = []
    for i in range(n):
        y.append((e[i] - sum(L[i][k] * y[k] for k in range(i))) / L[i][i])
    return sum(x * x for x in y)


def covariances(path):
    cov = {}
    try:
        with open(path) as f:
            for line in f:
                v = line.split()
                if len(v) == 37:
                    x = [float(t) for t in v[1:]]
                    cov[int(v[0])] = [x[6 * r:6 * r + 6] for r in range(6)]
    except OSError:
        pass
    return cov


def success_flags(path):
    """stats.csv's success column, one flag per row (frame 0 first)."""
    with open(path) as f:
        return [r["success"] in ("1", "true") for r in csv.DictReader(f)]


def analyse(run):
    est = read_kitti(f"{run}/trajectory_kitti.txt")
    gt = read_kitti(f"{run}/ground_truth_kitti.txt")
    ok = success_flags(f"{run}/stats.csv")
    cov = covariances(f"{run}/covariance.txt")
    n = min(len(est), len(gt), len(ok))
    wrong, confident, failed, longest, streak, succ = [], 0, 0, 0, 0, 0
    for k in range(1, n):
        if not ok[k]:
            failed += 1
            streak += 1
            longest = max(longest, streak)
            continue
        streak = 0
        succ += 1
        Re, te = rel(est[k - 1], est[k])
        Rg, tg = rel(gt[k - 1], gt[k])
        # T_est^-1 T_true: rotation Re^T Rg, translation Re^T (tg - te).
        Rd = mul(tr(Re), Rg)
        trans = mulv(tr(Re), [tg[i] - te[i] for i in range(3)])
        step = math.sqrt(sum(x * x for x in tg))
        rot_deg = angle_deg(Rd)
        trans_rel = math.sqrt(sum(x * x for x in trans)) / max(step, STEP_FLOOR_M)
        if rot_deg <= ROT_DEG and trans_rel <= TRANS_FRAC:
            continue
        maha = mahalanobis2(cov[k], rot_log(Rd) + trans) if k in cov else None
        if maha is not None and maha > CONFIDENT:
            confident += 1
        shown = "nan" if maha is None else f"{maha:.0f}"
        wrong.append(f"{k}:{rot_deg:.2f}/{100 * trans_rel:.1f}/{shown}")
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
