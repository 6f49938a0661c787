# best: the measured-best combination of the two lineages (issue 7).
# Full numbers and commands: docs/results.md. Each choice was measured one at a
# time on kitti-06-000-050 (segments 5..50 m: t_err / r_err deg/m / est-gt path
# ratio / ms per frame as printed by vo_run on the loaded 2-core machine), and
# checked on kitti-raw-0926-0001 (0 failed frames) and the synthetic drive.
#
#   Johansson front end + rigidity + schonemann->ml(3d) (start)   1.10 % / 0.0141 / 1.009 / 7
#   + target_per_cell 40 (+ model_refinement)                     0.92 % / 0.0147 / 1.007 / 14
#   ml residual reprojection (QR Schur complement fix)            1.29 % / 0.0137 / 1.011 / 20
#   + estimate_disparity_offset (delta -> +0.35 px on KITTI 06)   0.63 % / 0.0139 / 1.000 / 21
#   model_refinement off (no effect on pixel residuals)           0.62 % / 0.0143 / 1.000 / 21
#   + residual_rigidity after the fit (session 8, see below)     0.61 % / 0.0138 / - / 19
#     (synthetic town 0.36 -> 0.15 %, mean motion NEES 18 -> 5.9: docs/results.md)
# Why: every front end overestimated the path by ~0.9 % on KITTI (1.000 on the
# exact-calibration synthetic drive) and the excess grew with max_depth: the
# signature of a constant disparity offset (far points are stretched most).
# The reprojection ML estimates it online from the images alone (no ground
# truth; on the synthetic drive it stays at ~0 px, see docs/results.md).
# Tried and NOT taken (one change each, 3d ML base): residual_rigidity 0.98 %;
# max_track_age 10 0.98 %; 6x12 grid x 20 0.93 % (18 ms); target 60 0.89 % (34 ms);
# max_depth 200 0.93 %; rigidity max_partners 50 0.91 %; JPL correlation stereo +
# tracking on FAST corners (fast_grid descriptor none + pyramid_correlation [1,0] +
# predicted_correlation refine none) 1.07 % at 100-150 ms; target 25 with the final
# solver 0.68 % (13 ms, less margin to the 0.7 % target).
pipeline:
  min_inliers: 8
  max_refits: 3
  # refit_guard (issue 12, session 18; not in the seeds): a refit after the
  # post-fit rejection that left the previous fit's 95 % region while its
  # covariance determinant grew more than e^5-fold is undone (pipeline.h). The
  # one runaway seen: town_nuisance seed 3 rendered at supersample 2, frame 138,
  # 164 -> 104 -> 81 -> 60 inliers and 6 -> 158 mm lateral (118 % of the step,
  # 5.4 sigma) -> kept at 164 inliers, 11 mm. The 15 runs of the 300-frame
  # battery (seeds 1-3) and kitti-06: byte-identical (it never fires there).
  refit_guard: 5
  fallback: constant_velocity
  prediction: constant_velocity
  # Model refinement (Doc 6.5 p.30-31) helps the 3-D residual (1.10 -> 0.97 %)
  # but the reprojection ML reads pixels, not the fused point: 0.63 % with, 0.62 % without.
  model_refinement: false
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
  # world_scale_sigma (issue 16, session 9; not in the seeds): covariance_world
  # also carries one relative scale error shared by the whole run (a rig's
  # baseline/focal calibration, the disparity offset's error, a one-signed
  # depth bias), which does not average out along the chain. Without it, 20
  # seeds of drive at 2 DN gave a mean world NEES of 28-33 at frames 100-300
  # while each run's motion NEES was 5.2-6.0 (the along-track error 5-10
  # sigma). 0.001 chosen on seeds 1-10 (0.0005 / 0.001 / 0.0015: 8.9-11.0 /
  # 6.7-7.2 / 5.7-6.9); seeds 11-20 and the other scenarios were not tuned on
  # (docs/results.md "Session 9").
  world_scale_sigma: 0.001
detector:
  # Johansson 2.4/3.4.1 adaptive-grid FAST + BRIEF (3.5.1). 4x8 grid as in
  # johansson.yaml; 40 per cell (80 kept) instead of 25: ~270 instead of ~175
  # inliers per frame (0.68 -> 0.62 % with the final solver) for ~+7 ms.
  name: fast_grid
  # detect_level -1: level 1 under heavy blur (fast_grid.h; sharp images stay
  # at level 0 byte for byte). kitti-06 3 px blur + 4 DN + 15 % gain: 3.71 %
  # and 11 failed frames -> 1.75 %, 0 failed (docs/results.md "Session 6").
  # settle_first_frame (not in the thesis; issue 12): starved cells of the first
  # frame lower their threshold until filled, instead of one step per frame
  # (town_nuisance started with 19-44 corners). docs/results.md "Session 15".
  options: { grid_rows: 4, grid_cols: 8, target_per_cell: 40, max_per_cell: 80, descriptor: brief, detect_level: -1, settle_first_frame: true }
stereo_matcher:
  # Johansson 3.6-3.8 (box + ratio + left-right + calibrated-F check, Kanatani
  # correction, DLT). max_depth 100 m as in johansson.yaml.
  name: brief_stereo
  # subpixel auto: when the corners come from pyramid level 1 (blur), the right
  # position is re-measured by a 15x15 patch (issue 12; sharp images: the
  # thesis, byte for byte).
  # triangulation inhomogeneous (issue 17, not in the thesis): the corrected
  # pair's DLT rows solved with w = 1, the same point as the thesis' SVD
  # (relative difference <= 4e-11 on rectified pairs), brief_stereo 3.07 ->
  # 2.26 ms per kitti-06 frame; kitti-06 t_err equal to 9 digits.
  # subpixel_window / refine_window 19 (session 22, issue 12; default 15, both
  # together: one at a time was tried in session 17): the re-measuring patches,
  # here and in the tracker, 19x19. Under 3 px blur a 15x15 patch holds too
  # little gradient for its 4 DN noise. town_nuisance wrong successes /
  # mean t_err: seeds 1-3 10 -> 6 (t_err 0.421 -> 0.346 %), seeds 4-9
  # 13 -> 8 (0.392 -> 0.285 %), seeds 10-15 (not tuned on) 24 -> 17, confident
  # 1 -> 0 (0.394 -> 0.339 %). Tried 17 / 21 / 23 / 27 on seeds 1-3 (21: 2,
  # 23: 7, 27: 5 wrong) and 17 / 21 on seeds 1-9 (21 wrong, 10 with one 0.84
  # deg confident one). The tracker's window is also sharp slow frames'
  # Lucas-Kanade: town seed 3 frame 147 (wrong since session 15) passes, town
  # seeds 4-6 and highway within 0.001 points, rover 0.090/0.133/0.122/0.060/
  # 0.104/0.071 -> 0.094/0.152/0.129/0.061/0.115/0.081 % (seeds 1-6, worse),
  # handheld 0.169/0.255/0.330/0.487/0.829/0.208 -> 0.161/0.257/0.334/0.489/
  # 0.899/0.206 %; kitti-06 byte-identical (never blurred, never that slow).
  options: { max_dy: 15, min_depth: 1.0, max_depth: 100.0, epipolar_threshold: 2.0, subpixel: auto, subpixel_window: 19, triangulation: inhomogeneous }
tracker:
  # Johansson 3.6 four-image BRIEF matching; box centred on the constant-velocity
  # prediction (use_prediction default); the box grows to 1 sigma of the
  # predicted pixel when that exceeds 50 px (issue 12 acquisition).
  name: brief_temporal
  # refine auto: on blurred frames (level-1 corners) each match's current
  # position is re-measured from the previous feature's 15x15 patch.
  # slow_refine lk (issue 12, not in the thesis): on sharp frames predicted to
  # move under 5 cm (the wrong-success rule's floor) by Lucas-Kanade instead;
  # town seed 3's stop: 4 confident wrong successes -> 0 (docs/results.md
  # "Session 15"); kitti-06 never that slow: byte-identical.
  # refine_right slow (issue 12, session 17; not in the thesis): on those slow
  # steps (sharp or blurred) the right observation is re-found from the
  # previous right patch too, so the current disparity is the previous one plus
  # a measured change rather than a second integer stereo match: 300 frames,
  # seeds 1-3, t_err town 0.139/0.062/0.082 -> 0.132/0.057/0.081, handheld
  # 0.306/0.358/0.321 -> 0.169/0.251/0.319, rover 0.087/0.150/0.137 ->
  # 0.090/0.133/0.122, highway and kitti-06 byte-identical; wrong successes
  # town 0/0/2 -> 0/0/1, town_nuisance 3/4/6 -> 2/3/5 ("all", every refined
  # frame: town_nuisance seed 3 0.302 -> 0.549 %, not used).
  options: { box_sigma_multiplier: 1.0, refine: auto, slow_refine: lk, refine_right: slow, refine_window: 19 }
outlier_rejectors:
  # Johansson 3.7.2 RANSAC-F over the four image pairs, then JPL rigidity test #1
  # (Doc 6.5 p.24) on the 3-D points (F cannot see mismatches along epipolar lines).
  - { name: ransac_f }
  - rigidity
  # After each fit (session 8, issue 16; Doc 6.5 p.30 rigidity test #2 with a
  # Mahalanobis test at 2 sigma, all bad points at once, and K scaled by the
  # frame's own median score when that is above the Gaussian's). F and the
  # rigidity test keep ~7 % of the matches whose error is 1.5-5 px (a FAST
  # corner found a pixel or two off, a T-junction at a depth edge, whose
  # "point" moves with the view): on clean town seed 1 they made best's motion
  # errors 2.5x its covariance (NEES 18) and biased the disparity offset to
  # -0.1 px (truth 0). With the test: town 0.36 -> 0.15 %, NEES 18 -> 5.9;
  # kitti-06 0.625 -> 0.610 %. Tuned on town seed 1 (k 1.5 / 2 / 2.5 / 3,
  # docs/results.md "Session 8"). min_inliers 30: a frame with fewer points
  # cannot judge its own scatter; without it the 15 px blurred frame of
  # StreamFaults.MotionBlur was trimmed from 33 to 21 points and 2 deg off.
  - { name: residual_rigidity, options: { worst_only: false, test: mahalanobis, k_sigma: 2.0, robust_scale: true, min_inliers: 30 } }
motion_solvers:
  # JPL Doc 6.5 p.27 weighted SVD seed, then ML as a two-frame bundle adjustment
  # in pixels (the "reprojection refinement"; unbiased where the 3-D residual is
  # not: synthetic drive 0.07 % vs 0.19 % t_err), with the online disparity-offset
  # self-calibration (ml.h; prior 0 +- 0.5 px, running sigma floor 0.01 px:
  # session 16, the 0.02 floor let the estimate wander (synthetic town seed 1,
  # no offset in the world: -0.03 px, +0.15 % scale); 0.01 changed town
  # 0.154 / 0.069 / 0.086 -> 0.139 / 0.062 / 0.082 % and highway 0.217 / 0.134 /
  # 0.199 -> 0.195 / 0.119 / 0.195 % (seeds 1-3), kitti-06 0.6102 -> 0.6103 %;
  # rover, handheld, town_nuisance byte-identical (their sigma stays above
  # 0.02). Chosen on town; the others are checks. 0.005 = 0.01 there.),
  # and Sigma_M scaled by the a posteriori variance factor when the residuals
  # exceed the input covariances (ml.h covariance_scaling; same trajectory).
  # The SVD fit only seeds ml, which checks observability on its own, sharper
  # covariance: without the seed's limits (0 = off) a refit with ~50 blurred
  # points no longer fails on the seed's 1 m translation sigma (town_nuisance
  # seed 1: 14 failed frames -> 0).
  - { name: schonemann, options: { weighting: covariance, max_rotation_sigma: 0, max_translation_sigma: 0 } }
  # residual_factor_gain 2.5 (session 16, issue 16): the reported Sigma_M
  # takes max(1, 2.5 * cost / redundancy) instead of max(1, cost / redundancy)
  # (the fit's own covariance, which residual_rigidity subtracts, is kept, so
  # the trajectory is byte-identical). The a posteriori factor of these fits
  # is mostly below 1 at 0-5 DN (0.35-0.6 on average: with the floor of 1 off,
  # NEES 12-17 at every noise level), so the floor held Sigma_M fixed while the
  # errors grew with the noise. Mean
  # motion NEES (scripts/nees_matrix.sh, seed 1, drive / town / rover at
  # 0 / 2 / 5 DN) 5.02 / 5.56 / 7.43, 5.03 / 6.81 / 8.02, 4.95 / 5.53 / 7.59 ->
  # 5.01 / 4.94 / 5.15, 5.03 / 6.35 / 5.79, 4.95 / 5.52 / 6.69;
  # beyond 5 sigma 0.33 -> 0.00 % (town 5 DN).
  # Chosen on best, seed 1 (2.5 ~ the floor-off NEES / 6); seed 2 and
  # johansson are checks (docs/results.md "Session 16").
  # residual_factor_floor 0.8 (session 22, as johansson since session 21):
  # the reported factor max(0.8, 2.5 * cost / redundancy), trajectories
  # byte-identical. Session 21 kept 1 because town seed 3 frame 147 (5.2 mm at
  # the stop's settling pitch) became a confident wrong success; with the 19 px
  # patches above it is no wrong success at all. scripts/nees_matrix.sh
  # (300 frames, band [5.61, 6.40], drive / town / rover at 0 / 2 / 5 DN):
  # seed 1 4.97/4.94/5.16, 5.18/6.50/5.75, 4.84/5.38/6.36 -> 5.59/4.95/5.16,
  # 6.18/6.62/5.77, 6.03/5.93/6.44 (in band 2 -> 4); seed 2 (not tuned on)
  # 4.51/4.92/4.98, 4.94/5.14/4.87, 4.51/5.08/6.31 -> 5.09/4.93/4.98,
  # 5.88/5.21/4.88, 5.63/5.66/6.39 (1 -> 4); beyond 5 sigma <= 0.33 %. Battery
  # seeds 1-3 and town_nuisance seeds 4-15: no confident wrong success (the
  # largest Mahalanobis distance of a wrong one 42, limit 44). World NEES, 20
  # drive seeds, frames 100/200/300: 0 DN 5.12/5.72/4.94, 2 DN 4.85/5.91/5.79
  # (band 4.58-7.61).
  # residual_factor_gain 2.5 -> 2.2 (session 24, issue 16; covariance only,
  # every trajectory byte-identical): over seeds 1-3 x drive / town / rover x
  # 0 / 2 / 5 DN (27 runs of 300 frames) the mean motion NEES pooled per
  # scenario was 5.12 / 5.66 / 5.84 (drive below the band [5.61, 6.40] on
  # all 9 of its runs); with 2.2 it is 5.75 / 6.23 / 6.31, runs in the band
  # 13 -> 16 of 27, beyond 5 sigma at most 1.00 % (town 0 DN seed 3, as with
  # 2.5: the stop's aliasing). Chosen on those runs from 2.0-2.5 in steps of
  # 0.1 (floors 0.6 / 0.7 / 0.8) as the gain whose pooled mean over all 27 is
  # nearest 6 (6.10); held out, seeds 4-6 at 2 DN: 3 -> 5 of 9 in the band.
  # Computed from each frame's a posteriori factor (a throwaway stderr probe)
  # and checked by rerunning; docs/results.md "Session 24".
  # convergence_threshold 1e-4 (issue 17, session 19; default 1e-7): the
  # Gauss-Newton steps shrink ~10x per iteration (kitti-06: 1e-3, 2e-4, 1e-5,
  # 1e-6, 1e-8), so the fit ends one or two iterations earlier with the
  # motion changed by ~1e-6 (rad, or relative translation). ml 1.90 -> 1.41 ms
  # (best), 1.16 -> 0.86 (johansson) per kitti-06 frame; kitti-06 t_err best
  # 0.610287 -> 0.610274 %, johansson 0.645342 -> 0.645335 %; the 300-frame
  # battery (30 runs per preset, docs/results.md "Session 19"): t_err within
  # -0.017 / +0.014 points, mean change +0.001 (best) / -0.0003 (johansson),
  # wrong successes unchanged, two failed frames (town_nuisance seed 2) fewer.
  # disparity_offset_deadband 0.1 (session 23, issues 12/13/16; not in the
  # seeds): while |running offset estimate| < 0.1 px the frame's fit gets the
  # no-offset prior (ml.h). On the synthetic worlds (no offset) the estimate
  # settled at -0.025 px (sigma 0.012) on structure-dependent disparity
  # errors and turned them into scale; KITTI's +0.35 px leaves the band on
  # frame 1 (kitti-06 byte-identical). 0.1 from session 20's wander of the
  # estimate on town (+-0.1 px), not tuned. 300-frame battery seeds 1-3, t_err %:
  # town 0.129/0.058/0.081 -> 0.061/0.053/0.073, town_nuisance
  # 0.401/0.312/0.325 -> 0.258/0.306/0.337, highway 0.209/0.119/0.193 ->
  # 0.154/0.128/0.158, rover 0.094/0.152/0.129 -> 0.098/0.141/0.096, handheld
  # 0.161/0.257/0.334 -> 0.158/0.222/0.208 (docs/results.md "Session 23").
  - { name: ml, options: { convergence_threshold: 1.0e-4, residual: reprojection, estimate_disparity_offset: true, disparity_offset_min_sigma: 0.01, disparity_offset_deadband: 0.1, covariance_scaling: residual, residual_factor_gain: 2.2, residual_factor_floor: 0.8 } }
