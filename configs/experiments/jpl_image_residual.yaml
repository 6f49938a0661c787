# jpl.yaml with rigidity test #2 (Doc 6.5 p.30's per-axis, K 3, worst-offender
# form) judged on (uL, vL, uR) pixels instead of Q - R P - T in metres (space:
# image, session 25; not in the seeds). kitti-06 1.034 -> 0.886 % (issue 12
# asks <= 0.94); 300-frame battery seeds 1-3 mean t_err town 0.072 -> 0.054,
# highway 0.205 -> 0.131, rover 0.132 -> 0.091, handheld 0.143 -> 0.103,
# town_nuisance 0.253 -> 0.256 %. Why not in jpl.yaml: on the CI piece of
# town_nuisance seed 2 (frames 29-62) frame 35 succeeds 14 % of its step off
# on 21 inliers (tests/presets/scenario_test.cpp); town_nuisance wrong
# successes seeds 1-6 15 -> 18. docs/results.md "Session 25".
# JPL (Larry Matthies / Yang Cheng VisOdom) pipeline, faithful to Doc 6.5:
# Förstner grid selection (Larry's 10x10 grid; Yang used 200 features), pyramid
# epipolar correlation with nav_corimg, ray gaps and 3-D covariances, the
# predicted-window tracker with local homography refinement, stereo re-match,
# rigidity test #1, Schönemann's weighted SVD fit, ML refinement (step 6) and
# rigidity test #2 with refits.
pipeline:
  min_inliers: 8
  max_refits: 3
  # refit_guard (issue 12, session 18; not in the seeds): a refit of rigidity
  # test #2's loop that leaves the previous fit's 95 % region while its
  # covariance determinant grows more than e^5-fold is undone (pipeline.h,
  # best.yaml). The 15 runs of the 300-frame battery and kitti-06:
  # byte-identical (it never fires there); a guard against a runaway loop.
  refit_guard: 5
  fallback: constant_velocity
  prediction: constant_velocity
  # stationary_gate (issue 12, stops; not in the seeds): when the frame's own
  # image residuals cannot tell the fitted translation from none, report the
  # best rotation with zero translation (pipeline.h; stats.csv "stationary").
  # 40 = 3.5x chi^2_3 at 0.99: blurred noisy images have correlated errors
  # (still frames: lambda median 8-27, p90 29-67). Tuned on town and
  # town_nuisance seeds 1-3; wrong successes at stops there: best 23/21/24 ->
  # 10/7/4, johansson 21/22/25 -> 3/5/4, jpl 19/17/19 -> 4/5/3.
  stationary_gate: 40
detector:
  name: forstner
  # min_features 100 (session 9, issue 12; not in the seeds): when the 10x10
  # cells leave fewer than 100 features in all (highway: sky and bare road,
  # 52-65 corners a frame), a second pass on a 20x20 grid tops up to 100.
  # highway seed 1: 26 failed frames (12 in a row) -> 1; seeds 2 / 3
  # 0.257 / 0.248 -> 0.189 / 0.233 %; kitti-06 0.9962 -> 0.9987 % at the same
  # cost (its cells fill: the second pass rarely runs); town and rover
  # unchanged to 3 digits; town_nuisance wrong successes 5/2/4 -> 6/3/4.
  # Chosen on highway seed 1 (60 / 80 / 100 / 120 / 160: 26 / 10 / 1 / 0 / 0
  # failed, kitti-06 0.996 / 0.996 / 0.999 / 1.056 / 1.077 %).
  # min_features 120 (session 17, with the tracker's LM exits below, which pay
  # for it): highway 0.451/0.189/0.233 -> 0.255/0.173/0.187 % (seed 1 was 2.3x
  # best's t_err, now 1.3x), town_nuisance 0.431/0.242/0.312 -> 0.315/0.211/0.232
  # with wrong successes 6/3/4 -> 2/3/0; town 0.071/0.064/0.064 ->
  # 0.075/0.071/0.069, rover 0.119/0.146/0.122 -> 0.110/0.175/0.110, handheld
  # 0.140/0.137/0.136 -> 0.142/0.149/0.139; kitti-06 0.9987 -> 1.034 %.
  # Highway without the exits at 120 / 140 / 160 / 200: seed 1 0.264 / 0.206 /
  # 0.170 / 0.122 %, kitti-06 1.056 / 1.076 / 1.077 / 1.026 %, but 22.6 / 25.6 /
  # 29.8 / 34.9 ms per frame in vo_run (100: 20.1).
  options: { grid_rows: 10, grid_cols: 10, max_features: 200, min_features: 120 }
stereo_matcher:
  name: pyramid_correlation
  options: { levels: [ 1, 0 ] }
tracker:
  name: predicted_correlation
  # LM early exits (issue 17, session 17; not in the seeds, whose mrqmin runs
  # on until a tiny step): a level ends on a decrease under 1e-3 of the cost or
  # after 2 rejected steps in a row; the LM had rejected 49459 trial steps
  # against 26804 accepted on kitti-06. Alone: tracker 11.8 -> 7.9 ms,
  # pipeline 18.3 -> 14.9 ms per kitti-06 frame (pipeline_benchmark), kitti-06
  # 0.9987 -> 0.9899 %; on the scenarios within their seed-to-seed spread.
  options: { refine: homography, cost_tolerance: 0.001, max_rejections: 2 }
outlier_rejectors:
  - rigidity
  # Rigidity test #2 as Doc 6.5 p.30 (per axis, K 3, worst offender first),
  # judged on (uL, vL, uR) pixels instead of Q - R P - T in metres (space
  # image, session 25; not in the seeds): the 3-D error of a Gaussian pixel
  # error is skewed along depth, and the 3-D test removed more of one sign of
  # the scale error than of the other. kitti-06 1.034 -> 0.886 % (issue 12
  # asks <= 0.94); battery in docs/results.md "Session 25". No parameter.
  - { name: residual_rigidity, options: { space: image } }
motion_solvers:
  - { name: schonemann, options: { weighting: covariance } }
  # Sigma_M here is the faithful one (Doc 6.5 p.29: from the input covariances
  # only) and it is not honest: mean motion NEES 81-266 on drive/town/rover at
  # 0-5 DN (calibrated: ~6). configs/experiments/jpl_honest.yaml adds ml's
  # covariance_scaling: sandwich (session 8: town 2 DN NEES 6.07; "residual",
  # session 6's option, gave 11-19, docs/results.md "Session 6" part 6).
  - { name: ml, options: { residual: "3d" } }
# Frame-to-frame odometry as in the seeds: no back end (issue 13 refiner).
refiner: none
