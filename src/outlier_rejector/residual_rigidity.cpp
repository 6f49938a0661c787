// Copyright (c) 2026 The vo authors. BSD-3-Clause.
//
// Rigidity test #2 (Doc 6.5 p.30; Matthies thesis p.159, re-derived: the
// residual of a least-squares fit has covariance C - J Sigma_M J^T to first
// order, C = Sigma_Q + R Sigma_P R^T).
#include "vo/outlier_rejector/residual_rigidity.h"

#include <algorithm>
#include <cmath>
#include <vector>

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>

#include "vo/geometry/so3.h"
#include "vo/motion_solver.h"

#include "geometry/stereo_projection.h"

namespace vo {
namespace internal {
namespace {

// A point's error e and its covariance C in the test's space. In 3-D (Doc
// 6.5 p.30) e = Q - R P - T with C = Sigma_Q + R Sigma_P R^T. In the image
// (not in the seeds, session 25) the same error as (uL, vL, uR) pixels: Q's
// projection minus that of X = R P + T. Depth is 1 / disparity, so a
// Gaussian pixel error is a skewed 3-D one (the far tail longer, more so for
// the farther P of a forward step) and a 3-D test removes more of one side of
// the scale error than of the other. Each covariance is carried to pixels
// with the projection's Jacobian at its own point; Jx (at X) also carries the
// fit's share.
struct PointError {
  Eigen::Vector3d e;
  Eigen::Matrix3d C;
  bool in_image = false;
  Eigen::Matrix3d Jx;  ///< d (uL, vL, uR) / d X, set when in_image
};

PointError ErrorOf(const StereoFeature& P, const StereoFeature& Q, const Eigen::Vector3d& X,
                   const Eigen::Matrix3d& R, bool in_image, const StereoCamera* camera) {
  PointError pe;
  if (!in_image) {
    pe.e = Q.p_cam - X;  // Doc 6.5 p.30: Q - R P - T
    pe.C = Q.covariance + R * P.covariance * R.transpose();
    return pe;
  }
  pe.in_image = true;
  pe.Jx = StereoProjectJacobian(*camera, X).topRows<3>();
  const Eigen::Matrix3d Jq = StereoProjectJacobian(*camera, Q.p_cam).topRows<3>();
  pe.e = StereoProject(*camera, Q.p_cam).head<3>() - StereoProject(*camera, X).head<3>();
  pe.C = Jq * Q.covariance * Jq.transpose() +
         pe.Jx * R * P.covariance * R.transpose() * pe.Jx.transpose();
  return pe;
}

class ResidualRigidityRejector final : public OutlierRejector {
 public:
  explicit ResidualRigidityRejector(const ResidualRigidityOptions& options) : options_(options) {}
  std::string name() const override { return "residual_rigidity"; }
  void WriteOptions(cv::FileStorage* fs) const override { vo::WriteOptions(options_, fs); }
  RejectorPhase phase() const override { return RejectorPhase::kAfterFit; }

 private:
  Status DoReject(const RejectionInput& input, std::vector<std::uint8_t>* inlier) override;
  ResidualRigidityOptions options_;
};

Status ResidualRigidityRejector::DoReject(const RejectionInput& input,
                                          std::vector<std::uint8_t>* inlier) {
  const MotionEstimate& motion = *input.motion;
  if (!motion.success || !motion.T_prev_curr.matrix().allFinite()) return OkStatus();
  const Eigen::Isometry3d T_curr_prev = motion.T_prev_curr.inverse();
  const Eigen::Matrix3d R = T_curr_prev.linear();
  const bool subtract = options_.subtract_motion && motion.covariance_valid &&
                        motion.covariance.allFinite() &&
                        motion.covariance_calibration > 0.0 &&
                        std::isfinite(motion.covariance_calibration);
  // The fit's own covariance: a calibration gain on the reported one is not
  // part of the residuals' statistics (MotionEstimate::covariance_calibration).
  const Matrix6d fit_covariance = motion.covariance / motion.covariance_calibration;
  const auto& prev = *input.prev;
  const auto& curr = *input.curr;
  int alive = 0;
  for (std::uint8_t f : *inlier) alive += f ? 1 : 0;

  const bool image = options_.space == "image" && input.camera != nullptr;
  const StereoCamera* camera = input.camera;

  std::vector<std::pair<double, int>> scored;  // (score, index) of every judged point
  for (std::size_t i = 0; i < prev.size(); ++i) {
    if (!(*inlier)[i]) continue;
    const StereoFeature& P = prev[i];
    const StereoFeature& Q = curr[i];
    if (!P.p_cam.allFinite() || !Q.p_cam.allFinite() || !P.covariance.allFinite() ||
        !Q.covariance.allFinite()) {
      (*inlier)[i] = 0;
      --alive;
      continue;
    }
    const Eigen::Vector3d X = T_curr_prev * P.p_cam;  // R P + T
    const PointError pe = ErrorOf(P, Q, X, R, image && X.z() > 0.0 && Q.p_cam.z() > 0.0, camera);
    const Eigen::Vector3d& e = pe.e;
    const Eigen::Matrix3d& C = pe.C;
    Eigen::LLT<Eigen::Matrix3d> llt(C);
    if (llt.info() != Eigen::Success) {
      (*inlier)[i] = 0;
      --alive;
      continue;
    }
    Eigen::Matrix3d Cr = C;
    if (subtract) {
      // de/d delta for T_prev_curr_true = T_prev_curr Exp(delta):
      // T_curr_prev_true P ~ X + [X]x phi - rho, so the 3-D error changes by
      // -[X]x phi + rho (in pixels: that change through the projection).
      Eigen::Matrix<double, 3, 6> J;
      J.leftCols<3>() = -Skew(X);
      J.rightCols<3>().setIdentity();
      if (pe.in_image) J = pe.Jx * J;
      const Eigen::Matrix3d M = J * fit_covariance * J.transpose();
      // Clamp in the metric of C: eigenvalues of L^-1 (C - M) L^-T >= fraction.
      const Eigen::Matrix3d L = llt.matrixL();
      const Eigen::Matrix3d Li = L.inverse();
      Eigen::Matrix3d N = Eigen::Matrix3d::Identity() - Li * M * Li.transpose();
      N = 0.5 * (N + N.transpose());
      // When every eigenvalue is above the fraction (N - fraction I positive
      // definite: the common case, the fit's share of a residual is small)
      // the clamp changes nothing and L N L^T is C - M itself: the
      // eigen-decomposition is skipped (issue 17, session 19).
      const Eigen::Matrix3d shifted =
          N - options_.min_variance_fraction * Eigen::Matrix3d::Identity();
      if (Eigen::LLT<Eigen::Matrix3d>(shifted).info() == Eigen::Success) {
        Cr = C - M;
      } else {
        Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(N);
        const Eigen::Vector3d ev = es.eigenvalues().cwiseMax(options_.min_variance_fraction);
        Cr = L * es.eigenvectors() * ev.asDiagonal() * es.eigenvectors().transpose() *
             L.transpose();
      }
    }
    double s = 0.0;
    if (options_.test == "per_axis") {
      for (int k = 0; k < 3; ++k) s = std::max(s, std::abs(e(k)) / std::sqrt(Cr(k, k)));
    } else {
      s = std::sqrt(e.dot(Cr.ldlt().solve(e)));
    }
    scored.emplace_back(std::isfinite(s) ? s : 1e300, static_cast<int>(i));
  }
  double k = options_.k_sigma;
  if (options_.robust_scale && !scored.empty()) {
    std::vector<double> v;
    v.reserve(scored.size());
    for (const auto& x : scored) v.push_back(x.first);
    std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2), v.end());
    const double m0 = options_.test == "per_axis" ? 1.394 : 1.538;
    k *= std::max(1.0, v[v.size() / 2] / m0);
  }
  std::vector<std::pair<double, int>> bad;
  for (const auto& x : scored) {
    if (x.first > k) bad.push_back(x);
  }
  std::sort(bad.begin(), bad.end(), [](const auto& a, const auto& b) { return a.first > b.first; });
  const std::size_t limit = options_.worst_only ? 1 : bad.size();
  for (std::size_t k = 0; k < bad.size() && k < limit; ++k) {
    if (alive <= options_.min_inliers) break;
    (*inlier)[bad[k].second] = 0;
    --alive;
  }
  return OkStatus();
}

}  // namespace
}  // namespace internal

StatusOr<std::unique_ptr<OutlierRejector>> MakeResidualRigidityRejector(
    const ResidualRigidityOptions& options) {
  VO_RETURN_IF_ERROR(options.Validate());
  return std::unique_ptr<OutlierRejector>(new internal::ResidualRigidityRejector(options));
}

}  // namespace vo
