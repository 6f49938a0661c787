// Copyright (c) 2026 The vo authors. BSD-3-Clause.
//
// Closed-form weighted absolute orientation (Doc 6.5 p.25 step 5, p.27) and the
// 3-D building blocks shared with the ML and LM solvers.
#include "vo/motion_solver/schonemann.h"

#include <algorithm>
#include <cmath>
#include <sstream>

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <Eigen/SVD>

#include "motion_solver/motion3d.h"
#include "vo/geometry/so3.h"

namespace vo {
namespace internal {
namespace motion3d {
namespace {

bool AllFinite(const Eigen::MatrixXd& m) { return m.allFinite(); }

bool IsSpd(const Eigen::Matrix3d& S) {
  if (!S.allFinite()) return false;
  if ((S - S.transpose()).cwiseAbs().maxCoeff() > 1e-9 * std::max(1e-300, S.cwiseAbs().maxCoeff()))
    return false;
  Eigen::LLT<Eigen::Matrix3d> llt(S);
  return llt.info() == Eigen::Success;
}

}  // namespace

double SpdDeterminant(const Eigen::Matrix3d& S) {
  Eigen::LLT<Eigen::Matrix3d> llt(S);
  const Eigen::Matrix3d L = llt.matrixL();
  const double d = L(0, 0) * L(1, 1) * L(2, 2);
  return d * d;
}

bool GatherPointPairs(const MotionProblem& problem, PointPairs* pairs, std::string* reason) {
  *pairs = PointPairs();
  const auto& prev = *problem.prev;
  const auto& curr = *problem.curr;
  const auto& inlier = *problem.inlier;
  for (std::size_t i = 0; i < prev.size(); ++i) {
    if (!inlier[i]) continue;
    const StereoFeature& a = prev[i];
    const StereoFeature& b = curr[i];
    if (!AllFinite(a.p_cam) || !AllFinite(b.p_cam)) {
      *reason = "non-finite 3-D point at correspondence " + std::to_string(i);
      return false;
    }
    if (!IsSpd(a.covariance) || !IsSpd(b.covariance)) {
      *reason = "3-D covariance at correspondence " + std::to_string(i) +
                " is non-finite, asymmetric or not positive definite";
      return false;
    }
    pairs->index.push_back(static_cast<int>(i));
    pairs->P.push_back(a.p_cam);
    pairs->Q.push_back(b.p_cam);
    pairs->Sigma_P.push_back(a.covariance);
    pairs->Sigma_Q.push_back(b.covariance);
  }
  return true;
}

bool CheckNonDegenerate(const std::vector<Eigen::Vector3d>& points, const std::string& which,
                        std::string* reason) {
  if (points.size() < 3) {
    *reason = "fewer than 3 " + which + " points";
    return false;
  }
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  double range = 0.0;
  for (const auto& p : points) {
    mean += p;
    range = std::max(range, p.norm());
  }
  mean /= static_cast<double>(points.size());
  Eigen::Matrix3d C = Eigen::Matrix3d::Zero();
  for (const auto& p : points) C += (p - mean) * (p - mean).transpose();
  C /= static_cast<double>(points.size());
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(C);
  const Eigen::Vector3d ev = es.eigenvalues().cwiseMax(0.0);  // ascending
  const double s1 = std::sqrt(ev(2)), s2 = std::sqrt(ev(1));
  // Coincident: extent below 1e-6 of the distance to the camera (and 1 um).
  if (s1 <= 1e-6 * std::max(1.0, range)) {
    *reason = which + " points are (nearly) coincident (extent " + std::to_string(s1) + " m)";
    return false;
  }
  // Collinear: the second principal extent vanishes relative to the first;
  // the rotation about that line is then undetermined.
  if (s2 <= 1e-6 * s1) {
    *reason = which + " points are collinear";
    return false;
  }
  return true;
}

bool GatherRigidPairs(const MotionProblem& problem, int min_points, PointPairs* pairs,
                      int* num_inliers, std::string* reason) {
  if (!GatherPointPairs(problem, pairs, reason)) return false;
  *num_inliers = pairs->size();
  if (pairs->size() < min_points) {
    *reason = "only " + std::to_string(pairs->size()) + " inlier points, need " +
              std::to_string(min_points);
    return false;
  }
  return CheckNonDegenerate(pairs->P, "previous", reason) &&
         CheckNonDegenerate(pairs->Q, "current", reason);
}

bool WeightedAbsoluteOrientation(const std::vector<Eigen::Vector3d>& P,
                                 const std::vector<Eigen::Vector3d>& Q,
                                 const std::vector<double>& w, Eigen::Matrix3d* R,
                                 Eigen::Vector3d* T, std::string* reason) {
  if (P.size() != Q.size() || P.size() != w.size()) {
    *reason = "internal: point and weight counts differ";
    return false;
  }
  if (P.size() < 3) {
    *reason = "fewer than 3 points for absolute orientation";
    return false;
  }
  double sw = 0.0;
  Eigen::Vector3d swP = Eigen::Vector3d::Zero(), swQ = Eigen::Vector3d::Zero();
  Eigen::Matrix3d swQP = Eigen::Matrix3d::Zero();
  for (std::size_t i = 0; i < P.size(); ++i) {
    if (!(w[i] > 0.0) || !std::isfinite(w[i])) {
      *reason = "non-positive or non-finite weight";
      return false;
    }
    sw += w[i];
    swP += w[i] * P[i];
    swQ += w[i] * Q[i];
    swQP += w[i] * Q[i] * P[i].transpose();
  }
  // Doc 6.5 p.27: E = sum w Q P^T - (sum w Q)(sum w P)^T / sum w.
  const Eigen::Matrix3d E = swQP - swQ * swP.transpose() / sw;
  if (!E.allFinite()) {
    *reason = "non-finite cross-covariance";
    return false;
  }
  Eigen::JacobiSVD<Eigen::Matrix3d> svd(E, Eigen::ComputeFullU | Eigen::ComputeFullV);
  const Eigen::Vector3d s = svd.singularValues();
  // Rank >= 2 is needed for a unique rotation (the third axis follows from the
  // det fix); relative tolerance on the singular values.
  if (!(s(0) > 0.0) || s(1) <= 1e-12 * s(0)) {
    *reason = "degenerate cross-covariance (points coincident or collinear)";
    return false;
  }
  Eigen::Matrix3d D = Eigen::Matrix3d::Identity();
  // Proper rotation: a reflection would minimise the cost for (near) planar or
  // very noisy data; flip the weakest axis instead (Umeyama's det fix).
  if ((svd.matrixU() * svd.matrixV().transpose()).determinant() < 0.0) D(2, 2) = -1.0;
  *R = svd.matrixU() * D * svd.matrixV().transpose();
  *T = (swQ - *R * swP) / sw;
  return R->allFinite() && T->allFinite();
}

bool MatthiesNormalEquations(const PointPairs& pairs, const Eigen::Matrix3d& R,
                             const Eigen::Vector3d& T, Matrix6d* H, Vector6d* g,
                             double* cost, std::vector<Vector6d>* scores) {
  H->setZero();
  g->setZero();
  *cost = 0.0;
  if (scores != nullptr) scores->clear();
  for (int i = 0; i < pairs.size(); ++i) {
    const Eigen::Vector3d RP = R * pairs.P[i];
    const Eigen::Vector3d e = pairs.Q[i] - RP - T;
    // Covariance of e (Doc 6.5 p.25, Matthies p.23): Sigma_Q + R Sigma_P R^T.
    const Eigen::Matrix3d C = pairs.Sigma_Q[i] + R * pairs.Sigma_P[i] * R.transpose();
    Eigen::LLT<Eigen::Matrix3d> llt(C);
    if (llt.info() != Eigen::Success) return false;
    const Eigen::Matrix3d W = llt.solve(Eigen::Matrix3d::Identity());
    Eigen::Matrix<double, 3, 6> J;
    J.leftCols<3>() = Skew(RP);   // d e / d dtheta: -d(R P)/d dtheta = +[R P]x
    J.rightCols<3>() = -Eigen::Matrix3d::Identity();
    const Eigen::Matrix<double, 6, 3> JtW = J.transpose() * W;
    *H += JtW * J;
    const Vector6d score = JtW * e;
    *g += score;
    if (scores != nullptr) scores->push_back(score);
    *cost += e.dot(W * e);
  }
  return H->allFinite() && g->allFinite() && std::isfinite(*cost);
}

Matrix6d MatthiesToRightPerturbation(const Eigen::Vector3d& T_matthies) {
  Matrix6d A = Matrix6d::Zero();
  A.topLeftCorner<3, 3>() = -Eigen::Matrix3d::Identity();
  A.bottomLeftCorner<3, 3>() = -Skew(T_matthies);
  A.bottomRightCorner<3, 3>() = -Eigen::Matrix3d::Identity();
  return A;
}

bool MatthiesCovarianceToRight(const Matrix6d& H, const Eigen::Vector3d& T_matthies,
                               Matrix6d* covariance) {
  Eigen::LLT<Matrix6d> llt(H);
  if (llt.info() != Eigen::Success) return false;
  // Reject numerically singular H too (LLT may "succeed" on a tiny pivot).
  Eigen::SelfAdjointEigenSolver<Matrix6d> es(H);
  if (!(es.eigenvalues()(0) > 1e-12 * es.eigenvalues()(5))) return false;
  const Matrix6d Sigma_M = llt.solve(Matrix6d::Identity());  // thesis B.11
  const Matrix6d A = MatthiesToRightPerturbation(T_matthies);
  Matrix6d S = A * Sigma_M * A.transpose();
  *covariance = 0.5 * (S + S.transpose());
  return covariance->allFinite();
}

bool CheckObservable(const Matrix6d& covariance, double max_rotation_sigma,
                     double max_translation_sigma, std::string* reason) {
  double rot = 0.0, trans = 0.0;
  for (int k = 0; k < 3; ++k) {
    rot = std::max(rot, covariance(k, k));
    trans = std::max(trans, covariance(k + 3, k + 3));
  }
  rot = std::sqrt(rot);
  trans = std::sqrt(trans);
  std::ostringstream os;
  if (max_rotation_sigma > 0.0 && !(rot <= max_rotation_sigma)) {
    os << "motion not observable: rotation sigma " << rot << " rad > max_rotation_sigma "
       << max_rotation_sigma;
    *reason = os.str();
    return false;
  }
  if (max_translation_sigma > 0.0 && !(trans <= max_translation_sigma)) {
    os << "motion not observable: translation sigma " << trans
       << " m > max_translation_sigma " << max_translation_sigma;
    *reason = os.str();
    return false;
  }
  return true;
}

}  // namespace motion3d
}  // namespace internal

namespace internal {
namespace {

class SchonemannSolver final : public MotionSolver {
 public:
  explicit SchonemannSolver(const SchonemannOptions& options) : options_(options) {}
  std::string name() const override { return "schonemann"; }
  ResidualSpace residual_space() const override { return ResidualSpace::kPoints3d; }
  void WriteOptions(cv::FileStorage* fs) const override { vo::WriteOptions(options_, fs); }

 private:
  Status DoSolve(const MotionProblem& problem, MotionEstimate* out) override;
  SchonemannOptions options_;
};

Status SchonemannSolver::DoSolve(const MotionProblem& problem, MotionEstimate* out) {
  motion3d::PointPairs pairs;
  std::string reason;
  auto fail = [&](const std::string& why) {
    out->success = false;
    out->covariance_valid = false;
    out->failure_reason = "schonemann: " + why;
    return OkStatus();
  };
  if (!motion3d::GatherRigidPairs(problem, options_.min_points, &pairs, &out->num_inliers,
                                  &reason)) {
    return fail(reason);
  }
  std::vector<double> w(pairs.size(), 1.0);
  for (int i = 0; i < pairs.size(); ++i) {
    if (options_.weighting == "covariance") {
      // Doc 6.5 p.25/27: w = 1 / (det Sigma_v,i + det Sigma_v,i+1).
      // det from the Cholesky factor: the direct 3x3 formula loses the sign
      // for the very elongated covariances of far points.
      w[i] = 1.0 / (motion3d::SpdDeterminant(pairs.Sigma_P[i]) +
                    motion3d::SpdDeterminant(pairs.Sigma_Q[i]));
    } else if (options_.weighting == "yang") {
      // Doc 6.5 p.27: Yang's w = 1 / (|Q_i+1| + |P_i|).
      w[i] = 1.0 / (pairs.Q[i].norm() + pairs.P[i].norm());
    }
    if (!(w[i] > 0.0) || !std::isfinite(w[i])) {
      return fail("non-finite weight at correspondence " + std::to_string(pairs.index[i]));
    }
  }
  // Normalise the weights (det Sigma can be ~1e-20 m^6): no effect on the
  // solution, keeps the sums well scaled.
  double wmax = *std::max_element(w.begin(), w.end());
  for (double& x : w) x /= wmax;
  Eigen::Matrix3d R;
  Eigen::Vector3d T;
  if (!motion3d::WeightedAbsoluteOrientation(pairs.P, pairs.Q, w, &R, &T, &reason)) {
    return fail(reason);
  }
  // (R, T) = T_curr_prev (Q = R P + T); the estimate is T_prev_curr.
  Eigen::Isometry3d T_curr_prev = Eigen::Isometry3d::Identity();
  T_curr_prev.linear() = R;
  T_curr_prev.translation() = T;
  out->T_prev_curr = T_curr_prev.inverse();
  double cost = 0.0;
  for (int i = 0; i < pairs.size(); ++i) cost += w[i] * (pairs.Q[i] - R * pairs.P[i] - T).squaredNorm();
  out->cost = cost;

  // Covariance of this weighted least-squares estimator to first order (the
  // "sandwich" H^-1 B H^-1): with J = [ [R P]x , -I ] (schonemann.h) and
  // C = Sigma_Q + R Sigma_P R^T, H = sum w J^T J and B = sum w^2 J^T C J.
  // Unlike Sigma_M (which assumes the ML weights W = C^-1) it stays honest for
  // the scalar weights of Doc 6.5 p.27.
  Matrix6d Hw = Matrix6d::Zero(), B = Matrix6d::Zero();
  for (int i = 0; i < pairs.size(); ++i) {
    Eigen::Matrix<double, 3, 6> J;
    J.leftCols<3>() = Skew(R * pairs.P[i]);
    J.rightCols<3>() = -Eigen::Matrix3d::Identity();
    const Eigen::Matrix3d C = pairs.Sigma_Q[i] + R * pairs.Sigma_P[i] * R.transpose();
    Hw += w[i] * J.transpose() * J;
    B += w[i] * w[i] * J.transpose() * C * J;
  }
  Eigen::LDLT<Matrix6d> ldlt(Hw);
  Eigen::SelfAdjointEigenSolver<Matrix6d> es(Hw);
  if (ldlt.info() != Eigen::Success || !(es.eigenvalues()(0) > 1e-12 * es.eigenvalues()(5))) {
    return fail("singular normal matrix (degenerate point configuration)");
  }
  const Matrix6d Hinv = ldlt.solve(Matrix6d::Identity());
  const Matrix6d A = motion3d::MatthiesToRightPerturbation(T);
  Matrix6d cov = A * Hinv * B * Hinv * A.transpose();
  cov = 0.5 * (cov + cov.transpose());
  if (!cov.allFinite()) return fail("non-finite covariance");
  if (!motion3d::CheckObservable(cov, options_.max_rotation_sigma,
                                 options_.max_translation_sigma, &reason)) {
    return fail(reason);
  }
  out->covariance = cov;
  out->covariance_valid = true;
  out->iterations = 1;
  out->success = true;
  return OkStatus();
}

}  // namespace
}  // namespace internal

StatusOr<std::unique_ptr<MotionSolver>> MakeSchonemannSolver(const SchonemannOptions& options) {
  VO_RETURN_IF_ERROR(options.Validate());
  return std::unique_ptr<MotionSolver>(new internal::SchonemannSolver(options));
}

}  // namespace vo
