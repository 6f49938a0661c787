# jpl + ml covariance_scaling: residual, the "honest option" of issue 16: the
# faithful jpl.yaml reports Sigma_M from the input covariances alone (Doc 6.5
# p.29), which do not know the model error; this scales it by the fit's a
# posteriori variance factor when the residuals say the inputs were too small.
# The trajectory differs a little (the covariance feeds the prediction spread and
# the plausibility gate): t_err within -0.001..+0.010 points on the 9 runs of
# docs/results.md "Session 6" part 6 (scripts/nees_matrix.sh), where mean motion
# NEES goes from 81-266 to 11-19.
pipeline:
  min_inliers: 8
  max_refits: 3
  fallback: constant_velocity
  prediction: constant_velocity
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
  # covariance_scaling residual: Sigma_M times the a posteriori variance factor when the
  # residuals exceed the input covariances (ml.h); the only change from jpl.yaml.
  - { name: ml, options: { residual: "3d", covariance_scaling: residual } }
refiner: none
