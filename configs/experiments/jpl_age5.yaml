# Experiment variant of configs/jpl.yaml for issue 5 (docs/experiments.md):
# identical to the preset except pipeline.model_refinement = false and
# pipeline.max_track_age = 5 (0 = tracks never expire).
pipeline:
  min_inliers: 8
  max_refits: 3
  fallback: constant_velocity
  prediction: constant_velocity
  model_refinement: false
  max_track_age: 5
detector:
  name: forstner
  options: { grid_rows: 10, grid_cols: 10, max_features: 200 }
stereo_matcher:
  name: pyramid_correlation
  options: { levels: [ 1, 0 ] }
tracker:
  name: predicted_correlation
  options: { refine: homography }
outlier_rejectors:
  - rigidity
  - residual_rigidity
motion_solvers:
  - { name: schonemann, options: { weighting: covariance } }
  - { name: ml, options: { residual: "3d" } }
