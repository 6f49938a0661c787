# Johansson (LiU 2012) pipeline, thesis-faithful: adaptive-grid FAST + BRIEF in
# all four images, box-constrained matching in space and time, F verification
# (calibration F for left/right; RANSAC F over the four image pairs in time),
# Kanatani correction + SVD triangulation, LM point-cloud fit with Euler angles.
pipeline:
  min_inliers: 8
  fallback: constant_velocity
  prediction: constant_velocity
detector:
  name: fast_grid
  options: { grid_rows: 4, grid_cols: 8, target_per_cell: 25, descriptor: brief }
stereo_matcher:
  name: brief_stereo
  options: { max_dy: 15, min_depth: 1.0, max_depth: 100.0, epipolar_threshold: 2.0 }
tracker:
  name: brief_temporal
outlier_rejectors:
  - { name: ransac_f }
motion_solvers:
  - { name: lm_cloud, options: { mode: rotation_translation, weighting: expected_error, residual: "3d" } }
