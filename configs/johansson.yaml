# Johansson (LiU 2012) pipeline: adaptive-grid FAST + BRIEF in all four images,
# box-constrained matching in space and time, F verification (calibration F for
# left/right; RANSAC F over the four image pairs in time), Kanatani correction +
# SVD triangulation, LM fit with Euler angles. Thesis-faithful but for the
# issue-12 options marked below; since session 10 the LM fits pixels, not the
# 3-D clouds (lm_cloud residual below; the thesis' fit is residual "3d" with
# ransac_f alone: kitti-06 1.076 %).
# The fit is weighted by the thesis' own per-point accuracy: the expected depth
# error of eq. 3.8/4.2 ("we know how much each feature was corrected ... how
# exact each and every 3D-point is reconstructed", 4.2) applied along each
# point's viewing ray, the pixel error across it (lm_cloud.h
# expected_error_ray). The literal unweighted fit is weighting: none.
# Measured (session 2, docs/results.md): kitti-06 t_err / r_err
#   none 17.8 % / 0.162, expected_error (isotropic) 1.37 % / 0.059,
#   expected_error_ray 1.10 % / 0.016 deg/m.
pipeline:
  min_inliers: 8
  # One refit after residual_rigidity (below; session 10): 3 refits cost
  # +1.0 ms per kitti-06 frame for 0.6757 instead of 0.6846 % t_err.
  max_refits: 1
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
  name: fast_grid
  # detect_level -1 (auto, not in the thesis; issue 12): corners are found at
  # pyramid level 1 when the noise-corrected blur ratio says level 0 is
  # oversampled (3 px blur); sharp images stay at level 0, byte for byte
  # (kitti-06 and the clean scenarios unchanged). kitti-06 with 3 px blur +
  # 4 DN + 15 % gain: 2.86 -> 1.17 % (docs/results.md "Session 6").
  options: { grid_rows: 4, grid_cols: 8, target_per_cell: 25, descriptor: brief, detect_level: -1 }
stereo_matcher:
  name: brief_stereo
  # subpixel auto (not in the thesis; issue 12): only when the corners come from
  # pyramid level 1 (blur); sharp images: the thesis, byte for byte.
  options: { max_dy: 15, min_depth: 1.0, max_depth: 100.0, epipolar_threshold: 2.0, subpixel: auto }
tracker:
  # The box grows with the prediction's uncertainty (issue 12, not in the
  # thesis): at least the thesis' 50 px, 1 sigma of the predicted pixel.
  name: brief_temporal
  # refine auto (issue 12): the same, for the temporal matches.
  options: { box_sigma_multiplier: 1.0, refine: auto }
outlier_rejectors:
  - { name: ransac_f }
  # residual_rigidity after each fit (issue 12, session 10; not in the thesis;
  # as in best.yaml, Doc 6.5 p.30 rigidity test #2): F cannot see the
  # mismatches along epipolar lines, and they bias the disparity offset below.
  # Session 10, with the solver below: town_nuisance wrong successes 26/19/17
  # -> 8/9/8, kitti-06 1.363 % (no offset) / 0.781 % (offset, no test) ->
  # 0.685 % (offset and test).
  - { name: residual_rigidity, options: { worst_only: false, test: mahalanobis, k_sigma: 2.0, robust_scale: true, min_inliers: 30 } }
motion_solvers:
  # covariance_scaling sandwich (issue 16, session 8; not in the thesis): the
  # covariance is at least the classical s^2 (J^T J)^-1 and at least the
  # cluster-robust one of the points' gradients (lm_cloud.h). Town seed 1,
  # 2 DN: mean motion NEES 11.9 -> 6.5, beyond 5 sigma 3.0 -> 0.3 %, same
  # trajectory (t_err 0.368 % both).
  # residual symmetric_reprojection, estimate_disparity_offset (issue 12,
  # session 10; not in the thesis, which fits the 3-D clouds: residual "3d"):
  # the same LM on Euler angles and t, but each frame's pixels against the
  # other frame's moved point, weighted by the pixels' plus the moved point's
  # ray-shaped covariance (effective variance), with ml's online disparity
  # offset (KITTI: +0.34 px). step_tolerance 1e-8 (1e-12 gives the same
  # kitti-06 t_err at 1.2 ms more per frame). Measured (docs/results.md
  # "Session 10"; the residual and the test were chosen on town, town_nuisance,
  # highway, rover and handheld seed 1 and kitti-06, seeds 2-3 not tuned on):
  # kitti-06 1.076 -> 0.685 %; town s1-3 0.364/0.680/0.433 -> 0.101/0.124/
  # 0.213 %; town_nuisance 1.43/1.65/1.73 -> 0.68/0.33/0.58 %; highway s1-3
  # 1.48/1.06/1.18 -> 0.74/0.47/0.55 %; rover 0.38/0.30/0.36 -> 0.17/0.17/
  # 0.13 %; handheld 2.08/2.00/2.02 -> 0.61/0.32/0.62 %.
  # The thesis' fit: residual "3d" and no residual_rigidity (1.076 %).
  - { name: lm_cloud, options: { mode: rotation_translation, weighting: expected_error_ray, residual: symmetric_reprojection, estimate_disparity_offset: true, step_tolerance: 1.0e-8, covariance_scaling: sandwich } }
# Frame-to-frame odometry as in the seeds: no back end (issue 13 refiner).
refiner: none
