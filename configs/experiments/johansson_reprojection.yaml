# johansson with lm_cloud's reprojection residual instead of the thesis' 3-D one
# (session 6, issue 12). Measured (docs/results.md "Session 6", nothing tuned):
#   town seed 1, 300 frames, segments 100-400 m:  0.395 -> 0.086 % (best 0.350, jpl 0.076)
#   town_nuisance seed 1:                         2.79 -> 1.51 %, worst rotation 3.41 -> 1.00 deg
#   kitti-06 (5-50 m):                            1.076 -> 1.769 %  (worse: KITTI's disparity
#     offset, which best's ml estimates online and lm_cloud does not)
# Not in johansson.yaml: the thesis fits 3-D points, and KITTI gets worse.
pipeline:
  min_inliers: 8
  fallback: constant_velocity
  prediction: constant_velocity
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
  - { name: lm_cloud, options: { mode: rotation_translation, weighting: expected_error_ray, residual: reprojection } }
refiner: none
