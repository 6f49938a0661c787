// Copyright (c) 2026 The vo authors. BSD-3-Clause.
//
// Matthies' ML motion refinement (Doc 6.5 p.25 step 6, p.28 "Big iteration").
// The thesis equations B.6-B.11 are not in the seeds; this is a re-derivation:
//  * cost  sum_i e_i^T W_i e_i,  e_i = Q_i - R P_i - T,  W_i = (Sigma_Q + R Sigma_P R^T)^-1
//  * linearise R ~ (I + [dtheta]x) R0, T = T0 + dT: e ~ e0 + [R0 P]x dtheta - dT
//  * Gauss-Newton normal equations (the "6 terms" of B.8 are the blocks of
//    H = sum J^T W J): H [dtheta; dT] = -sum J^T W e0  (B.9)
//  * Sigma_M = H^-1 at the solution (B.11).
// W is held fixed inside one linearisation (its dependence on R is second
// order), as in the thesis.
#include "vo/motion_solver/ml.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>

#include <Eigen/Cholesky>
#include <Eigen/LU>

#include "vo/geometry/so3.h"

namespace vo {
namespace internal {
namespace {

using Matrix36d = Eigen::Matrix<double, 3, 6>;
using Matrix43d = Eigen::Matrix<double, 4, 3>;
using Matrix46d = Eigen::Matrix<double, 4, 6>;
using Matrix4d = Eigen::Matrix4d;
using Vector4d = Eigen::Vector4d;

// A Gauss-Newton step smaller than this that cannot lower the cost at all
// (even when halved 9 times) means the cost is flat to rounding: converged.
constexpr double kRoundingFloorStep = 1e-4;

// Stereo projection (camera.h): (uL, vL, uR, vR) of a point in the left camera.
Vector4d Project(const StereoCamera& c, const Eigen::Vector3d& X) {
  const double iz = 1.0 / X.z();
  return Vector4d(c.fx * X.x() * iz + c.cx, c.fy * X.y() * iz + c.cy,
                  c.fx * (X.x() - c.baseline) * iz + c.cx, c.fy * X.y() * iz + c.cy);
}

Matrix43d ProjectJacobian(const StereoCamera& c, const Eigen::Vector3d& X) {
  const double iz = 1.0 / X.z(), iz2 = iz * iz;
  Matrix43d J;
  J << c.fx * iz, 0, -c.fx * X.x() * iz2,  //
      0, c.fy * iz, -c.fy * X.y() * iz2,   //
      c.fx * iz, 0, -c.fx * (X.x() - c.baseline) * iz2,  //
      0, c.fy * iz, -c.fy * X.y() * iz2;
  return J;
}

bool PixelInformation(const StereoFeature& f, Vector4d* z, Matrix4d* W) {
  *z << f.left.uv, f.right.uv;
  if (!z->allFinite()) return false;
  W->setZero();
  for (int k = 0; k < 2; ++k) {
    const Eigen::Matrix2d& S = k == 0 ? f.left.covariance : f.right.covariance;
    if (!S.allFinite()) return false;
    Eigen::LLT<Eigen::Matrix2d> llt(S);
    if (llt.info() != Eigen::Success) return false;
    W->block<2, 2>(2 * k, 2 * k) = llt.solve(Eigen::Matrix2d::Identity());
  }
  return true;
}

class MlSolver final : public MotionSolver {
 public:
  explicit MlSolver(const MlOptions& options) : options_(options) {}
  std::string name() const override { return "ml"; }
  void WriteOptions(cv::FileStorage* fs) const override { vo::WriteOptions(options_, fs); }

 private:
  Status DoSolve(const MotionProblem& problem, MotionEstimate* out) override;

  // Both return false with *reason on failure; on success R, T are refined and
  // *H_motion is the (reduced) motion information at the solution.
  bool Refine3d(const motion3d::PointPairs& pairs, Eigen::Matrix3d* R, Eigen::Vector3d* T,
                Matrix6d* H_motion, double* cost, int* iterations, std::string* reason) const;
  bool RefineReprojection(const MotionProblem& problem, const motion3d::PointPairs& pairs,
                          Eigen::Matrix3d* R, Eigen::Vector3d* T, Matrix6d* H_motion,
                          double* cost, int* iterations, std::string* reason) const;

  double StepSize(const Vector6d& d, const Eigen::Vector3d& T) const {
    // Doc 6.5 p.28: change in Theta (radians) plus fractional change in T.
    return d.head<3>().norm() + d.tail<3>().norm() / std::max(T.norm(), options_.translation_scale);
  }

  MlOptions options_;
};

double Cost3d(const motion3d::PointPairs& pairs, const Eigen::Matrix3d& R,
              const Eigen::Vector3d& T, const std::vector<Eigen::Matrix3d>& W) {
  double c = 0.0;
  for (int i = 0; i < pairs.size(); ++i) {
    const Eigen::Vector3d e = pairs.Q[i] - R * pairs.P[i] - T;
    c += e.dot(W[i] * e);
  }
  return c;
}

bool MlSolver::Refine3d(const motion3d::PointPairs& pairs, Eigen::Matrix3d* R,
                        Eigen::Vector3d* T, Matrix6d* H_motion, double* cost,
                        int* iterations, std::string* reason) const {
  std::vector<Eigen::Matrix3d> W(pairs.size());
  for (int it = 1; it <= options_.max_iterations; ++it) {
    *iterations = it;
    Matrix6d H;
    Vector6d g;
    double c_unused = 0.0;
    if (!motion3d::MatthiesNormalEquations(pairs, *R, *T, &H, &g, &c_unused)) {
      *reason = "non-finite normal equations";
      return false;
    }
    for (int i = 0; i < pairs.size(); ++i) {
      W[i] = (pairs.Sigma_Q[i] + *R * pairs.Sigma_P[i] * R->transpose()).inverse();
    }
    // The same W (and arithmetic) for before/after costs, so that rounding
    // cannot fake an increase near convergence.
    const double c0 = Cost3d(pairs, *R, *T, W);
    Eigen::LDLT<Matrix6d> ldlt(H);
    if (ldlt.info() != Eigen::Success) {
      *reason = "singular normal matrix";
      return false;
    }
    Vector6d d = ldlt.solve(-g);
    if (!d.allFinite()) {
      *reason = "non-finite Gauss-Newton step";
      return false;
    }
    // Step halving guards against an occasional overshoot far from the
    // optimum (not in the thesis; a no-op near convergence).
    double scale = 1.0;
    Eigen::Matrix3d R1;
    Eigen::Vector3d T1;
    double c1 = 0.0;
    for (int h = 0; h < 10; ++h, scale *= 0.5) {
      R1 = NearestRotation(ExpSO3(scale * d.head<3>()) * *R);
      T1 = *T + scale * d.tail<3>();
      c1 = Cost3d(pairs, R1, T1, W);
      if (c1 <= c0 * (1.0 + 1e-12) + 1e-300) break;
    }
    if (!(c1 <= c0 * (1.0 + 1e-12) + 1e-300)) {
      // No descent along a descent direction even for 1/512 of the step: we
      // are at the optimum to rounding, provided the step is already small.
      if (StepSize(d, *T) < kRoundingFloorStep) break;
      std::ostringstream os;
      os << "cost does not decrease (diverging): cost " << c0 << " -> " << c1 << " step "
         << StepSize(d, *T) << " at iteration " << it;
      *reason = os.str();
      return false;
    }
    const double step = StepSize(scale * d, T1);
    *R = R1;
    *T = T1;
    if (step < options_.convergence_threshold) break;
    if (it == options_.max_iterations) {
      std::ostringstream os;
      os << "not converged after " << it << " iterations (last step " << step << ")";
      *reason = os.str();
      return false;
    }
  }
  Vector6d g;
  if (!motion3d::MatthiesNormalEquations(pairs, *R, *T, H_motion, &g, cost)) {
    *reason = "non-finite normal equations at the solution";
    return false;
  }
  return true;
}

// Two-frame bundle adjustment in pixels, the points eliminated by Schur
// complement (see ml.h). Parameters: (dtheta, dT) of T_curr_prev as in the 3-D
// residual, and dX_i of every point in the previous frame.
struct ReprojPoint {
  Vector4d z_prev, z_curr;
  Matrix4d W_prev, W_curr;
  Eigen::Vector3d X;
};

double CostReproj(const StereoCamera& cam, const std::vector<ReprojPoint>& pts,
                  const Eigen::Matrix3d& R, const Eigen::Vector3d& T,
                  const std::vector<Eigen::Vector3d>& X) {
  double c = 0.0;
  for (std::size_t i = 0; i < pts.size(); ++i) {
    const Eigen::Vector3d Y = R * X[i] + T;
    if (!(X[i].z() > 0.0) || !(Y.z() > 0.0)) return std::numeric_limits<double>::infinity();
    const Vector4d rp = Project(cam, X[i]) - pts[i].z_prev;
    const Vector4d rc = Project(cam, Y) - pts[i].z_curr;
    c += rp.dot(pts[i].W_prev * rp) + rc.dot(pts[i].W_curr * rc);
  }
  return c;
}

// Builds the reduced system S dm = -b; returns per-point blocks for
// back-substitution.
void ReprojNormal(const StereoCamera& cam, const std::vector<ReprojPoint>& pts,
                  const Eigen::Matrix3d& R, const Eigen::Vector3d& T,
                  const std::vector<Eigen::Vector3d>& X, Matrix6d* S, Vector6d* b,
                  std::vector<Eigen::Matrix<double, 6, 3>>* Hmx,
                  std::vector<Eigen::Matrix3d>* Hxx_inv, std::vector<Eigen::Vector3d>* gx) {
  S->setZero();
  b->setZero();
  const std::size_t n = pts.size();
  Hmx->resize(n);
  Hxx_inv->resize(n);
  gx->resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    const Eigen::Vector3d RX = R * X[i];
    const Eigen::Vector3d Y = RX + T;
    const Vector4d rp = Project(cam, X[i]) - pts[i].z_prev;
    const Vector4d rc = Project(cam, Y) - pts[i].z_curr;
    const Matrix43d Jp_x = ProjectJacobian(cam, X[i]);
    const Matrix43d Jy = ProjectJacobian(cam, Y);
    Matrix36d dY_dm;
    dY_dm.leftCols<3>() = -Skew(RX);  // d(Exp(dtheta) R X)/d dtheta
    dY_dm.rightCols<3>().setIdentity();
    const Matrix46d Jc_m = Jy * dY_dm;
    const Matrix43d Jc_x = Jy * R;
    const Eigen::Matrix<double, 6, 4> JmW = Jc_m.transpose() * pts[i].W_curr;
    const Matrix6d Hmm = JmW * Jc_m;
    const Eigen::Matrix<double, 6, 3> hmx = JmW * Jc_x;
    const Eigen::Matrix3d hxx = Jp_x.transpose() * pts[i].W_prev * Jp_x +
                                Jc_x.transpose() * pts[i].W_curr * Jc_x;
    const Vector6d gm = JmW * rc;
    const Eigen::Vector3d g_x =
        Jp_x.transpose() * pts[i].W_prev * rp + Jc_x.transpose() * pts[i].W_curr * rc;
    const Eigen::Matrix3d hxx_inv = hxx.inverse();
    *S += Hmm - hmx * hxx_inv * hmx.transpose();
    *b += gm - hmx * hxx_inv * g_x;
    (*Hmx)[i] = hmx;
    (*Hxx_inv)[i] = hxx_inv;
    (*gx)[i] = g_x;
  }
}

bool MlSolver::RefineReprojection(const MotionProblem& problem,
                                  const motion3d::PointPairs& pairs, Eigen::Matrix3d* R,
                                  Eigen::Vector3d* T, Matrix6d* H_motion, double* cost,
                                  int* iterations, std::string* reason) const {
  const StereoCamera& cam = *problem.camera;
  std::vector<ReprojPoint> pts(pairs.size());
  std::vector<Eigen::Vector3d> X(pairs.size());
  for (int i = 0; i < pairs.size(); ++i) {
    const int k = pairs.index[i];
    if (!PixelInformation((*problem.prev)[k], &pts[i].z_prev, &pts[i].W_prev) ||
        !PixelInformation((*problem.curr)[k], &pts[i].z_curr, &pts[i].W_curr)) {
      *reason = "non-finite pixel observation or 2x2 covariance not positive definite at "
                "correspondence " + std::to_string(k);
      return false;
    }
    if (!(pairs.P[i].z() > 0.0) || !(pairs.Q[i].z() > 0.0)) {
      *reason = "point behind the camera at correspondence " + std::to_string(k);
      return false;
    }
    X[i] = pairs.P[i];
  }
  Matrix6d S;
  Vector6d b;
  std::vector<Eigen::Matrix<double, 6, 3>> Hmx;
  std::vector<Eigen::Matrix3d> Hxx_inv;
  std::vector<Eigen::Vector3d> gx;
  std::vector<Eigen::Vector3d> X1(X.size());
  for (int it = 1; it <= options_.max_iterations; ++it) {
    *iterations = it;
    const double c0 = CostReproj(cam, pts, *R, *T, X);
    if (!std::isfinite(c0)) {
      *reason = "point behind the camera at the initial motion";
      return false;
    }
    ReprojNormal(cam, pts, *R, *T, X, &S, &b, &Hmx, &Hxx_inv, &gx);
    Eigen::LDLT<Matrix6d> ldlt(S);
    if (ldlt.info() != Eigen::Success || !S.allFinite()) {
      *reason = "singular reduced normal matrix";
      return false;
    }
    const Vector6d d = ldlt.solve(-b);
    if (!d.allFinite()) {
      *reason = "non-finite Gauss-Newton step";
      return false;
    }
    double scale = 1.0, c1 = 0.0;
    Eigen::Matrix3d R1;
    Eigen::Vector3d T1;
    for (int h = 0; h < 10; ++h, scale *= 0.5) {
      const Vector6d ds = scale * d;
      R1 = NearestRotation(ExpSO3(ds.head<3>()) * *R);
      T1 = *T + ds.tail<3>();
      for (std::size_t i = 0; i < X.size(); ++i) {
        X1[i] = X[i] - Hxx_inv[i] * (gx[i] + Hmx[i].transpose() * d) * scale;
      }
      c1 = CostReproj(cam, pts, R1, T1, X1);
      if (c1 <= c0 * (1.0 + 1e-12) + 1e-300) break;
    }
    if (!(c1 <= c0 * (1.0 + 1e-12) + 1e-300)) {
      if (StepSize(d, *T) < kRoundingFloorStep) break;
      std::ostringstream os;
      os << "reprojection cost does not decrease (diverging): cost " << c0 << " -> " << c1
         << " step " << StepSize(d, *T) << " at iteration " << it;
      *reason = os.str();
      return false;
    }
    const double step = StepSize(scale * d, T1);
    *R = R1;
    *T = T1;
    X.swap(X1);
    if (step < options_.convergence_threshold) break;
    if (it == options_.max_iterations) {
      std::ostringstream os;
      os << "not converged after " << it << " iterations (last step " << step << ")";
      *reason = os.str();
      return false;
    }
  }
  ReprojNormal(cam, pts, *R, *T, X, H_motion, &b, &Hmx, &Hxx_inv, &gx);
  *cost = CostReproj(cam, pts, *R, *T, X);
  return H_motion->allFinite() && std::isfinite(*cost);
}

Status MlSolver::DoSolve(const MotionProblem& problem, MotionEstimate* out) {
  motion3d::PointPairs pairs;
  std::string reason;
  auto fail = [&](const std::string& why) {
    out->success = false;
    out->covariance_valid = false;
    out->failure_reason = "ml: " + why;
    return OkStatus();
  };
  if (!motion3d::GatherPointPairs(problem, &pairs, &reason)) return fail(reason);
  out->num_inliers = pairs.size();
  if (pairs.size() < options_.min_points) {
    return fail("only " + std::to_string(pairs.size()) + " inlier points, need " +
                std::to_string(options_.min_points));
  }
  if (!motion3d::CheckNonDegenerate(pairs.P, "previous", &reason) ||
      !motion3d::CheckNonDegenerate(pairs.Q, "current", &reason)) {
    return fail(reason);
  }

  // Start: the previous solver's estimate, else our own closed-form fit
  // (Doc 6.5 p.25: step 5 seeds step 6).
  Eigen::Isometry3d T_prev_curr0;
  if (problem.initial != nullptr && problem.initial->success &&
      problem.initial->T_prev_curr.matrix().allFinite()) {
    T_prev_curr0 = problem.initial->T_prev_curr;
  } else {
    SchonemannOptions so;
    so.weighting = options_.initial_weighting;
    so.min_points = options_.min_points;
    so.max_rotation_sigma = 0.0;  // observability is checked below on Sigma_M
    so.max_translation_sigma = 0.0;
    auto solver = MakeSchonemannSolver(so);
    if (!solver.ok()) return solver.status();
    MotionEstimate init;
    VO_RETURN_IF_ERROR((*solver)->Solve(problem, &init));
    if (!init.success) return fail("initial fit failed: " + init.failure_reason);
    T_prev_curr0 = init.T_prev_curr;
  }
  const Eigen::Isometry3d T_curr_prev0 = T_prev_curr0.inverse();
  Eigen::Matrix3d R = NearestRotation(T_curr_prev0.linear());
  Eigen::Vector3d T = T_curr_prev0.translation();

  Matrix6d H;
  double cost = 0.0;
  int iterations = 0;
  const bool ok = options_.residual == "3d"
                      ? Refine3d(pairs, &R, &T, &H, &cost, &iterations, &reason)
                      : RefineReprojection(problem, pairs, &R, &T, &H, &cost, &iterations,
                                           &reason);
  out->iterations = iterations;
  if (!ok) return fail(reason);
  if (!R.allFinite() || !T.allFinite()) return fail("non-finite motion");
  Matrix6d cov;
  if (!motion3d::MatthiesCovarianceToRight(H, T, &cov)) {
    return fail("singular information matrix at the solution (degenerate points)");
  }
  if (!motion3d::CheckObservable(cov, options_.max_rotation_sigma,
                                 options_.max_translation_sigma, &reason)) {
    return fail(reason);
  }
  Eigen::Isometry3d T_curr_prev = Eigen::Isometry3d::Identity();
  T_curr_prev.linear() = R;
  T_curr_prev.translation() = T;
  out->T_prev_curr = T_curr_prev.inverse();
  out->covariance = cov;
  out->covariance_valid = true;
  out->cost = cost;
  out->success = true;
  return OkStatus();
}

}  // namespace
}  // namespace internal

StatusOr<std::unique_ptr<MotionSolver>> MakeMlSolver(const MlOptions& options) {
  VO_RETURN_IF_ERROR(options.Validate());
  return std::unique_ptr<MotionSolver>(new internal::MlSolver(options));
}

}  // namespace vo
