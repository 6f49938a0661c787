// Copyright (c) 2026 The vo authors. BSD-3-Clause.
//
// Johansson's Levenberg-Marquardt point-cloud fit (thesis 3.9, eq. 3.20-3.22)
// with optional expected-error weighting (eq. 4.2) and a reprojection residual.
#include "vo/motion_solver/lm_cloud.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>
#include <vector>

#include <Eigen/Cholesky>
#include <Eigen/Dense>

#include "geometry/robust_covariance.h"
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

struct LmPoint {
  Eigen::Vector3d P_prev, P_curr;
  double sqrt_w = 1.0;          // 3-D residual weight (sqrt)
  Eigen::Matrix3d whiten3 = Eigen::Matrix3d::Identity();  // 3-D residual whitening ("expected_error_ray")
  Vector4d z_prev;              // prev pixels
  Eigen::Matrix4d sqrt_info;    // prev pixel whitening (upper-triangular factor)
};

class LmCloudSolver final : public MotionSolver {
 public:
  explicit LmCloudSolver(const LmCloudOptions& options) : options_(options) {}
  std::string name() const override { return "lm_cloud"; }
  ResidualSpace residual_space() const override { return ResidualSpace::kPoints3d; }
  bool refines_initial() const override { return true; }
  void WriteOptions(cv::FileStorage* fs) const override { vo::WriteOptions(options_, fs); }

 private:
  Status DoSolve(const MotionProblem& problem, MotionEstimate* out) override;

  // Whitened residuals r (m) and Jacobian J (m x 6, full parameter vector).
  bool Evaluate(const StereoCamera& cam, const std::vector<LmPoint>& pts, const Vector6d& p,
                Eigen::VectorXd* r, Eigen::MatrixXd* J) const;

  LmCloudOptions options_;
};

bool LmCloudSolver::Evaluate(const StereoCamera& cam, const std::vector<LmPoint>& pts,
                             const Vector6d& p, Eigen::VectorXd* r, Eigen::MatrixXd* J) const {
  const bool reproj = options_.residual == "reprojection";
  const int per = reproj ? 4 : 3;
  r->resize(per * pts.size());
  if (J != nullptr) J->resize(per * pts.size(), 6);
  const Eigen::Matrix3d R = EulerRotation(p.head<3>());
  Eigen::Matrix3d dR[3];
  if (J != nullptr) EulerDerivatives(p.head<3>(), dR);
  for (std::size_t i = 0; i < pts.size(); ++i) {
    const Eigen::Vector3d X = R * pts[i].P_curr + p.tail<3>();
    Eigen::Matrix<double, 3, 6> dX;
    if (J != nullptr) {
      for (int k = 0; k < 3; ++k) dX.col(k) = dR[k] * pts[i].P_curr;
      dX.rightCols<3>().setIdentity();
    }
    if (!reproj) {
      r->segment<3>(3 * i) = pts[i].sqrt_w * (pts[i].whiten3 * (pts[i].P_prev - X));
      if (J != nullptr) J->block<3, 6>(3 * i, 0) = -pts[i].sqrt_w * (pts[i].whiten3 * dX);
    } else {
      if (!(X.z() > 1e-6)) return false;  // behind the previous camera
      const double iz = 1.0 / X.z();
      Vector4d proj(cam.fx * X.x() * iz + cam.cx, cam.fy * X.y() * iz + cam.cy,
                    cam.fx * (X.x() - cam.baseline) * iz + cam.cx, cam.fy * X.y() * iz + cam.cy);
      r->segment<4>(4 * i) = pts[i].sqrt_info * (proj - pts[i].z_prev);
      if (J != nullptr) {
        Eigen::Matrix<double, 4, 3> Jp;
        Jp << cam.fx * iz, 0, -cam.fx * X.x() * iz * iz, 0, cam.fy * iz,
            -cam.fy * X.y() * iz * iz, cam.fx * iz, 0, -cam.fx * (X.x() - cam.baseline) * iz * iz,
            0, cam.fy * iz, -cam.fy * X.y() * iz * iz;
        J->block<4, 6>(4 * i, 0) = pts[i].sqrt_info * Jp * dX;
      }
    }
  }
  return r->allFinite() && (J == nullptr || J->allFinite());
}

Status LmCloudSolver::DoSolve(const MotionProblem& problem, MotionEstimate* out) {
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
  const bool reproj = options_.residual == "reprojection";
  const bool ray = options_.weighting == "expected_error_ray";
  const bool weighted = options_.weighting == "expected_error" || ray;
  std::vector<LmPoint> pts(pairs.size());
  int ranged = 0;  // expected_error_ray: points with a usable depth in both frames
  for (int i = 0; i < pairs.size(); ++i) {
    const StereoFeature& fp = (*problem.prev)[pairs.index[i]];
    const StereoFeature& fc = (*problem.curr)[pairs.index[i]];
    LmPoint& q = pts[i];
    q.P_prev = pairs.P[i];
    q.P_curr = pairs.Q[i];
    q.sqrt_info.setIdentity();
    q.z_prev << fp.left.uv, fp.right.uv;
    if (weighted || reproj) {
      if (!q.z_prev.allFinite() || !fp.left.covariance.allFinite() ||
          !fp.right.covariance.allFinite() || !fc.left.covariance.allFinite() ||
          !fc.right.covariance.allFinite()) {
        return fail("non-finite pixel observation or covariance at correspondence " +
                    std::to_string(pairs.index[i]));
      }
    }
    if (weighted && !reproj) {
      // Expected depth error, eq. 4.2 / 3.9: eps = Z^2 / (f b) sigma_d.
      auto eps2 = [&](const StereoFeature& f) {
        const double z = f.p_cam.z();
        const double var_d = f.left.covariance(0, 0) + f.right.covariance(0, 0);
        const double k = z * z / (cam.fx * cam.baseline);
        return k * k * var_d;
      };
      const double ep2 = eps2(fp), ec2 = eps2(fc), e2 = ep2 + ec2;
      if (!(e2 > 0.0) || !std::isfinite(e2)) {
        return fail("non-positive expected error at correspondence " +
                    std::to_string(pairs.index[i]));
      }
      if (!ray) {
        q.sqrt_w = 1.0 / std::sqrt(e2);
      } else {
        // The same expected depth error, but along the point's viewing ray
        // (eq. 3.8 is a depth error, thesis 4.2), and the pixel error times
        // Z / f across it: Sigma = s_lat^2 (I - d d^T) + s_ray^2 d d^T per
        // point; the residual is whitened by (Sigma_prev + Sigma_curr)^-1/2
        // (the small inter-frame rotation between them is ignored).
        auto ray_cov = [&](const StereoFeature& f, double f_eps2) {
          const Eigen::Vector3d& X = f.p_cam;
          const double z = X.z(), n = X.norm();
          const Eigen::Vector3d d = X / n;
          const double var_px = 0.25 * (f.left.covariance.trace() + f.right.covariance.trace());
          const double lat2 = var_px * (z / cam.fx) * (z / cam.fx);
          const double ray2 = f_eps2 * (n / z) * (n / z);
          return Eigen::Matrix3d(lat2 * (Eigen::Matrix3d::Identity() - d * d.transpose()) +
                                 ray2 * d * d.transpose());
        };
        const Eigen::Matrix3d S = ray_cov(fp, ep2) + ray_cov(fc, ec2);
        Eigen::LLT<Eigen::Matrix3d> llt(S);
        if (!S.allFinite() || llt.info() != Eigen::Success) {
          return fail("3-D covariance not positive definite at correspondence " +
                      std::to_string(pairs.index[i]));
        }
        const Eigen::Matrix3d L = llt.matrixL();
        q.whiten3 = L.triangularView<Eigen::Lower>().solve(Eigen::Matrix3d::Identity());
        const double rel = options_.max_relative_depth_error;
        if (std::sqrt(ep2) <= rel * fp.p_cam.z() && std::sqrt(ec2) <= rel * fc.p_cam.z()) {
          ++ranged;
        }
      }
    }
    if (reproj && weighted) {
      for (int k = 0; k < 2; ++k) {
        const Eigen::Matrix2d& S = k == 0 ? fp.left.covariance : fp.right.covariance;
        Eigen::LLT<Eigen::Matrix2d> llt(S);
        if (llt.info() != Eigen::Success) {
          return fail("2x2 pixel covariance not positive definite at correspondence " +
                      std::to_string(pairs.index[i]));
        }
        // r^T S^-1 r = |L^-1 r|^2.
        const Eigen::Matrix2d L = llt.matrixL();
        q.sqrt_info.block<2, 2>(2 * k, 2 * k) =
            L.triangularView<Eigen::Lower>().solve(Eigen::Matrix2d::Identity());
      }
    }
  }

  if (ray && !reproj && ranged < options_.min_points) {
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
  Eigen::Isometry3d T0 = T_fixed;
  if (problem.initial != nullptr && problem.initial->success &&
      problem.initial->T_prev_curr.matrix().allFinite()) {
    T0 = problem.initial->T_prev_curr;
  }
  Vector6d p;
  p.head<3>() = EulerAngles(translation_only ? T_fixed.linear() : T0.linear());
  p.tail<3>() = rotation_only ? T_fixed.translation() : T0.translation();
  if (!p.allFinite()) return fail("non-finite initial motion");
  std::vector<int> free;
  if (!translation_only) free.insert(free.end(), {0, 1, 2});
  if (!rotation_only) free.insert(free.end(), {3, 4, 5});
  const int k = static_cast<int>(free.size());

  Eigen::VectorXd r, r1;
  Eigen::MatrixXd Jfull;
  if (!Evaluate(cam, pts, p, &r, &Jfull)) {
    return fail("non-finite residual or point behind the camera at the initial motion");
  }
  double cost = r.squaredNorm();
  double lambda = options_.initial_lambda;
  bool converged = false;
  int it = 0;
  for (it = 1; it <= options_.max_iterations && !converged; ++it) {
    Eigen::MatrixXd J(Jfull.rows(), k);
    for (int c = 0; c < k; ++c) J.col(c) = Jfull.col(free[c]);
    const Eigen::MatrixXd H = J.transpose() * J;
    const Eigen::VectorXd g = J.transpose() * r;
    if (g.cwiseAbs().maxCoeff() <= 1e-300 || cost == 0.0) {
      converged = true;
      break;
    }
    bool accepted = false;
    while (!accepted) {
      Eigen::MatrixXd A = H;
      for (int c = 0; c < k; ++c) A(c, c) += lambda * std::max(H(c, c), 1e-12);
      const Eigen::VectorXd d = A.ldlt().solve(-g);
      if (!d.allFinite()) return fail("non-finite LM step");
      Vector6d p1 = p;
      for (int c = 0; c < k; ++c) p1(free[c]) += d(c);
      Eigen::MatrixXd J1;
      const bool ok = Evaluate(cam, pts, p1, &r1, &J1);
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
        if (step <= options_.step_tolerance * (1.0 + p.norm()) ||
            improvement <= 1e-15 * cost) {
          converged = true;
        }
      } else {
        lambda *= 10.0;
        // Rejected even a vanishing step: flat to rounding (converged) or
        // diverging.
        if (step <= options_.step_tolerance * (1.0 + p.norm())) {
          converged = true;
          break;
        }
        if (lambda > 1e16) return fail("diverged (LM damping exceeded 1e16)");
      }
    }
  }
  out->iterations = std::min(it, options_.max_iterations);
  if (!converged) {
    return fail("not converged after " + std::to_string(options_.max_iterations) +
                " iterations");
  }
  if (!p.allFinite()) return fail("non-finite motion");
  const Eigen::Matrix3d R = EulerRotation(p.head<3>());
  out->T_prev_curr = Eigen::Isometry3d::Identity();
  out->T_prev_curr.linear() = R;
  out->T_prev_curr.translation() = p.tail<3>();
  out->cost = cost;
  out->success = true;

  // Covariance: s^2 (J^T J)^-1 over the free parameters, mapped to the right
  // perturbation: R Exp(phi) = R(e + de) gives phi = vee(R^T dR/de de), and
  // t + R rho = t + dt gives rho = R^T dt.
  const int m = static_cast<int>(r.size());
  out->covariance_valid = false;
  out->covariance.setIdentity();
  if (m > k && cost > 0.0) {
    Eigen::MatrixXd J(Jfull.rows(), k);
    for (int c = 0; c < k; ++c) J.col(c) = Jfull.col(free[c]);
    const Eigen::MatrixXd H = J.transpose() * J;
    Eigen::LDLT<Eigen::MatrixXd> ldlt(H);
    if (ldlt.info() == Eigen::Success && ldlt.isPositive()) {
      const double s2 = cost / static_cast<double>(m - k);
      Eigen::MatrixXd Sp = s2 * ldlt.solve(Eigen::MatrixXd::Identity(k, k));
      if (options_.covariance_scaling == "sandwich" && k == 6) {
        // One cluster per point: its rows of the whitened J and r.
        const int per = options_.residual == "reprojection" ? 4 : 3;
        SandwichMeat<6> meat;
        for (int i = 0; i + per <= m; i += per) {
          meat.Add(J.middleRows(i, per).transpose() * r.segment(i, per));
        }
        Matrix6d sandwich;
        if (SandwichCovariance<6>(Matrix6d(H), meat, &sandwich)) {
          Sp = UpperEnvelope<Matrix6d>(Matrix6d(Sp), sandwich);
        }
      }
      Eigen::Matrix3d dR[3];
      EulerDerivatives(p.head<3>(), dR);
      Matrix6d G = Matrix6d::Zero();
      for (int c = 0; c < 3; ++c) G.block<3, 1>(0, c) = Vee(R.transpose() * dR[c]);
      G.bottomRightCorner<3, 3>() = R.transpose();
      Eigen::MatrixXd Gf(6, k);
      for (int c = 0; c < k; ++c) Gf.col(c) = G.col(free[c]);
      Matrix6d cov = Gf * Sp * Gf.transpose();
      cov = 0.5 * (cov + cov.transpose());
      // Observability is a property of the ESTIMATED block only: check it
      // before the fixed block is filled in (a loose prior on a fixed part
      // must not fail the frame).
      if (!cov.allFinite()) return fail("non-finite covariance");
      if (!motion3d::CheckObservable(cov, options_.max_rotation_sigma,
                                     options_.max_translation_sigma, &reason)) {
        return fail(reason);
      }
      bool valid = true;
      if (k < 6) {
        if (have_prior) {
          // The fixed block is as uncertain as the prior it came from.
          const int b = translation_only ? 0 : 3;
          cov.block<3, 3>(b, b) = problem.prior->covariance.block<3, 3>(b, b);
        } else {
          valid = false;  // fixed to identity/zero: its uncertainty is unknown
        }
      }
      if (valid && cov.allFinite()) {
        out->covariance = cov;
        out->covariance_valid = true;
      }
    }
  }
  return OkStatus();
}

}  // namespace
}  // namespace internal

StatusOr<std::unique_ptr<MotionSolver>> MakeLmCloudSolver(const LmCloudOptions& options) {
  VO_RETURN_IF_ERROR(options.Validate());
  return std::unique_ptr<MotionSolver>(new internal::LmCloudSolver(options));
}

}  // namespace vo
