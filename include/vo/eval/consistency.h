// Copyright (c) 2026 The vo authors. BSD-3-Clause.
//
// Is a reported covariance honest? (issue 16.) For each frame with a usable
// covariance: the error delta of the estimate against the ground truth
// (types.h convention: T_true = T_est Exp(delta)), its NEES
// delta^T Sigma^-1 delta, and per axis |delta_k| / sigma_k. A calibrated
// Gaussian gives a mean NEES of 6 (the 95 % band of the mean from chi2(6N)),
// 0.27 % of frames beyond 3 sigma and 0.00006 % beyond 5 sigma on one axis.
// * motion: delta of T_prev_curr (covariance.txt);
// * world: delta of T_world_curr (covariance_world.txt), whose errors are
//   correlated along the run (no band is claimed for their mean).
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "vo/io/covariance.h"
#include "vo/status.h"
#include "vo/types.h"

namespace vo {
namespace eval {

struct CovarianceConsistency {
  int frames = 0;   ///< frames evaluated
  int skipped = 0;  ///< frames not evaluated: masked out, covariance not finite or not positive definite
  std::vector<int> frame;         ///< evaluated frame numbers (0-based line of the trajectory)
  std::vector<Vector6d> error;    ///< delta per evaluated frame
  std::vector<Vector6d> sigma;    ///< sqrt(diag Sigma) per evaluated frame
  std::vector<double> nees;       ///< per evaluated frame
  double mean_nees = 0.0;
  double lower95 = 0.0, upper95 = 0.0;  ///< chi2_{0.025, 0.975}(6N) / N
  std::array<double, 6> beyond3_pct{};  ///< share of frames with |delta_k| > 3 sigma_k, per axis
  std::array<double, 6> beyond5_pct{};
  double any_axis_beyond3_pct = 0.0;    ///< frames beyond 3 sigma on at least one axis
  double any_axis_beyond5_pct = 0.0;
  /// Per axis, the mean of (delta_k / sigma_k)^2: 1 for a calibrated axis. It
  /// shows a covariance of the wrong shape whose mean NEES still looks right
  /// (one axis too small, another too large; session 26).
  std::array<double, 6> axis_mean_z2{};
};

enum class CovarianceOf { kMotion, kWorld };

/// gt, est: T_world_cam per frame (same frames). covariance: per frame, of
/// T_prev_curr (kMotion; frame 0 is never evaluated) or of T_world_cam
/// (kWorld). use (may be empty): per frame, false = skip (e.g. failed frames).
/// Errors: size mismatches, nothing evaluated.
StatusOr<CovarianceConsistency> CheckCovariances(const std::vector<Eigen::Isometry3d>& gt,
                                                 const std::vector<Eigen::Isometry3d>& est,
                                                 const std::vector<Matrix6d>& covariance,
                                                 CovarianceOf of,
                                                 const std::vector<bool>& use = {});

/// The back end's window covariances (vo_run's covariance_window.txt; issue
/// 13): each line's refined T_reference_curr against gt[reference]^-1 gt[row],
/// under its covariance. use (may be empty): per trajectory row, false = skip.
/// Errors: a row outside gt, nothing evaluated.
StatusOr<CovarianceConsistency> CheckWindowCovariances(const std::vector<Eigen::Isometry3d>& gt,
                                                       const WindowCovarianceFile& window,
                                                       const std::vector<bool>& use = {});

/// A JSON object: frames, skipped, mean_nees, lower95, upper95,
/// beyond_3sigma_pct [6], beyond_5sigma_pct [6], any_axis_beyond_3sigma_pct,
/// any_axis_beyond_5sigma_pct, axis_mean_z2 [6]; with nees_at_frames (every 100th evaluated
/// frame number -> NEES) when `with_nees_at` is true.
std::string ConsistencyToJson(const CovarianceConsistency& c, bool with_nees_at = false);

/// The files of a vo_run output folder the checks read.
struct CovarianceFiles {
  std::string motion;  ///< covariance.txt
  std::string world;   ///< covariance_world.txt
  std::string stats;   ///< stats.csv: only its success frames are checked
  std::string window;  ///< covariance_window.txt (a back end's; issue 13)
};
/// `given`'s non-empty paths, and for the empty ones covariance.txt,
/// covariance_world.txt, stats.csv and covariance_window.txt in est_path's
/// folder when they exist.
CovarianceFiles FindCovarianceFiles(const std::string& est_path, const CovarianceFiles& given = {});

struct CovarianceReport {
  /// JSON members to add to vo_eval's object: ', "motion_covariance": {...}',
  /// ', "world_covariance": {...}' and ', "window_covariance": {...}' for
  /// the files given; "" when none.
  std::string json_members;
  std::string text;  ///< one summary line per file
};
/// Checks the files given (empty paths are skipped) against gt/est (T_world_cam,
/// one per line of the files). With plot_dir, a motion covariance is also
/// drawn to plot_dir/errors_sigma.png. Errors name the file (and line).
StatusOr<CovarianceReport> CheckCovarianceFiles(const std::vector<Eigen::Isometry3d>& gt,
                                                const std::vector<Eigen::Isometry3d>& est,
                                                const CovarianceFiles& files,
                                                const std::string& plot_dir = "");

/// A JSON object's text with `members` (", \"key\": value ...") added before its end.
std::string AddJsonMembers(const std::string& object, const std::string& members);

/// PNG: one panel per axis (rx ry rz in deg, tx ty tz in m) of the error per
/// evaluated frame with its +-3 sigma envelope. Errors name the file.
Status PlotErrorsWithSigma(const std::string& png_path, const CovarianceConsistency& c);

}  // namespace eval
}  // namespace vo
