#!/usr/bin/env python3
"""Summarise one vo_run output folder (used by scripts/experiments.sh).

Usage: exp_summary.py KIND RUN_DIR [LABEL]
KIND:
  drift    - still-type runs: final-pose drift of the estimate against the
             ground truth (mm per axis, 3-D mm, rotation error deg) and the
             estimated final rotation vector (deg per axis, Table 4.2/4.3 style)
  endpoint - eq. 4.1 endpoint error per axis and 3-D (% of the 3-D path) from
             eval.json, plus the mean of the three axes (the thesis' "mean")
  kitti    - t_err / r_err / ATE from eval.json
  stats    - per-frame counts from stats.csv
Every line printed is a markdown table row. Plain python, no numpy.
"""
import json
import math
import os
import sys


def read_kitti(path):
    poses = []
    with open(path) as f:
        for line in f:
            v = [float(x) for x in line.split()]
            if len(v) == 12:
                poses.append(v)
    return poses


def rot(p):
    return [[p[0], p[1], p[2]], [p[4], p[5], p[6]], [p[8], p[9], p[10]]]


def trans(p):
    return [p[3], p[7], p[11]]


def matmul_t(a, b):  # a^T b
    return [[sum(a[k][i] * b[k][j] for k in range(3)) for j in range(3)] for i in range(3)]


def rotvec(r):
    c = max(-1.0, min(1.0, (r[0][0] + r[1][1] + r[2][2] - 1.0) / 2.0))
    ang = math.acos(c)
    if ang < 1e-12:
        return [0.0, 0.0, 0.0], 0.0
    s = 2.0 * math.sin(ang)
    axis = [(r[2][1] - r[1][2]) / s, (r[0][2] - r[2][0]) / s, (r[1][0] - r[0][1]) / s]
    return [math.degrees(ang) * a for a in axis], math.degrees(ang)


def first_line(path):
    with open(path) as f:
        return f.readline().strip()


def run_line(d):
    # the "frames N failed F mean X ms/frame mean inliers I" line of vo_run
    with open(os.path.join(d, "stdout.txt")) as f:
        t = f.readline().split()
    return int(t[1]), int(t[3]), float(t[5]), float(t[9])


def main():
    kind, d = sys.argv[1], sys.argv[2]
    label = sys.argv[3] if len(sys.argv) > 3 else os.path.basename(d)
    n, failed, ms, inl = run_line(d)
    if kind == "drift":
        est = read_kitti(os.path.join(d, "trajectory_kitti.txt"))[-1]
        gt_path = os.path.join(d, "ground_truth_kitti.txt")
        gt = read_kitti(gt_path)[-1] if os.path.exists(gt_path) else [1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0]
        dt = [1000.0 * (a - b) for a, b in zip(trans(est), trans(gt))]
        _, rerr = rotvec(matmul_t(rot(gt), rot(est)))
        rv_est, _ = rotvec(rot(est))
        rv_gt, _ = rotvec(rot(gt))
        ev = os.path.join(d, "eval.json")
        ate = json.load(open(ev))["ate_rmse_m"] if os.path.exists(ev) else float("nan")
        print("| %s | %d | %d | %.1f | %.1f | %+.1f | %+.1f | %+.1f | %.1f | %.3f | %+.2f / %+.2f / %+.2f | %+.2f | %.1f |" %
              (label, n, failed, ms, inl, dt[0], dt[1], dt[2], math.sqrt(sum(x * x for x in dt)), rerr,
               rv_est[0], rv_est[1], rv_est[2], rv_gt[1], 1000.0 * ate))
    elif kind == "endpoint":
        e = json.load(open(os.path.join(d, "eval.json")))
        xyz = e["endpoint_err_pct_xyz"]
        print("| %s | %d | %d | %.1f | %.1f | %.2f | %.2f | %.2f | %.2f | %.2f | %.4f | %.3f |" %
              (label, n, failed, ms, inl, xyz[0], xyz[1], xyz[2], e["endpoint_err_pct"], sum(xyz) / 3.0,
               e["ate_rmse_m"], e["path_m"]))
    elif kind == "kitti":
        e = json.load(open(os.path.join(d, "eval.json")))
        f = lambda v, fmt: "n/a" if v is None else fmt % v
        print("| %s | %d | %d | %.1f | %.1f | %s | %s | %.3f | %.3f | %.2f |" %
              (label, n, failed, ms, inl, f(e["t_err_pct"], "%.3f"), f(e["r_err_deg_per_m"], "%.5f"),
               e["ate_rmse_m"], e["ate_rmse_aligned_m"], e["path_m"]))
    elif kind == "stats":
        rows = []
        with open(os.path.join(d, "stats.csv")) as f:
            hdr = f.readline().strip().split(",")
            for line in f:
                rows.append(line.rstrip("\n").split(","))
        col = {h: i for i, h in enumerate(hdr)}
        feats = [int(r[col["features"]]) for r in rows]
        matches = [int(r[col["matches"]]) for r in rows]
        inliers = [int(r[col["inliers"]]) for r in rows]
        # frames 1..n-1: tracker input = previous frame's stereo features,
        # matches = temporal correspondences that survived tracking + stereo re-match.
        rate = [matches[i] / feats[i - 1] for i in range(1, len(rows)) if feats[i - 1] > 0]
        m = matches[1:]
        il = inliers[1:]
        ratio = [il[i] / m[i] for i in range(len(m)) if m[i] > 0]
        srt = sorted(m)
        print("| %s | %d | %d | %.1f | %.1f | %d | %d | %d | %.1f | %d | %.3f | %.3f | %s |" %
              (label, n, failed, sum(feats[1:]) / len(m), sum(m) / len(m), srt[0], srt[len(srt) // 2],
               srt[-1], sum(il) / len(il), min(il), sum(rate) / len(rate), sum(ratio) / len(ratio),
               " ".join(h for h in hdr if h.endswith("_ms"))))
    else:
        sys.exit("unknown kind " + kind)


if __name__ == "__main__":
    main()
