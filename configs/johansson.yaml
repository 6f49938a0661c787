# Johansson (LiU 2012) pipeline, thesis-faithful: adaptive-grid FAST + BRIEF in
# all four images, box-constrained matching in space and time, F verification
# (calibration F for left/right; RANSAC F over the four image pairs in time),
# Kanatani correction + SVD triangulation, LM point-cloud fit with Euler angles.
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
motion_solvers:
  # covariance_scaling sandwich (issue 16, session 8; not in the thesis): the
  # covariance is at least the classical s^2 (J^T J)^-1 and at least the
  # cluster-robust one of the points' gradients (lm_cloud.h). Town seed 1,
  # 2 DN: mean motion NEES 11.9 -> 6.5, beyond 5 sigma 3.0 -> 0.3 %, same
  # trajectory (t_err 0.368 % both).
  - { name: lm_cloud, options: { mode: rotation_translation, weighting: expected_error_ray, residual: "3d", covariance_scaling: sandwich } }
# Frame-to-frame odometry as in the seeds: no back end (issue 13 refiner).
refiner: none
