# Experiment variant of configs/johansson.yaml (docs/experiments.md, scripts/experiments.sh):
# identical to the preset except the lm_cloud solver runs in mode "rotation"
# with weighting "expected_error".
#   rt = rotation_translation (6 parameters, his "Rotation and Translation" column)
#   t  = translation (rotation fixed to the frame prior when valid, else identity:
#        his "Translation" = known-rotation column; the simulator gives no prior)
#   r  = rotation (translation fixed to the prior's, else 0: his "Rotation" column)
#   none = his unweighted fit; ee = expected_error (1/(eps_prev^2+eps_curr^2), eq. 4.2)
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
  - { name: lm_cloud, options: { mode: rotation, weighting: expected_error, residual: "3d" } }
