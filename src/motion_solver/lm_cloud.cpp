// Copyright (c) 2026 The vo authors. BSD-3-Clause.
//
// Johansson's Levenberg-Marquardt point-cloud fit (thesis 3.9, eq. 3.20-3.22)
// with optional expected-error weighting (eq. 4.2) and a reprojection residual.
#include "vo/motion_solver/lm_cloud.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <sstream>
#include <vector>

#include <Eigen/Cholesky>
#include <Eigen/Dense>

#include "geometry/robust_covariance.h"
#include "geometry/stereo_projection.h"
#include "motion_solver/disparity_offset_prior.h"
#include "motion_solver/motion3d.h"
#include "vo/geometry/so3.h"
#include "vo/motion_solver/schonemann.h"

namespace vo {
namespace {

Eigen::Matrix3d Mx(double a) {
  const double c = std::cos(a), s = std::sin(a);
  Eigen::Matrix3d m;
  m << 1, 0, 0, 0, c, s, 0, -s, c;
  return m;
}
Eigen::Matrix3d My(double a) {
  const double c = std::cos(a), s = std::sin(a);
  Eigen::Matrix3d m;
  m << c, 0, -s, 0, 1, 0, s, 0, c;
  return m;
}
Eigen::Matrix3d Mz(double a) {
  const double c = std::cos(a), s = std::sin(a);
  Eigen::Matrix3d m;
  m << c, s, 0, -s, c, 0, 0, 0, 1;
  return m;
}
// Derivatives of the factors with respect to their angle.
Eigen::Matrix3d dMx(double a) {
  const double c = std::cos(a), s = std::sin(a);
  Eigen::Matrix3d m;
  m << 0, 0, 0, 0, -s, c, 0, -c, -s;
  return m;
}
Eigen::Matrix3d dMy(double a) {
  const double c = std::cos(a), s = std::sin(a);
  Eigen::Matrix3d m;
  m << -s, 0, -c, 0, 0, 0, c, 0, -s;
  return m;
}
Eigen::Matrix3d dMz(double a) {
  const double c = std::cos(a), s = std::sin(a);
  Eigen::Matrix3d m;
  m << -s, c, 0, -c, -s, 0, 0, 0, 0;
  return m;
}

// dR/d(phi, theta, psi).
void EulerDerivatives(const Eigen::Vector3d& e, Eigen::Matrix3d dR[3]) {
  dR[0] = Mz(e(2)) * My(e(1)) * dMx(e(0));
  dR[1] = Mz(e(2)) * dMy(e(1)) * Mx(e(0));
  dR[2] = dMz(e(2)) * My(e(1)) * Mx(e(0));
}

Eigen::Vector3d Vee(const Eigen::Matrix3d& S) {
  return Eigen::Vector3d(0.5 * (S(2, 1) - S(1, 2)), 0.5 * (S(0, 2) - S(2, 0)),
                         0.5 * (S(1, 0) - S(0, 1)));
}

}  // namespace

Eigen::Matrix3d EulerRotation(const Eigen::Vector3d& e) {
  return Mz(e(2)) * My(e(1)) * Mx(e(0));
}

Eigen::Vector3d EulerAngles(const Eigen::Matrix3d& R) {
  // From the product in eq. 3.20: R(2,0) = sin(theta), R(2,1) = -sin(phi)
  // cos(theta), R(2,2) = cos(phi) cos(theta), R(0,0) = cos(theta) cos(psi),
  // R(1,0) = -cos(theta) sin(psi).
  const double theta = std::asin(std::max(-1.0, std::min(1.0, R(2, 0))));
  const double phi = std::atan2(-R(2, 1), R(2, 2));
  const double psi = std::atan2(-R(1, 0), R(0, 0));
  return Eigen::Vector3d(phi, theta, psi);
}

namespace internal {
namespace {

using Vector4d = Eigen::Vector4d;
using Matrix4d = Eigen::Matrix4d;
using Vector7d = Eigen::Matrix<double, 7, 1>;
using Matrix7d = Eigen::Matrix<double, 7, 7>;

// One image residual of a point: the pixels (uL vL uR vR) observed in one
// frame against the OTHER frame's point moved into it.
struct ImageSide {
  Vector4d z = Vector4d::Zero();        // observed pixels
  Matrix4d sqrt_info = Matrix4d::Identity();  // whitening (lower-triangular inverse factor)
  Matrix4d cov_z = Matrix4d::Zero();    // observed pixels' covariance
  Eigen::Matrix3d cov_point = Eigen::Matrix3d::Zero();  // the moved point's 3x3 covariance
  double d_point = 0.0;                 // the moved point's disparity f b / Z (px)
};

struct LmPoint {
  Eigen::Vector3d P_prev = Eigen::Vector3d::Zero(), P_curr = Eigen::Vector3d::Zero();
  double sqrt_w = 1.0;          // 3-D residual weight (sqrt)
  Eigen::Matrix3d whiten3 = Eigen::Matrix3d::Identity();  // 3-D residual whitening ("expected_error_ray")
  // Image residuals: [0] previous pixels vs the current point (R P_curr + t),
  // [1] ("symmetric_reprojection") current pixels vs the previous point
  // (R^T (P_prev - t)).
  ImageSide side[2];
};

// The disparity offset as a 7th parameter (estimate_disparity_offset): its
// Gaussian prior as one more residual, sqrt_info (delta - mean).
struct OffsetTerm {
  bool on = false;
  double mean = 0.0, sqrt_info = 0.0;
};

// Expected depth error squared, eq. 4.2 / 3.9: eps = Z^2 / (f b) sigma_d.
double ExpectedDepthError2(const StereoCamera& cam, const StereoFeature& f) {
  const double z = f.p_cam.z();
  const double var_d = f.left.covariance(0, 0) + f.right.covariance(0, 0);
  const double k = z * z / (cam.fx * cam.baseline);
  return k * k * var_d;
}

// The expected depth error along the point's viewing ray (eq. 3.8 is a depth
// error, thesis 4.2) and the pixel error times Z / f across it:
// Sigma = s_lat^2 (I - d d^T) + s_ray^2 d d^T.
Eigen::Matrix3d RayCovariance(const StereoCamera& cam, const StereoFeature& f, double f_eps2) {
  const Eigen::Vector3d& X = f.p_cam;
  const double z = X.z(), n = X.norm();
  const Eigen::Vector3d d = X / n;
  const double var_px = 0.25 * (f.left.covariance.trace() + f.right.covariance.trace());
  const double lat2 = var_px * (z / cam.fx) * (z / cam.fx);
  const double ray2 = f_eps2 * (n / z) * (n / z);
  return Eigen::Matrix3d(lat2 * (Eigen::Matrix3d::Identity() - d * d.transpose()) +
                         ray2 * d * d.transpose());
}

// The other frame's point P moved into the frame of image side s (LmPoint):
// side 0 the previous frame, R P + t; side 1 the current one, R^T (P - t).
Eigen::Vector3d MoveInto(int s, const Eigen::Matrix3d& R, const Eigen::Vector3d& t,
                         const Eigen::Vector3d& P) {
  return s == 0 ? Eigen::Vector3d(R * P + t) : Eigen::Vector3d(R.transpose() * (P - t));
}

// Inverse lower Cholesky factor W of S (|W r|^2 = r^T S^-1 r); false when S is
// not positive definite.
template <int N>
bool InverseFactor(const Eigen::Matrix<double, N, N>& S, Eigen::Matrix<double, N, N>* W) {
  if (!S.allFinite()) return false;
  Eigen::LLT<Eigen::Matrix<double, N, N>> llt(S);
  if (llt.info() != Eigen::Success) return false;
  const Eigen::Matrix<double, N, N> L = llt.matrixL();
  *W = L.template triangularView<Eigen::Lower>().solve(Eigen::Matrix<double, N, N>::Identity());
  return W->allFinite();
}

class LmCloudSolverImpl final : public LmCloudSolver {
 public:
  explicit LmCloudSolverImpl(const LmCloudOptions& options) : options_(options) { Reset(); }
  std::string name() const override { return "lm_cloud"; }
  ResidualSpace residual_space() const override {
    return reprojection() ? ResidualSpace::kImage : ResidualSpace::kPoints3d;
  }
  bool refines_initial() const override { return true; }
  void WriteOptions(cv::FileStorage* fs) const override { vo::WriteOptions(options_, fs); }
  double disparity_offset() const override { return offset_.mean(); }
  double disparity_offset_sigma() const override { return offset_.sigma(); }
  void Reset() override {
    offset_.Reset(options_.disparity_offset_initial, options_.disparity_offset_sigma,
                  options_.disparity_offset_deadband);
  }

 private:
  Status DoSolve(const MotionProblem& problem, MotionEstimate* out) override;

  // Pixel residuals ("reprojection" or "symmetric_reprojection") and how many
  // image sides per point.
  bool reprojection() const { return options_.residual != "3d"; }
  int image_sides() const { return options_.residual == "symmetric_reprojection" ? 2 : 1; }
  bool ray_weighting() const { return options_.weighting == "expected_error_ray"; }
  bool weighted() const { return options_.weighting == "expected_error" || ray_weighting(); }

  // Each returns "" on success, else the failure reason.
  // The per-point data and weights; *ranged = points whose expected depth
  // error is usable in both frames (3-D ray weighting).
  std::string BuildPoints(const MotionProblem& problem, const motion3d::PointPairs& pairs,
                          std::vector<LmPoint>* pts, int* ranged) const;
  // Pixel residuals with "expected_error_ray": whiten each image side by its
  // observed pixels' covariance plus the moved point's covariance carried
  // through the motion p and the projection.
  std::string PropagateMovedPointCovariance(const StereoCamera& cam, const Vector7d& p,
                                              std::vector<LmPoint>* pts) const;
  // Levenberg-Marquardt over the free parameters from *p; on success *r,
  // *Jfull, *cost are those of the solution.
  std::string Minimise(const StereoCamera& cam, const std::vector<LmPoint>& pts,
                       const OffsetTerm& offset, const std::vector<int>& free, Vector7d* p,
                       Eigen::VectorXd* r, Eigen::MatrixXd* Jfull, double* cost,
                       int* iterations, double step_tolerance) const;
  // The motion's covariance (types.h right perturbation) at the solution;
  // "" or the failure reason (not observable).
  std::string Covariance(const MotionProblem& problem, const Vector7d& p,
                         const std::vector<int>& free, const Eigen::VectorXd& r,
                         const Eigen::MatrixXd& Jfull, double cost, int data_rows,
                         bool have_prior, MotionEstimate* out) const;

  // Whitened residuals r (m, plus the offset's prior row when on) and
  // Jacobian J (m x 7, full parameter vector: Euler angles, t, delta).
  bool Evaluate(const StereoCamera& cam, const std::vector<LmPoint>& pts,
                const OffsetTerm& offset, const Vector7d& p, Eigen::VectorXd* r,
                Eigen::MatrixXd* J) const;

  LmCloudOptions options_;
  DisparityOffsetPrior offset_;
};

bool LmCloudSolverImpl::Evaluate(const StereoCamera& cam, const std::vector<LmPoint>& pts,
                                 const OffsetTerm& offset, const Vector7d& p,
                                 Eigen::VectorXd* r, Eigen::MatrixXd* J) const {
  const bool reproj = reprojection();
  const int sides = image_sides();
  const int per = reproj ? 4 * sides : 3;
  const int rows = per * static_cast<int>(pts.size()) + (offset.on ? 1 : 0);
  r->resize(rows);
  if (J != nullptr) J->setZero(rows, 7);
  const Eigen::Matrix3d R = EulerRotation(p.head<3>());
  const Eigen::Vector3d t = p.segment<3>(3);
  const double delta = offset.on ? p(6) : 0.0;
  Eigen::Matrix3d dR[3];
  if (J != nullptr) EulerDerivatives(p.head<3>(), dR);
  for (std::size_t i = 0; i < pts.size(); ++i) {
    const LmPoint& q = pts[i];
    if (!reproj) {
      const Eigen::Vector3d X = R * q.P_curr + t;
      r->segment<3>(3 * i) = q.sqrt_w * (q.whiten3 * (q.P_prev - X));
      if (J != nullptr) {
        Eigen::Matrix<double, 3, 6> dX;
        for (int k = 0; k < 3; ++k) dX.col(k) = dR[k] * q.P_curr;
        dX.rightCols<3>().setIdentity();
        J->block<3, 6>(per * i, 0) = -q.sqrt_w * (q.whiten3 * dX);
      }
      continue;
    }
    for (int s = 0; s < sides; ++s) {
      const ImageSide& side = q.side[s];
      // With the offset the moved point is re-triangulated from the corrected
      // disparity d + delta: Z = f b / (d + delta), scaled along its ray.
      Eigen::Vector3d P = s == 0 ? q.P_curr : q.P_prev;
      const Eigen::Vector3d P0 = P;
      double dscale = 0.0;  // dP/ddelta = P0 * dscale
      if (offset.on) {
        const double d = side.d_point, dd = d + delta;
        if (!(dd > 1e-6)) return false;  // no finite depth with this offset
        P *= d / dd;
        dscale = -d / (dd * dd);
      }
      const Eigen::Vector3d X = MoveInto(s, R, t, P);
      if (!(X.z() > 1e-6)) return false;  // behind the camera
      const int row = per * static_cast<int>(i) + 4 * s;
      // The measured right columns carry the offset (ml.h): uR = ideal + delta.
      const Vector4d proj = StereoProject(cam, X) + Vector4d(0.0, 0.0, delta, 0.0);
      r->segment<4>(row) = side.sqrt_info * (proj - side.z);
      if (J == nullptr) continue;
      Eigen::Matrix<double, 3, 7> dX = Eigen::Matrix<double, 3, 7>::Zero();
      if (s == 0) {
        for (int k = 0; k < 3; ++k) dX.col(k) = dR[k] * P;
        dX.block<3, 3>(0, 3).setIdentity();
        dX.col(6) = R * (P0 * dscale);
      } else {
        for (int k = 0; k < 3; ++k) dX.col(k) = dR[k].transpose() * (P - t);
        dX.block<3, 3>(0, 3) = -R.transpose();
        dX.col(6) = R.transpose() * (P0 * dscale);
      }
      Eigen::Matrix<double, 4, 7> Jr = StereoProjectJacobian(cam, X) * dX;
      if (offset.on) {
        Jr(2, 6) += 1.0;
      } else {
        Jr.col(6).setZero();
      }
      J->block<4, 7>(row, 0) = side.sqrt_info * Jr;
    }
  }
  if (offset.on) {
    (*r)(rows - 1) = offset.sqrt_info * (delta - offset.mean);
    if (J != nullptr) (*J)(rows - 1, 6) = offset.sqrt_info;
  }
  return r->allFinite() && (J == nullptr || J->allFinite());
}

std::string LmCloudSolverImpl::BuildPoints(const MotionProblem& problem,
                                           const motion3d::PointPairs& pairs,
                                           std::vector<LmPoint>* pts, int* ranged) const {
  const StereoCamera& cam = *problem.camera;
  const bool reproj = reprojection(), ray = ray_weighting(), weighted_fit = weighted();
  pts->assign(pairs.size(), LmPoint());
  *ranged = 0;
  for (int i = 0; i < pairs.size(); ++i) {
    const std::string at = " at correspondence " + std::to_string(pairs.index[i]);
    const StereoFeature& fp = (*problem.prev)[pairs.index[i]];
    const StereoFeature& fc = (*problem.curr)[pairs.index[i]];
    LmPoint& q = (*pts)[i];
    q.P_prev = pairs.P[i];
    q.P_curr = pairs.Q[i];
    q.side[0].z << fp.left.uv, fp.right.uv;
    q.side[1].z << fc.left.uv, fc.right.uv;
    q.side[0].d_point = cam.fx * cam.baseline / q.P_curr.z();
    q.side[1].d_point = cam.fx * cam.baseline / q.P_prev.z();
    if (weighted_fit || reproj) {
      if (!q.side[0].z.allFinite() || !q.side[1].z.allFinite() ||
          !fp.left.covariance.allFinite() ||
          !fp.right.covariance.allFinite() || !fc.left.covariance.allFinite() ||
          !fc.right.covariance.allFinite()) {
        return "non-finite pixel observation or covariance" + at;
      }
    }
    if (!weighted_fit) continue;
    const double ep2 = ExpectedDepthError2(cam, fp), ec2 = ExpectedDepthError2(cam, fc);
    if (!reproj) {
      const double e2 = ep2 + ec2;
      if (!(e2 > 0.0) || !std::isfinite(e2)) return "non-positive expected error" + at;
      if (!ray) {
        q.sqrt_w = 1.0 / std::sqrt(e2);
        continue;
      }
      // The residual is whitened by (Sigma_prev + Sigma_curr)^-1/2 (the
      // small inter-frame rotation between them is ignored).
      const Eigen::Matrix3d S = RayCovariance(cam, fp, ep2) + RayCovariance(cam, fc, ec2);
      if (!InverseFactor<3>(S, &q.whiten3)) {
        return "3-D covariance not positive definite" + at;
      }
      const double rel = options_.max_relative_depth_error;
      if (std::sqrt(ep2) <= rel * fp.p_cam.z() && std::sqrt(ec2) <= rel * fc.p_cam.z()) {
        ++*ranged;
      }
      continue;
    }
    for (int s = 0; s < image_sides(); ++s) {
      // Side 0 observes in the previous frame the current point; side 1 the reverse.
      const StereoFeature& seen = s == 0 ? fp : fc;
      const StereoFeature& moved = s == 0 ? fc : fp;
      ImageSide& side = q.side[s];
      side.cov_z.topLeftCorner<2, 2>() = seen.left.covariance;
      side.cov_z.bottomRightCorner<2, 2>() = seen.right.covariance;
      // r^T S^-1 r = |L^-1 r|^2, per image (block diagonal).
      Eigen::Matrix2d W;
      for (int k = 0; k < 2; ++k) {
        if (!InverseFactor<2>(Eigen::Matrix2d(side.cov_z.block<2, 2>(2 * k, 2 * k)), &W)) {
          return "2x2 pixel covariance not positive definite" + at;
        }
        side.sqrt_info.block<2, 2>(2 * k, 2 * k) = W;
      }
      if (ray) {
        const double e2 = s == 0 ? ec2 : ep2;
        if (!(e2 > 0.0) || !std::isfinite(e2)) return "non-positive expected error" + at;
        side.cov_point = RayCovariance(cam, moved, e2);
      }
    }
  }
  return "";
}

std::string LmCloudSolverImpl::PropagateMovedPointCovariance(const StereoCamera& cam,
                                                             const Vector7d& p,
                                                             std::vector<LmPoint>* pts) const {
  // Not in the thesis (issue 12): the reprojection residual compares the
  // previous pixels with the CURRENT point moved into the previous frame; that
  // point carries its own triangulation error (large along the ray, and carried
  // by the motion: 2.7 m per frame on a highway). Its covariance, first order
  // through X = R P + t and the projection, adds to the pixels':
  //   S = Sigma_z + Jp R Sigma_P R^T Jp^T   (the effective-variance weighting).
  // The symmetric residual's second side the same way, through R^T (P - t).
  const Eigen::Matrix3d R = EulerRotation(p.head<3>());
  const Eigen::Vector3d t = p.segment<3>(3);
  for (std::size_t i = 0; i < pts->size(); ++i) {
    LmPoint& q = (*pts)[i];
    for (int s = 0; s < image_sides(); ++s) {
      ImageSide& side = q.side[s];
      const Eigen::Matrix3d Rs = s == 0 ? R : Eigen::Matrix3d(R.transpose());
      const Eigen::Vector3d X = MoveInto(s, R, t, s == 0 ? q.P_curr : q.P_prev);
      if (!(X.z() > 1e-6)) return "point " + std::to_string(i) + " behind the camera";
      const Eigen::Matrix<double, 4, 3> JR = StereoProjectJacobian(cam, X) * Rs;
      const Matrix4d S = side.cov_z + JR * side.cov_point * JR.transpose();
      if (!InverseFactor<4>(Matrix4d(0.5 * (S + S.transpose())), &side.sqrt_info)) {
        return "propagated pixel covariance not positive definite at point " +
               std::to_string(i);
      }
    }
  }
  return "";
}

std::string LmCloudSolverImpl::Minimise(const StereoCamera& cam,
                                        const std::vector<LmPoint>& pts,
                                        const OffsetTerm& offset, const std::vector<int>& free,
                                        Vector7d* p_io, Eigen::VectorXd* r_io,
                                        Eigen::MatrixXd* Jfull_io, double* cost_out,
                                        int* iterations, double step_tolerance) const {
  Vector7d& p = *p_io;
  Eigen::VectorXd& r = *r_io;
  Eigen::MatrixXd& Jfull = *Jfull_io;
  const int k = static_cast<int>(free.size());
  Eigen::VectorXd r1;
  if (!Evaluate(cam, pts, offset, p, &r, &Jfull)) {
    return "non-finite residual or point behind the camera at the initial motion";
  }
  double cost = r.squaredNorm();
  double lambda = options_.initial_lambda;
  bool converged = false;
  int it = 0;
  // Free parameters 0..k-1 (mode rotation_translation, with or without the
  // offset) use Jfull's leading columns in place.
  bool leading = true;
  for (int c = 0; c < k; ++c) leading = leading && free[c] == c;
  Eigen::MatrixXd J, J1, H(k, k);
  Eigen::VectorXd g(k);
  for (it = 1; it <= options_.max_iterations && !converged; ++it) {
    if (leading) {
      H.noalias() = Jfull.leftCols(k).transpose() * Jfull.leftCols(k);
      g.noalias() = Jfull.leftCols(k).transpose() * r;
    } else {
      J.resize(Jfull.rows(), k);
      for (int c = 0; c < k; ++c) J.col(c) = Jfull.col(free[c]);
      H.noalias() = J.transpose() * J;
      g.noalias() = J.transpose() * r;
    }
    if (g.cwiseAbs().maxCoeff() <= 1e-300 || cost == 0.0) {
      converged = true;
      break;
    }
    bool accepted = false;
    while (!accepted) {
      Eigen::MatrixXd A = H;
      for (int c = 0; c < k; ++c) A(c, c) += lambda * std::max(H(c, c), 1e-12);
      const Eigen::VectorXd d = A.ldlt().solve(-g);
      if (!d.allFinite()) return "non-finite LM step";
      Vector7d p1 = p;
      for (int c = 0; c < k; ++c) p1(free[c]) += d(c);
      const bool ok = Evaluate(cam, pts, offset, p1, &r1, &J1);
      const double cost1 = ok ? r1.squaredNorm() : std::numeric_limits<double>::infinity();
      const double step = d.norm();
      if (cost1 <= cost) {
        accepted = true;
        p = p1;
        r.swap(r1);
        Jfull.swap(J1);
        const double improvement = cost - cost1;
        cost = cost1;
        lambda = std::max(lambda / 10.0, 1e-12);
        if (step <= step_tolerance * (1.0 + p.norm()) ||
            improvement <= 1e-15 * cost) {
          converged = true;
        }
      } else {
        lambda *= 10.0;
        // Rejected even a vanishing step: flat to rounding (converged) or
        // diverging.
        if (step <= step_tolerance * (1.0 + p.norm())) {
          converged = true;
          break;
        }
        if (lambda > 1e16) return "diverged (LM damping exceeded 1e16)";
      }
    }
  }
  *iterations += std::min(it, options_.max_iterations);
  *cost_out = cost;
  if (!converged) {
    return "not converged after " + std::to_string(options_.max_iterations) + " iterations";
  }
  return "";
}

Status LmCloudSolverImpl::DoSolve(const MotionProblem& problem, MotionEstimate* out) {
  auto fail = [&](const std::string& why) {
    out->success = false;
    out->covariance_valid = false;
    out->failure_reason = "lm_cloud: " + why;
    return OkStatus();
  };
  motion3d::PointPairs pairs;
  std::string reason;
  if (!motion3d::GatherPointPairs(problem, &pairs, &reason)) return fail(reason);
  out->num_inliers = pairs.size();
  const bool translation_only = options_.mode == "translation";
  const bool rotation_only = options_.mode == "rotation";
  const int min_points = std::max(options_.min_points, translation_only ? 1 : 3);
  if (pairs.size() < min_points) {
    return fail("only " + std::to_string(pairs.size()) + " inlier points, need " +
                std::to_string(min_points));
  }
  if (!translation_only && (!motion3d::CheckNonDegenerate(pairs.P, "previous", &reason) ||
                            !motion3d::CheckNonDegenerate(pairs.Q, "current", &reason))) {
    return fail(reason);
  }
  const StereoCamera& cam = *problem.camera;
  const bool reproj = reprojection();
  std::vector<LmPoint> pts;
  int ranged = 0;
  reason = BuildPoints(problem, pairs, &pts, &ranged);
  if (!reason.empty()) return fail(reason);
  if (ray_weighting() && !reproj && ranged < options_.min_points) {
    std::ostringstream os;
    os << "motion not observable: only " << ranged << " of " << pairs.size()
       << " points have an expected depth error below " << options_.max_relative_depth_error
       << " of their depth (all points far)";
    return fail(os.str());
  }
  // Fixed parts come from the prior when valid (thesis 4.3: the rotation
  // from the gyro in "Translation" mode), else identity / zero.
  // A rotation-only prior (gyro) knows nothing of the translation: in
  // "rotation" mode the fixed translation is then zero with unknown
  // uncertainty, not the prior's placeholder.
  const bool have_prior = problem.prior != nullptr && problem.prior->valid &&
                          problem.prior->T_prev_curr.matrix().allFinite() &&
                          !(rotation_only && problem.prior->rotation_only);
  Eigen::Isometry3d T_fixed = Eigen::Isometry3d::Identity();
  if (have_prior) T_fixed = problem.prior->T_prev_curr;
  // Start of the free parts: previous solver's estimate, else prior, else
  // identity (Johansson starts at zero motion).
  const bool warm = problem.initial != nullptr && problem.initial->success &&
                    problem.initial->T_prev_curr.matrix().allFinite();
  Eigen::Isometry3d T0 = warm ? problem.initial->T_prev_curr : T_fixed;
  Vector7d p = Vector7d::Zero();
  p.head<3>() = EulerAngles(translation_only ? T_fixed.linear() : T0.linear());
  p.segment<3>(3) = rotation_only ? T_fixed.translation() : T0.translation();
  if (!p.allFinite()) return fail("non-finite initial motion");
  std::vector<int> free;
  if (!translation_only) free.insert(free.end(), {0, 1, 2});
  if (!rotation_only) free.insert(free.end(), {3, 4, 5});
  // The disparity offset (not in the thesis): one frame's solves share
  // frame_sequence, so its refits start from the same prior.
  OffsetTerm offset;
  const std::int64_t key = problem.frame_sequence;
  if (options_.estimate_disparity_offset) {
    double info = 0.0;
    offset_.Begin(key, &offset.mean, &info);
    offset.on = true;
    offset.sqrt_info = std::sqrt(info);
    p(6) = offset.mean;
    free.push_back(6);
  }

  Eigen::VectorXd r;
  Eigen::MatrixXd Jfull;
  double cost = 0.0;
  out->iterations = 0;
  // The propagated weights depend on the motion: from a previous solver's
  // estimate (a refit, a chain) they are set there and one solve follows;
  // else they are set at the pixel-weighted solution and solved again.
  const bool propagate = reproj && ray_weighting();
  // The first of two solves only places the weights: to 1e-4 of the
  // parameters (0.1 mrad, 0.1 mm per metre).
  const double tol = options_.step_tolerance;
  const bool two_solves = propagate && !warm;
  if (propagate && warm) reason = PropagateMovedPointCovariance(cam, p, &pts);
  if (reason.empty()) {
    reason = Minimise(cam, pts, offset, free, &p, &r, &Jfull, &cost, &out->iterations,
                      two_solves ? std::max(tol, 1e-4) : tol);
  }
  if (reason.empty() && two_solves) {
    reason = PropagateMovedPointCovariance(cam, p, &pts);
    if (reason.empty()) {
      reason = Minimise(cam, pts, offset, free, &p, &r, &Jfull, &cost, &out->iterations, tol);
    }
  }
  if (!reason.empty()) return fail(reason);
  if (!p.allFinite()) return fail("non-finite motion");
  out->T_prev_curr = Eigen::Isometry3d::Identity();
  out->T_prev_curr.linear() = EulerRotation(p.head<3>());
  out->T_prev_curr.translation() = p.segment<3>(3);
  out->cost = cost;
  out->success = true;
  const int data_rows = static_cast<int>(r.size()) - (offset.on ? 1 : 0);
  reason = Covariance(problem, p, free, r, Jfull, cost, data_rows, have_prior, out);
  if (!reason.empty()) return fail(reason);
  if (offset.on) {
    // This frame's own information on delta: the Schur complement of the data
    // rows' information with the motion eliminated (the prior row excluded).
    const Matrix7d H = Jfull.topRows(data_rows).transpose() * Jfull.topRows(data_rows);
    const Eigen::LDLT<Matrix6d> motion(H.topLeftCorner<6, 6>());
    double frame_info = H(6, 6);
    if (motion.info() == Eigen::Success && motion.isPositive()) {
      frame_info -= H.block<1, 6>(6, 0).dot(motion.solve(H.block<6, 1>(0, 6)));
    }
    if (std::isfinite(frame_info) && frame_info > 0.0) {
      offset_.Record(key, p(6), frame_info, options_.disparity_offset_min_sigma);
    }
  }
  return OkStatus();
}

// s^2 (J^T J)^-1 (or its sandwich envelope) over K free parameters.
template <int K>
void SandwichEnvelope(const Eigen::MatrixXd& J, const Eigen::VectorXd& r, int per,
                      int data_rows, Eigen::MatrixXd* Sp) {
  using MatK = Eigen::Matrix<double, K, K>;
  // One cluster per point: its rows of the whitened J and r.
  SandwichMeat<K> meat;
  for (int i = 0; i + per <= data_rows; i += per) {
    meat.Add(J.middleRows(i, per).transpose() * r.segment(i, per));
  }
  // A prior row's scatter is modelled, not observed.
  if (J.rows() > data_rows) {
    const Eigen::MatrixXd Jp = J.bottomRows(J.rows() - data_rows);
    meat.AddExpected(MatK(Jp.transpose() * Jp));
  }
  MatK sandwich;
  if (SandwichCovariance<K>(MatK(J.transpose() * J), meat, &sandwich)) {
    *Sp = UpperEnvelope<MatK>(MatK(*Sp), sandwich);
  }
}

std::string LmCloudSolverImpl::Covariance(const MotionProblem& problem, const Vector7d& p,
                                          const std::vector<int>& free,
                                          const Eigen::VectorXd& r, const Eigen::MatrixXd& Jfull,
                                          double cost, int data_rows, bool have_prior,
                                          MotionEstimate* out) const {
  // Covariance: s^2 (J^T J)^-1 over the free parameters, mapped to the right
  // perturbation: R Exp(phi) = R(e + de) gives phi = vee(R^T dR/de de), and
  // t + R rho = t + dt gives rho = R^T dt; the offset's column maps to no
  // motion component (the motion's marginal).
  const bool translation_only = options_.mode == "translation";
  const int k = static_cast<int>(free.size());
  const int m = static_cast<int>(r.size());
  out->covariance_valid = false;
  out->covariance.setIdentity();
  if (!(m > k && cost > 0.0)) return "";
  Eigen::MatrixXd J(Jfull.rows(), k);
  for (int c = 0; c < k; ++c) J.col(c) = Jfull.col(free[c]);
  const Eigen::MatrixXd H = J.transpose() * J;
  Eigen::LDLT<Eigen::MatrixXd> ldlt(H);
  if (ldlt.info() != Eigen::Success || !ldlt.isPositive()) return "";
  double s2 = cost / static_cast<double>(m - k);
  if (reprojection()) {
    // Whitened pixel residuals: the input covariances are a floor (as ml's a
    // posteriori factor, ml.h; unweighted ones are in px^2, no floor). The
    // symmetric residual's two sides of a point carry the same information to
    // first order (side 1 ~ -B side 0): J^T J counts it twice.
    if (weighted()) s2 = std::max(1.0, s2);
    s2 *= image_sides();
  }
  Eigen::MatrixXd Sp = s2 * ldlt.solve(Eigen::MatrixXd::Identity(k, k));
  if (options_.covariance_scaling == "sandwich") {
    const int per = reprojection() ? 4 * image_sides() : 3;
    if (k == 6) SandwichEnvelope<6>(J, r, per, data_rows, &Sp);
    if (k == 7) SandwichEnvelope<7>(J, r, per, data_rows, &Sp);
  }
  const Eigen::Matrix3d R = EulerRotation(p.head<3>());
  Eigen::Matrix3d dR[3];
  EulerDerivatives(p.head<3>(), dR);
  Eigen::Matrix<double, 6, 7> G = Eigen::Matrix<double, 6, 7>::Zero();
  for (int c = 0; c < 3; ++c) G.block<3, 1>(0, c) = Vee(R.transpose() * dR[c]);
  G.block<3, 3>(3, 3) = R.transpose();
  Eigen::MatrixXd Gf(6, k);
  for (int c = 0; c < k; ++c) Gf.col(c) = G.col(free[c]);
  Matrix6d cov = Gf * Sp * Gf.transpose();
  cov = 0.5 * (cov + cov.transpose());
  // Observability is a property of the ESTIMATED block only: check it before
  // the fixed block is filled in (a loose prior on a fixed part must not fail
  // the frame).
  if (!cov.allFinite()) return "non-finite covariance";
  std::string reason;
  if (!motion3d::CheckObservable(cov, options_.max_rotation_sigma,
                                 options_.max_translation_sigma, &reason)) {
    return reason;
  }
  if (options_.mode != "rotation_translation") {
    if (!have_prior) return "";  // fixed to identity/zero: its uncertainty is unknown
    // The fixed block is as uncertain as the prior it came from.
    const int b = translation_only ? 0 : 3;
    cov.block<3, 3>(b, b) = problem.prior->covariance.block<3, 3>(b, b);
  }
  if (cov.allFinite()) {
    out->covariance = cov;
    out->covariance_valid = true;
  }
  return "";
}

}  // namespace
}  // namespace internal

StatusOr<std::unique_ptr<LmCloudSolver>> MakeLmCloudSolver(const LmCloudOptions& options) {
  VO_RETURN_IF_ERROR(options.Validate());
  return std::unique_ptr<LmCloudSolver>(new internal::LmCloudSolverImpl(options));
}

}  // namespace vo
