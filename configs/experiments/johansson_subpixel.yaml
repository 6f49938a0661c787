# johansson + brief_stereo subpixel (not in the thesis; issue 12): the right
# position of every stereo match is re-measured against the left by a
# zero-mean SSD patch search and a parabola (brief_stereo.h), so the disparity
# is no longer on the pixel grid. Measured (session 6, docs/results.md), seed 1,
# 300 frames, vo_run's default segment lengths, johansson -> this file:
#   town 0.270 -> 0.146 %, highway 1.498 -> 1.541 %, rover 0.824 -> 0.470 %,
#   handheld 3.993 -> 1.008 %; kitti-06 (5-50 m) 1.076 -> 0.874 %.
# Not in johansson.yaml (the thesis preset) and not in best.yaml: with best's
# reprojection ML it is worse (kitti-06 0.625 -> 0.722 %, handheld 1.40 -> 1.97 %).
pipeline:
  min_inliers: 8
  fallback: constant_velocity
  prediction: constant_velocity
detector:
  name: fast_grid
  options: { grid_rows: 4, grid_cols: 8, target_per_cell: 25, descriptor: brief, detect_level: -1 }
stereo_matcher:
  name: brief_stereo
  options: { max_dy: 15, min_depth: 1.0, max_depth: 100.0, epipolar_threshold: 2.0, subpixel: patch, subpixel_window: 11, subpixel_search: 3 }
tracker:
  # The box grows with the prediction's uncertainty (issue 12, not in the
  # thesis): at least the thesis' 50 px, 1 sigma of the predicted pixel.
  name: brief_temporal
  options: { box_sigma_multiplier: 1.0 }
outlier_rejectors:
  - { name: ransac_f }
motion_solvers:
  - { name: lm_cloud, options: { mode: rotation_translation, weighting: expected_error_ray, residual: "3d" } }
# Frame-to-frame odometry as in the seeds: no back end (issue 13 refiner).
refiner: none
