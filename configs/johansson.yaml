# Johansson (LiU 2012) front end: adaptive-grid FAST + BRIEF in all four
# images, box-constrained matching in space and time, F verification
# (calibration F for left/right; RANSAC F over the four image pairs in time),
# Kanatani correction + linear (DLT) triangulation. Thesis-faithful but for the
# issue-12 options and the issue-17 triangulation solve marked below. The thesis' motion fit, LM on Euler angles and t over
# the fixed 3-D clouds (lm_cloud), is replaced since session 11 by ml's
# two-frame bundle adjustment (motion_solvers below, with the figures); the
# faithful pipeline is lm_cloud residual "3d" with ransac_f alone (kitti-06
# 1.076 %). lm_cloud's weighting, measured in session 2 (docs/results.md):
# kitti-06 t_err / r_err none 17.8 % / 0.162, expected_error (isotropic, eq.
# 3.8/4.2) 1.37 % / 0.059, expected_error_ray 1.10 % / 0.016 deg/m.
pipeline:
  min_inliers: 8
  # One refit after residual_rigidity (below; session 10, with lm_cloud as
  # the fit): 3 refits cost +1.0 ms per kitti-06 frame for 0.6757 instead of
  # 0.6846 % t_err.
  max_refits: 1
  # refit_guard (issue 12, session 18; not in the thesis): a refit that leaves
  # the previous fit's 95 % region while its covariance determinant grows more
  # than e^5-fold is undone (pipeline.h, best.yaml). The 15 runs of the
  # 300-frame battery and kitti-06: byte-identical (it never fires there).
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
  # blur_floor (issue 16, session 26; not in the seeds): a frame pair whose
  # left images differ in sharpness (gain-normalised gradient energy, per
  # axis, ratio r >= 2) gets (0.7 (r - 1))^2 px^2 more variance on every
  # current observation along that axis (pipeline.h, pipeline/blur_floor.h):
  # a corner found in a blurred image is not where the sharp image has it,
  # and the fit absorbs much of that error. StreamFaults room sequence, one
  # frame blurred (box 5 / 7 / 11 / 15 px, Gaussian 1-3 px), best's squared
  # Mahalanobis distance of the two pairs' errors 1-84 -> 0.9-43 (one pair
  # above chi^2_6 at 0.99), 0.35 and 1.0 tried (docs/results.md "Session 26").
  # No frame of the 300-frame battery (seeds 1-3) nor of kitti-06 reaches
  # r = 2: byte-identical.
  blur_floor: 0.7
  # world_scale_sigma as in best.yaml (issue 16, session 17; covariance_world
  # only, every trajectory byte-identical): 20 seeds of drive, mean world NEES
  # at frames 100/200/300, 2 DN 5.72/6.16/6.39, 5 DN 4.91/6.41/7.08 (band of
  # 20 chi^2_6 4.58-7.61); without it see docs/results.md "Session 17".
  world_scale_sigma: 0.001
detector:
  name: fast_grid
  # detect_level -1 (auto, not in the thesis; issue 12): corners are found at
  # pyramid level 1 when the noise-corrected blur ratio says level 0 is
  # oversampled (3 px blur); sharp images stay at level 0, byte for byte
  # (kitti-06 and the clean scenarios unchanged). kitti-06 with 3 px blur +
  # 4 DN + 15 % gain: 2.86 -> 1.17 % (docs/results.md "Session 6").
  # settle_first_frame (not in the thesis; issue 12): starved cells of the first
  # frame lower their threshold until filled, instead of one step per frame
  # (town_nuisance started with 19-44 corners). docs/results.md "Session 15".
  # target_per_cell 32 (session 17; the thesis' grid leaves the target open,
  # 25 before): town_nuisance seed 3 was 2.2x best's t_err (0.669 %), now
  # 0.654/0.488/0.472 (was 0.645/0.468/0.669); town 0.141/0.052/0.053 ->
  # 0.172/0.031/0.055, highway 0.331/0.145/0.187 -> 0.266/0.131/0.187, rover
  # 0.094/0.148/0.113 -> 0.083/0.182/0.095, handheld 0.171/0.218/0.171 ->
  # 0.172/0.212/0.277; kitti-06 0.654 -> 0.645 %; 5.02 -> 5.81 ms per frame
  # (pipeline_benchmark). 40: nuisance 0.524/0.550/0.390, kitti-06 0.616 %, but
  # 6.66 ms (+33 %). Chosen on town_nuisance; the rest are checks.
  # Session 20 had 28 on sharp images (coarse_target_per_cell 32) for issue
  # 17's 4 ms; it cost one more wrong success on seeds 1-3 and one more on
  # seeds 4-6 (town s1 frame 148, highway s5 frame 1), so session 21 went back
  # to 32 once the frame fit in 4 ms with it (3.7 ms; docs/results.md
  # "Session 21").
  options: { grid_rows: 4, grid_cols: 8, target_per_cell: 32, descriptor: brief, detect_level: -1, settle_first_frame: true }
stereo_matcher:
  name: brief_stereo
  # subpixel auto (not in the thesis; issue 12): only when the corners come from
  # pyramid level 1 (blur); sharp images: the thesis, byte for byte.
  # triangulation inhomogeneous (issue 17, not in the thesis): the corrected
  # pair's DLT rows solved with w = 1, the same point as the thesis' SVD
  # (relative difference <= 4e-11 on rectified pairs), brief_stereo 3.07 ->
  # 2.26 ms per kitti-06 frame; kitti-06 t_err equal to 9 digits.
  options: { max_dy: 15, min_depth: 1.0, max_depth: 100.0, epipolar_threshold: 2.0, subpixel: auto, triangulation: inhomogeneous }
tracker:
  # The box grows with the prediction's uncertainty (issue 12, not in the
  # thesis): at least the thesis' 50 px, 1 sigma of the predicted pixel.
  name: brief_temporal
  # refine auto (issue 12): the same, for the temporal matches. slow_refine lk
  # as in best.yaml (sharp frames predicted under 5 cm: Lucas-Kanade), and
  # refine_right slow as in best.yaml (session 17: t_err town 0.147/0.056/0.055
  # -> 0.141/0.052/0.053, handheld 0.159/0.370/0.148 -> 0.171/0.218/0.171, rover
  # 0.079/0.167/0.125 -> 0.094/0.148/0.113, town_nuisance 0.624/0.489/0.680 ->
  # 0.645/0.468/0.669, highway and kitti-06 byte-identical; wrong successes
  # town_nuisance 9/9/5 -> 10/8/5, the rest unchanged).
  # refine_window 19 (session 22, issue 12; default 15): the temporal
  # re-measuring patch 19x19, as in best.yaml, but here not the stereo one
  # (brief_stereo subpixel_window 19 as well: seed 4 3.39 %, 6 confident wrong
  # successes in seeds 1-9; both at 19: corner frames of 0.4-0.75 deg).
  # town_nuisance wrong successes (confident) / mean t_err: seeds 1-9 39 (2)
  # -> 27 (2), 0.446 -> 0.333 %; seeds 10-15 (not tuned on) 38 (3) -> 32 (3),
  # 0.412 -> 0.305 %, two single failed frames (seeds 10, 13). The window is
  # also sharp slow frames' Lucas-Kanade: town seed 3 frame 147 passes (town
  # wrong successes 0/0/1 -> 0/0/0), rover 0.083/0.182/0.095 ->
  # 0.082/0.194/0.104 %, handheld 0.172/0.212/0.281 -> 0.184/0.236/0.275 %
  # (seeds 1-3), highway and kitti-06 byte-identical.
  options: { box_sigma_multiplier: 1.0, refine: auto, slow_refine: lk, refine_right: slow, refine_window: 19 }
outlier_rejectors:
  - { name: ransac_f }
  # residual_rigidity after each fit (issue 12, session 10; not in the thesis;
  # as in best.yaml, Doc 6.5 p.30 rigidity test #2): F cannot see the
  # mismatches along epipolar lines, and they bias the disparity offset below.
  # Session 10, with lm_cloud as the fit: town_nuisance wrong successes 26/19/17
  # -> 8/9/8, kitti-06 1.363 % (no offset) / 0.781 % (offset, no test) ->
  # 0.685 % (offset and test).
  - { name: residual_rigidity, options: { worst_only: false, test: mahalanobis, k_sigma: 2.0, robust_scale: true, min_inliers: 30 } }
motion_solvers:
  # The fit (issue 12, session 11; not in the thesis): ml's two-frame bundle
  # adjustment in pixels, which estimates the points with the motion (Schur
  # complement; started from its own covariance-weighted Schonemann fit), with
  # the online disparity offset and the a posteriori variance factor. The
  # thesis' LM (lm_cloud) keeps each frame's triangulated points fixed; at
  # highway speed their depth errors bias the fitted motion (errors in the
  # variables, docs/results.md "Session 10") and johansson was 2.7-3.7x best's
  # t_err there. disparity_offset_sigma 0.3 px (the prior of the offset at the
  # start of a run; ml's default 0.5): with 0.5 the second frame of the
  # handheld scenario piece (tests/presets/scenario_test.cpp, seed 2) took a
  # 12 % translation error from an offset fitted to two frames; kitti-06
  # 0.6533 -> 0.6542 %. Measured with scripts/scenarios.sh (300 frames; seed 1
  # of each scenario and the handheld piece were looked at, seeds 2-3 not),
  # lm_cloud (session 10) -> this:
  #   kitti-06 0.685 -> 0.654 %; highway s1-3 0.741/0.466/0.546 ->
  #   0.334/0.143/0.179 %; town 0.101/0.124/0.213 -> 0.152/0.066/0.065 %;
  #   town_nuisance 0.677/0.331/0.577 -> 0.620/0.534/0.689 %; rover
  #   0.168/0.168/0.131 -> 0.119/0.141/0.122 %; handheld 0.609/0.321/0.617 ->
  #   0.165/0.370/0.199 %; pipeline_benchmark 9.92 -> 10.68 ms per frame (one
  #   run, both on a loaded machine). lm_cloud then ml: the same t_err to 3
  #   digits at 12.8 ms.
  # The thesis' LM as session 10 left it (for comparison):
  #   - { name: lm_cloud, options: { mode: rotation_translation, weighting: expected_error_ray, residual: symmetric_reprojection, estimate_disparity_offset: true, step_tolerance: 1.0e-8, covariance_scaling: sandwich } }
  # and the thesis' own fit: lm_cloud residual "3d" without residual_rigidity
  # (kitti-06 1.076 %).
  # residual_factor_gain 2.5 (session 16, issue 16): the reported Sigma_M
  # takes max(1, 2.5 * cost / redundancy) instead of max(1, cost / redundancy)
  # (the fit's own covariance, which residual_rigidity subtracts, is kept, so
  # the trajectory is byte-identical). The a posteriori factor of these fits
  # is mostly below 1 at 0-5 DN (0.35-0.6 on average: with the floor of 1 off,
  # NEES 12-17 at every noise level), so the floor held Sigma_M fixed while the
  # errors grew with the noise. Mean
  # motion NEES (scripts/nees_matrix.sh, seed 1, drive / town / rover at
  # 0 / 2 / 5 DN) 4.74 / 5.26 / 6.90, 5.00 / 6.42 / 7.19, 4.52 / 5.28 / 6.72 ->
  # 4.74 / 4.74 / 4.81, 5.00 / 6.03 / 5.17, 4.52 / 5.27 / 5.63;
  # beyond 5 sigma 0.33 -> 0.00 % (town 5 DN).
  # The constant was chosen on best (seed 1); here it is a check (docs/results.md "Session 16").
  # residual_factor_gain 2.5 -> 2.2 (session 24, issue 16, as best.yaml; the
  # covariance only): seeds 1-3 x drive / town / rover x 0 / 2 / 5 DN (27
  # runs), mean motion NEES pooled per scenario 4.94 / 5.65 / 5.78 -> 5.55 /
  # 6.23 / 6.25, pooled over all 27 5.46 -> 6.01; runs in the band [5.61, 6.40]
  # 13 -> 9 of 27 (its drive runs move from 4.8-5.2 to 5.45-5.71, just under
  # the band's edge, town and rover up); beyond 5 sigma at most 0.33 %.
  # Chosen as for best (2.1 / 2.3 / 2.4 put 15 / 14 / 15 runs in the band, the
  # count is noise at the band's edges); docs/results.md "Session 24".
  # convergence_threshold 1e-4 (issue 17, session 19; default 1e-7): the
  # Gauss-Newton steps shrink ~10x per iteration (kitti-06: 1e-3, 2e-4, 1e-5,
  # 1e-6, 1e-8), so the fit ends one or two iterations earlier with the
  # motion changed by ~1e-6 (rad, or relative translation). ml 1.90 -> 1.41 ms
  # (best), 1.16 -> 0.86 (johansson) per kitti-06 frame; kitti-06 t_err best
  # 0.610287 -> 0.610274 %, johansson 0.645342 -> 0.645335 %; the 300-frame
  # battery (30 runs per preset, docs/results.md "Session 19"): t_err within
  # -0.017 / +0.014 points, mean change +0.001 (best) / -0.0003 (johansson),
  # wrong successes unchanged, two failed frames (town_nuisance seed 2) fewer.
  # residual_factor_floor 0.8 (issue 16, session 21; covariance only, every
  # trajectory byte-identical): the reported factor is max(0.8, 2.5 * cost /
  # redundancy), so the clean frames that fit well no longer report the
  # input covariances whole. Mean motion NEES (scripts/nees_matrix.sh, drive /
  # town / rover at 0 / 2 / 5 DN), seed 1: 4.74 / 4.95 / 4.81, 5.25 / 6.11 /
  # 5.56, 4.84 / 5.53 / 5.60 -> 5.34 / 4.95 / 4.81, 6.23 / 6.19 / 5.60, 6.00 /
  # 6.03 / 5.66 (in the band [5.61, 6.40]: 1 -> 5 of 9); seed 2 (not tuned on):
  # 4.54 / 4.83 / 4.81, 4.97 / 5.34 / 4.84, 4.66 / 5.56 / 5.70 -> 5.10 / 4.83 /
  # 4.81, 5.89 / 5.40 / 4.86, 5.81 / 6.15 / 5.76 (1 -> 4); beyond 5 sigma at
  # most 0.33 % (one frame). 0.7 put 6 of 9 in the band on seed 1; best keeps
  # 1 (its town seed 3 frame 147 would become a confident wrong success,
  # docs/results.md "Session 21").
  # disparity_offset_deadband 0.1 (session 23; as best.yaml, not tuned): the
  # no-offset prior while |running offset estimate| < 0.1 px (ml.h); kitti-06
  # byte-identical. Battery seeds 1-3, t_err %: town 0.173/0.031/0.054 ->
  # 0.068/0.048/0.049, town_nuisance 0.267/0.376/0.245 -> 0.193/0.356/0.241,
  # highway 0.270/0.130/0.190 -> 0.181/0.143/0.151, rover 0.082/0.194/0.104 ->
  # 0.079/0.176/0.079, handheld 0.184/0.236/0.275 -> 0.177/0.213/0.214.
  - { name: ml, options: { convergence_threshold: 1.0e-4, residual: reprojection, estimate_disparity_offset: true, disparity_offset_sigma: 0.3, disparity_offset_deadband: 0.1, covariance_scaling: residual, residual_factor_gain: 2.2, residual_factor_floor: 0.8 } }
# Frame-to-frame odometry as in the seeds: no back end (issue 13 refiner).
refiner: none
