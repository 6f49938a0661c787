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
#include <cstdint>
#include <limits>
#include <sstream>

#include <Eigen/Cholesky>
#include <Eigen/LU>
#include <Eigen/QR>
#include <Eigen/Eigenvalues>

#include "geometry/robust_covariance.h"
#include "geometry/stereo_projection.h"
#include "motion_solver/disparity_offset_prior.h"
#include "motion_solver/motion3d.h"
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
// No trial step (down to 1/512 of Gauss-Newton's) lowers the cost, but the
// cost is flat to 1e-4 relative and the step below 10x the rounding floor:
// the fit sits at the bottom of a flat valley, where the linearisation no
// longer predicts the last digits (issue 12: on a town corner best.yaml's
// fit reached cost 4345.188 at iteration 11 and a 4e-4 step gave 4345.193;
// on KITTI-06 at 3x speed 21078.56 -> 21079.60 at a 2.4e-4 step; both were
// reported as diverging and the frames failed).
inline bool FlatToRounding(double c0, double c1, double step) {
  return std::isfinite(c1) && std::abs(c1 - c0) <= 1e-4 * std::abs(c0) &&
         step < 10.0 * kRoundingFloorStep;
}

// The stereo projection and its Jacobian (src/geometry/stereo_projection.h).
Vector4d Project(const StereoCamera& c, const Eigen::Vector3d& X) { return StereoProject(c, X); }
Matrix43d ProjectJacobian(const StereoCamera& c, const Eigen::Vector3d& X) {
  return StereoProjectJacobian(c, X);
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

// The sandwich covariance of a fit in Matthies' parameters (dtheta, dT) of
// T_curr_prev (geometry/robust_covariance.h), when it could be formed.
struct RobustFit {
  bool valid = false;
  Matrix6d covariance = Matrix6d::Zero();
};

class MlSolverImpl final : public MlSolver {
 public:
  explicit MlSolverImpl(const MlOptions& options) : options_(options) { Reset(); }
  std::string name() const override { return "ml"; }
  ResidualSpace residual_space() const override {
    return options_.residual == "reprojection" ? ResidualSpace::kImage : ResidualSpace::kPoints3d;
  }
  bool refines_initial() const override { return true; }
  double disparity_offset() const override { return offset_.mean(); }
  double disparity_offset_sigma() const override { return offset_.sigma(); }
  void Reset() override {
    offset_.Reset(options_.disparity_offset_initial, options_.disparity_offset_sigma,
                  options_.disparity_offset_deadband);
  }
  void WriteOptions(cv::FileStorage* fs) const override { vo::WriteOptions(options_, fs); }

 private:
  Status DoSolve(const MotionProblem& problem, MotionEstimate* out) override;

  // Both return false with *reason on failure; on success R, T are refined and
  // *H_motion is the (reduced) motion information at the solution.
  // *robust (null unless covariance_scaling is "sandwich"): the fit's sandwich
  // covariance, computed only when asked for.
  bool Refine3d(const motion3d::PointPairs& pairs, Eigen::Matrix3d* R, Eigen::Vector3d* T,
                Matrix6d* H_motion, RobustFit* robust, double* cost, int* iterations,
                std::string* reason) const;
  bool RefineReprojection(const MotionProblem& problem, const motion3d::PointPairs& pairs,
                          Eigen::Matrix3d* R, Eigen::Vector3d* T, Matrix6d* H_motion,
                          RobustFit* robust, double* cost, int* iterations, int* dropped,
                          std::string* reason) const;
  // *dropped: points that left the reprojection problem (DropEscapedPoints).
  // The same with the disparity offset as a 7th parameter (ml.h); *delta in (the
  // prior mean, with prior_info) / out,
  // *frame_info = this frame's information on delta (px^-2).
  bool RefineReprojectionOffset(const MotionProblem& problem, const motion3d::PointPairs& pairs,
                                double prior_info,
                                Eigen::Matrix3d* R, Eigen::Vector3d* T, double* delta,
                                Matrix6d* H_motion, RobustFit* robust, double* frame_info,
                                double* cost, int* iterations, int* dropped,
                                std::string* reason) const;

  double StepSize(const Vector6d& d, const Eigen::Vector3d& T) const {
    // Doc 6.5 p.28: change in Theta (radians) plus fractional change in T.
    return d.head<3>().norm() + d.tail<3>().norm() / std::max(T.norm(), options_.translation_scale);
  }

  MlOptions options_;
  // Disparity-offset state (disparity_offset_prior.h).
  DisparityOffsetPrior offset_;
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

bool MlSolverImpl::Refine3d(const motion3d::PointPairs& pairs, Eigen::Matrix3d* R,
                        Eigen::Vector3d* T, Matrix6d* H_motion, RobustFit* robust,
                        double* cost, int* iterations, std::string* reason) const {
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
      if (StepSize(d, *T) < kRoundingFloorStep || FlatToRounding(c0, c1, StepSize(d, *T))) break;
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
  std::vector<Vector6d> scores;
  if (!motion3d::MatthiesNormalEquations(pairs, *R, *T, H_motion, &g, cost,
                                         robust != nullptr ? &scores : nullptr)) {
    *reason = "non-finite normal equations at the solution";
    return false;
  }
  if (robust != nullptr) {
    SandwichMeat<6> meat;
    for (const Vector6d& s : scores) meat.Add(s);
    robust->valid = SandwichCovariance<6>(*H_motion, meat, &robust->covariance);
  }
  return true;
}

// A cost already computed at the current parameters (the Gauss-Newton loops
// below), or none.
class KnownCost {
 public:
  template <class F>
  double Or(F&& compute) const {
    return known_ ? value_ : compute();
  }
  void Set(double c) {
    value_ = c;
    known_ = true;
  }
  void Forget() { known_ = false; }

 private:
  double value_ = 0.0;
  bool known_ = false;
};

// Two-frame bundle adjustment in pixels, the points eliminated by Schur
// complement (see ml.h). Parameters: (dtheta, dT) of T_curr_prev as in the 3-D
// residual, and dX_i of every point in the previous frame.
struct ReprojPoint {
  Vector4d z_prev, z_curr;
  Matrix4d W_prev, W_curr;
  Matrix4d U_prev, U_curr;  // W = U^T U (whitening)
  Eigen::Vector3d X;
};

bool Whitening(ReprojPoint* p) {
  for (int f = 0; f < 2; ++f) {
    Eigen::LLT<Matrix4d> llt(f == 0 ? p->W_prev : p->W_curr);
    if (llt.info() != Eigen::Success) return false;
    (f == 0 ? p->U_prev : p->U_curr) = llt.matrixU();
  }
  return true;
}

// The pixel observations (whitened) and the initial previous-frame points of
// the two-frame bundle adjustment; false with a reason on unusable input.
bool PrepareReprojection(const MotionProblem& problem, const motion3d::PointPairs& pairs,
                         std::vector<ReprojPoint>* pts_out, std::vector<Eigen::Vector3d>* X_out,
                         std::string* reason) {
  std::vector<ReprojPoint>& pts = *pts_out;
  std::vector<Eigen::Vector3d>& X = *X_out;
  pts.assign(pairs.size(), ReprojPoint());
  X.assign(pairs.size(), Eigen::Vector3d::Zero());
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
    if (!Whitening(&pts[i])) {
      *reason = "pixel information not positive definite at correspondence " +
                std::to_string(k);
      return false;
    }
  }
  return true;
}

// A point's back-substituted Gauss-Newton update, unless it would take the
// point behind either camera (a far point's depth is weakly constrained, so
// its linearised update can overshoot through infinity): then the point keeps
// its value for this trial step, and the line search sees a finite cost
// (issue 12: a converging best.yaml fit reported "diverging" on a town
// corner, cost -> inf at a 4e-4 step).
Eigen::Vector3d UpdatedPoint(const Eigen::Vector3d& X, const Eigen::Vector3d& dx,
                             const Eigen::Matrix3d& R, const Eigen::Vector3d& T) {
  const Eigen::Vector3d X1 = X - dx;
  if (X1.allFinite() && X1.z() > 0.0 && (R * X1 + T).z() > 0.0) return X1;
  return X;
}

// A point whose Gauss-Newton update would take it behind a camera (or past
// infinity: its depth beyond a disparity of 1e-3 px) has no finite optimum for
// this motion: its observations disagree with every nearby motion, and the
// reduced step, which assumes the point moves, no longer descends once it is
// held (session 9, issue 12: highway seeds 2 and 3, a 4 px-disparity point at
// 97 m walked to a depth of 1e28 m and every later step was reported as
// "diverging"). Such points leave the problem; returns how many left.
template <int K>
int DropEscapedPoints(const StereoCamera& cam, const Eigen::Matrix<double, K, 1>& d,
                      const Eigen::Matrix3d& R, const Eigen::Vector3d& T,
                      std::vector<ReprojPoint>* pts, std::vector<Eigen::Vector3d>* X,
                      const std::vector<Eigen::Matrix<double, K, 3>>& Hmx,
                      const std::vector<Eigen::Matrix3d>& Hxx_inv,
                      const std::vector<Eigen::Vector3d>& gx) {
  const double max_depth = cam.fx * std::abs(cam.baseline) / 1e-3;
  const Eigen::Matrix3d R1 = NearestRotation(ExpSO3(d.template head<3>()) * R);
  const Eigen::Vector3d T1 = T + d.template segment<3>(3);
  std::size_t kept = 0;
  for (std::size_t i = 0; i < X->size(); ++i) {
    const Eigen::Vector3d& Xi = (*X)[i];
    const Eigen::Vector3d dx = Hxx_inv[i] * (gx[i] + Hmx[i].transpose() * d);
    const bool escaped = !(Xi.z() < max_depth) ||
                         (dx.allFinite() && !dx.isZero(0.0) && UpdatedPoint(Xi, dx, R1, T1) == Xi);
    if (escaped) continue;
    (*pts)[kept] = (*pts)[i];
    (*X)[kept] = Xi;
    ++kept;
  }
  const int dropped = static_cast<int>(X->size() - kept);
  pts->resize(kept);
  X->resize(kept);
  return dropped;
}

// The line search found no descent: drop the escaped points and retry the
// iteration when that leaves a problem to solve (at least min_points and an
// iteration to spare); true = retry. X1 (the trial points) follows X's size.
template <int K>
bool RetryWithoutEscapedPoints(const StereoCamera& cam, const Eigen::Matrix<double, K, 1>& d,
                               const Eigen::Matrix3d& R, const Eigen::Vector3d& T,
                               bool iteration_left, int min_points,
                               std::vector<ReprojPoint>* pts, std::vector<Eigen::Vector3d>* X,
                               std::vector<Eigen::Vector3d>* X1,
                               const std::vector<Eigen::Matrix<double, K, 3>>& Hmx,
                               const std::vector<Eigen::Matrix3d>& Hxx_inv,
                               const std::vector<Eigen::Vector3d>& gx, int* dropped) {
  const int gone = DropEscapedPoints<K>(cam, d, R, T, pts, X, Hmx, Hxx_inv, gx);
  X1->resize(X->size());
  *dropped += gone;
  return gone > 0 && static_cast<int>(X->size()) >= min_points && iteration_left;
}

// fn(i) for i in [0, n) in chunks on `runner`; fn writes only point i's slots.
template <class Fn>
void ForEachPoint(const TaskRunner& runner, std::size_t n, Fn&& fn) {
  const int count = static_cast<int>(n);
  RunChunks(runner, count, TaskChunks(runner, count, 32), [&](int, int begin, int end) {
    for (int i = begin; i < end; ++i) fn(static_cast<std::size_t>(i));
  });
}

// The sum over points of term(i, &behind) in point order: infinity at the
// first point that is behind a camera (as one serial pass would return).
template <class Term>
double SumOverPoints(const TaskRunner& runner, std::size_t n, Term&& term) {
  thread_local std::vector<double> terms;
  thread_local std::vector<std::uint8_t> behind;
  terms.resize(n);
  behind.resize(n);
  std::vector<double>& t = terms;
  std::vector<std::uint8_t>& bad = behind;
  ForEachPoint(runner, n, [&](std::size_t i) {
    bool b = false;
    t[i] = term(i, &b);
    bad[i] = b ? 1 : 0;
  });
  double c = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    if (bad[i]) return std::numeric_limits<double>::infinity();
    c += t[i];
  }
  return c;
}

double CostReproj(const TaskRunner& runner, const StereoCamera& cam,
                  const std::vector<ReprojPoint>& pts, const Eigen::Matrix3d& R,
                  const Eigen::Vector3d& T, const std::vector<Eigen::Vector3d>& X) {
  return SumOverPoints(runner, pts.size(), [&](std::size_t i, bool* behind) {
    const Eigen::Vector3d Y = R * X[i] + T;
    if (!(X[i].z() > 0.0) || !(Y.z() > 0.0)) {
      *behind = true;
      return 0.0;
    }
    const Vector4d rp = Project(cam, X[i]) - pts[i].z_prev;
    const Vector4d rc = Project(cam, Y) - pts[i].z_curr;
    return rp.dot(pts[i].W_prev * rp) + rc.dot(pts[i].W_curr * rc);
  });
}

// An orthonormal basis of the column space of the 8x3 whitened point Jacobian
// A (Gram-Schmidt, each column orthogonalised twice: "twice is enough" keeps
// Q orthogonal to rounding for the conditioning of far points, whose depth
// column is nearly a combination of the other two). A direction with no
// length left (a rank-deficient A) gets a zero column, so that Q Q^T is the
// projector onto A's column space. Session 9 (issue 17): Eigen's
// HouseholderQR of a fixed 8x3 runs its generic dynamic-block code; this
// fixed-size form gave the same projection (kitti-06 t_err to 4 digits) for a
// third of ml's time.
Eigen::Matrix<double, 8, 3> OrthonormalColumnBasis(const Eigen::Matrix<double, 8, 3>& A) {
  Eigen::Matrix<double, 8, 3> Q;
  const double tiny = 1e-12 * A.norm();
  for (int j = 0; j < 3; ++j) {
    Eigen::Matrix<double, 8, 1> v = A.col(j);
    for (int pass = 0; pass < 2; ++pass) {
      for (int i = 0; i < j; ++i) v -= Q.col(i).dot(v) * Q.col(i);
    }
    const double n = v.norm();
    if (n > tiny) {
      Q.col(j) = v / n;
    } else {
      Q.col(j).setZero();
    }
  }
  return Q;
}

// Adds one point's contribution to the reduced (point-eliminated) system of
// the two-frame bundle adjustment with K motion parameters: the Schur
// complement B^T (I - A (A^T A)^-1 A^T) B and B^T (I - ...) r of the whitened
// stacks A = d r / d X, B = d r / d m, r over both frames, computed as the
// projection onto the complement of A's column space by QR so that it stays
// positive semidefinite. The textbook Hmm - hmx hxx^-1 hmx^T cancels
// catastrophically for far points (hxx is nearly singular in depth), which
// made S indefinite: "singular reduced normal matrix" and Gauss-Newton steps
// that do not descend (seen on KITTI).
// Also returns the point's blocks for the back-substitution: hmx = d²/dm dX,
// hxx^-1 and the point gradient g_x; with `meat`, the point's reduced
// gradient Bp^T r as one cluster of the sandwich covariance
// (geometry/robust_covariance.h).
template <int K>
struct ReducedPoint {
  Eigen::Matrix<double, K, K> S;      // Bp^T Bp
  Eigen::Matrix<double, K, 1> score;  // Bp^T r
};

template <int K>
void ReducePoint(const ReprojPoint& pt, const Matrix43d& Jp_x, const Matrix43d& Jc_x,
                 const Eigen::Matrix<double, 4, K>& Jp_m, const Eigen::Matrix<double, 4, K>& Jc_m,
                 const Vector4d& rp, const Vector4d& rc, ReducedPoint<K>* out,
                 Eigen::Matrix<double, K, 3>* hmx, Eigen::Matrix3d* hxx_inv,
                 Eigen::Vector3d* g_x) {
  Eigen::Matrix<double, 8, 3> A;
  Eigen::Matrix<double, 8, K> B;
  Eigen::Matrix<double, 8, 1> r;
  A.template topRows<4>() = pt.U_prev * Jp_x;
  A.template bottomRows<4>() = pt.U_curr * Jc_x;
  B.template topRows<4>() = pt.U_prev * Jp_m;
  B.template bottomRows<4>() = pt.U_curr * Jc_m;
  r.template head<4>() = pt.U_prev * rp;
  r.template tail<4>() = pt.U_curr * rc;
  // The normal-equation blocks from the whitened stacks (W = U^T U).
  *hmx = B.transpose() * A;
  *g_x = A.transpose() * r;
  *hxx_inv = (A.transpose() * A).inverse();
  const Eigen::Matrix<double, 8, 3> Q = OrthonormalColumnBasis(A);
  const Eigen::Matrix<double, 8, K> Bp = B - Q * (Q.transpose() * B);
  const Eigen::Matrix<double, 8, 1> rpj = r - Q * (Q.transpose() * r);
  // lazyProduct: 7 + 8 + 7 is past Eigen's size threshold for coefficient-based
  // products, and its packed GEMM for this 7x7 was 5 % of best's frame (perf).
  out->S.noalias() = Bp.transpose().lazyProduct(Bp);
  out->score.noalias() = Bp.transpose() * rpj;
}

// The reduced system of every point: ReducePoint(i) for i in chunks on
// `runner` (each writes only point i's slots), then S, b and the sandwich's
// meat summed in point order, so the sums are those of one serial pass for
// any runner.
template <int K, class PointFn>
void ReduceAllPoints(const TaskRunner& runner, std::size_t n, PointFn&& point,
                     Eigen::Matrix<double, K, K>* S, Eigen::Matrix<double, K, 1>* b,
                     SandwichMeat<K>* meat) {
  thread_local std::vector<ReducedPoint<K>> parts;
  parts.resize(n);
  std::vector<ReducedPoint<K>>& slots = parts;
  ForEachPoint(runner, n, [&](std::size_t i) { point(i, &slots[i]); });
  S->setZero();
  b->setZero();
  for (std::size_t i = 0; i < n; ++i) {
    S->noalias() += slots[i].S;
    *b += slots[i].score;
    if (meat != nullptr) meat->Add(slots[i].score);
  }
}

// Builds the reduced system S dm = -b; returns per-point blocks for
// back-substitution (and, with `meat`, each point's score).
void ReprojNormal(const TaskRunner& runner, const StereoCamera& cam,
                  const std::vector<ReprojPoint>& pts, const Eigen::Matrix3d& R,
                  const Eigen::Vector3d& T, const std::vector<Eigen::Vector3d>& X, Matrix6d* S,
                  Vector6d* b, std::vector<Eigen::Matrix<double, 6, 3>>* Hmx,
                  std::vector<Eigen::Matrix3d>* Hxx_inv, std::vector<Eigen::Vector3d>* gx,
                  SandwichMeat<6>* meat = nullptr) {
  const std::size_t n = pts.size();
  Hmx->resize(n);
  Hxx_inv->resize(n);
  gx->resize(n);
  ReduceAllPoints<6>(runner, n, [&](std::size_t i, ReducedPoint<6>* out) {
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
    ReducePoint<6>(pts[i], Jp_x, Jc_x, Matrix46d::Zero(), Jc_m, rp, rc, out, &(*Hmx)[i],
                   &(*Hxx_inv)[i], &(*gx)[i]);
  }, S, b, meat);
}

bool MlSolverImpl::RefineReprojection(const MotionProblem& problem,
                                  const motion3d::PointPairs& pairs, Eigen::Matrix3d* R,
                                  Eigen::Vector3d* T, Matrix6d* H_motion, RobustFit* robust,
                                  double* cost, int* iterations, int* dropped,
                                  std::string* reason) const {
  const StereoCamera& cam = *problem.camera;
  std::vector<ReprojPoint> pts;
  std::vector<Eigen::Vector3d> X;
  if (!PrepareReprojection(problem, pairs, &pts, &X, reason)) return false;
  Matrix6d S;
  Vector6d b;
  std::vector<Eigen::Matrix<double, 6, 3>> Hmx;
  std::vector<Eigen::Matrix3d> Hxx_inv;
  std::vector<Eigen::Vector3d> gx;
  std::vector<Eigen::Vector3d> X1(X.size());
  // The cost at (R, T, X) once known: an accepted step's c1 is the next
  // iteration's c0 (the same function of the same values, so the same bits).
  KnownCost known;
  for (int it = 1; it <= options_.max_iterations; ++it) {
    *iterations = it;
    const double c0 = known.Or([&] { return CostReproj(task_runner(), cam, pts, *R, *T, X); });
    if (!std::isfinite(c0)) {
      *reason = "point behind the camera at the initial motion";
      return false;
    }
    ReprojNormal(task_runner(), cam, pts, *R, *T, X, &S, &b, &Hmx, &Hxx_inv, &gx);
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
      ForEachPoint(task_runner(), X.size(), [&](std::size_t i) {
        X1[i] = UpdatedPoint(X[i], Hxx_inv[i] * (gx[i] + Hmx[i].transpose() * d) * scale, R1, T1);
      });
      c1 = CostReproj(task_runner(), cam, pts, R1, T1, X1);
      if (c1 <= c0 * (1.0 + 1e-12) + 1e-300) break;
    }
    if (!(c1 <= c0 * (1.0 + 1e-12) + 1e-300)) {
      if (StepSize(d, *T) < kRoundingFloorStep || FlatToRounding(c0, c1, StepSize(d, *T))) break;
      if (RetryWithoutEscapedPoints<6>(cam, d, *R, *T, it < options_.max_iterations,
                                        options_.min_points, &pts, &X, &X1, Hmx, Hxx_inv, gx,
                                        dropped)) {
        known.Forget();  // fewer points
        continue;
      }
      std::ostringstream os;
      os.precision(10);
      os << "reprojection cost does not decrease (diverging): cost " << c0 << " -> " << c1
         << " step " << StepSize(d, *T) << " at iteration " << it;
      *reason = os.str();
      return false;
    }
    const double step = StepSize(scale * d, T1);
    *R = R1;
    *T = T1;
    X.swap(X1);
    known.Set(c1);
    if (step < options_.convergence_threshold) break;
    if (it == options_.max_iterations) {
      std::ostringstream os;
      os << "not converged after " << it << " iterations (last step " << step << ")";
      *reason = os.str();
      return false;
    }
  }
  SandwichMeat<6> meat;
  ReprojNormal(task_runner(), cam, pts, *R, *T, X, H_motion, &b, &Hmx, &Hxx_inv, &gx,
               robust != nullptr ? &meat : nullptr);
  if (robust != nullptr) robust->valid = SandwichCovariance<6>(*H_motion, meat, &robust->covariance);
  *cost = known.Or([&] { return CostReproj(task_runner(), cam, pts, *R, *T, X); });
  return H_motion->allFinite() && std::isfinite(*cost);
}

// ---- Disparity offset variant (ml.h): z_pred = Project(X) + delta * e_uR.
using Matrix7d = Eigen::Matrix<double, 7, 7>;
using Vector7d = Eigen::Matrix<double, 7, 1>;

double CostReprojOffset(const TaskRunner& runner, const StereoCamera& cam,
                        const std::vector<ReprojPoint>& pts, const Eigen::Matrix3d& R,
                        const Eigen::Vector3d& T, const std::vector<Eigen::Vector3d>& X,
                        double delta) {
  const Vector4d off(0.0, 0.0, delta, 0.0);
  return SumOverPoints(runner, pts.size(), [&](std::size_t i, bool* behind) {
    const Eigen::Vector3d Y = R * X[i] + T;
    if (!(X[i].z() > 0.0) || !(Y.z() > 0.0)) {
      *behind = true;
      return 0.0;
    }
    const Vector4d rp = Project(cam, X[i]) + off - pts[i].z_prev;
    const Vector4d rc = Project(cam, Y) + off - pts[i].z_curr;
    return rp.dot(pts[i].W_prev * rp) + rc.dot(pts[i].W_curr * rc);
  });
}

// Reduced 7x7 system over m = (dtheta, dT, ddelta); no prior term here.
void ReprojNormalOffset(const TaskRunner& runner, const StereoCamera& cam,
                        const std::vector<ReprojPoint>& pts, const Eigen::Matrix3d& R,
                        const Eigen::Vector3d& T, const std::vector<Eigen::Vector3d>& X,
                        double delta, Matrix7d* S, Vector7d* b,
                        std::vector<Eigen::Matrix<double, 7, 3>>* Hmx,
                        std::vector<Eigen::Matrix3d>* Hxx_inv,
                        std::vector<Eigen::Vector3d>* gx, SandwichMeat<7>* meat = nullptr) {
  const std::size_t n = pts.size();
  Hmx->resize(n);
  Hxx_inv->resize(n);
  gx->resize(n);
  const Vector4d off(0.0, 0.0, delta, 0.0);
  ReduceAllPoints<7>(runner, n, [&](std::size_t i, ReducedPoint<7>* out) {
    const Eigen::Vector3d RX = R * X[i];
    const Eigen::Vector3d Y = RX + T;
    const Vector4d rp = Project(cam, X[i]) + off - pts[i].z_prev;
    const Vector4d rc = Project(cam, Y) + off - pts[i].z_curr;
    const Matrix43d Jp_x = ProjectJacobian(cam, X[i]);
    const Matrix43d Jy = ProjectJacobian(cam, Y);
    Matrix36d dY_dm;
    dY_dm.leftCols<3>() = -Skew(RX);
    dY_dm.rightCols<3>().setIdentity();
    Eigen::Matrix<double, 4, 7> Jc_m, Jp_m;
    Jc_m.leftCols<6>() = Jy * dY_dm;
    Jc_m.col(6) = Vector4d(0.0, 0.0, 1.0, 0.0);
    Jp_m.setZero();
    Jp_m.col(6) = Vector4d(0.0, 0.0, 1.0, 0.0);
    const Matrix43d Jc_x = Jy * R;
    ReducePoint<7>(pts[i], Jp_x, Jc_x, Jp_m, Jc_m, rp, rc, out, &(*Hmx)[i], &(*Hxx_inv)[i],
                   &(*gx)[i]);
  }, S, b, meat);
}

bool MlSolverImpl::RefineReprojectionOffset(const MotionProblem& problem,
                                        const motion3d::PointPairs& pairs, double prior_info,
                                        Eigen::Matrix3d* R,
                                        Eigen::Vector3d* T, double* delta, Matrix6d* H_motion,
                                        RobustFit* robust, double* frame_info, double* cost,
                                        int* iterations, int* dropped,
                                        std::string* reason) const {
  const StereoCamera& cam = *problem.camera;
  const double prior_mean = *delta;
  std::vector<ReprojPoint> pts;
  std::vector<Eigen::Vector3d> X;
  if (!PrepareReprojection(problem, pairs, &pts, &X, reason)) return false;
  auto total = [&](const Eigen::Matrix3d& Rx, const Eigen::Vector3d& Tx,
                   const std::vector<Eigen::Vector3d>& Xx, double dx) {
    return CostReprojOffset(task_runner(), cam, pts, Rx, Tx, Xx, dx) +
           prior_info * (dx - prior_mean) * (dx - prior_mean);
  };
  Matrix7d S;
  Vector7d b;
  std::vector<Eigen::Matrix<double, 7, 3>> Hmx;
  std::vector<Eigen::Matrix3d> Hxx_inv;
  std::vector<Eigen::Vector3d> gx;
  std::vector<Eigen::Vector3d> X1(X.size());
  KnownCost known;  // total() at (R, T, X, delta), as in RefineReprojection
  for (int it = 1; it <= options_.max_iterations; ++it) {
    *iterations = it;
    const double c0 = known.Or([&] { return total(*R, *T, X, *delta); });
    if (!std::isfinite(c0)) {
      *reason = "point behind the camera at the initial motion";
      return false;
    }
    ReprojNormalOffset(task_runner(), cam, pts, *R, *T, X, *delta, &S, &b, &Hmx, &Hxx_inv, &gx);
    S(6, 6) += prior_info;
    b(6) += prior_info * (*delta - prior_mean);
    Eigen::LDLT<Matrix7d> ldlt(S);
    if (ldlt.info() != Eigen::Success || !S.allFinite()) {
      *reason = "singular reduced normal matrix";
      return false;
    }
    const Vector7d d = ldlt.solve(-b);
    if (!d.allFinite()) {
      *reason = "non-finite Gauss-Newton step";
      return false;
    }
    double scale = 1.0, c1 = 0.0, delta1 = *delta;
    Eigen::Matrix3d R1;
    Eigen::Vector3d T1;
    for (int h = 0; h < 10; ++h, scale *= 0.5) {
      const Vector7d ds = scale * d;
      R1 = NearestRotation(ExpSO3(ds.head<3>()) * *R);
      T1 = *T + ds.segment<3>(3);
      delta1 = *delta + ds(6);
      ForEachPoint(task_runner(), X.size(), [&](std::size_t i) {
        X1[i] = UpdatedPoint(X[i], Hxx_inv[i] * (gx[i] + Hmx[i].transpose() * d) * scale, R1, T1);
      });
      c1 = total(R1, T1, X1, delta1);
      if (c1 <= c0 * (1.0 + 1e-12) + 1e-300) break;
    }
    const Vector6d dm = d.head<6>();
    if (!(c1 <= c0 * (1.0 + 1e-12) + 1e-300)) {
      if (StepSize(dm, *T) < kRoundingFloorStep || FlatToRounding(c0, c1, StepSize(dm, *T))) break;
      if (RetryWithoutEscapedPoints<7>(cam, d, *R, *T, it < options_.max_iterations,
                                        options_.min_points, &pts, &X, &X1, Hmx, Hxx_inv, gx,
                                        dropped)) {
        known.Forget();  // fewer points
        continue;
      }
      std::ostringstream os;
      os.precision(10);
      os << "reprojection cost does not decrease (diverging): cost " << c0 << " -> " << c1
         << " step " << StepSize(dm, *T) << " at iteration " << it;
      *reason = os.str();
      return false;
    }
    // The offset's change counts in pixels/100 (0.01 px ~ 1e-4 rad of the criterion).
    const double step = StepSize(scale * dm, T1) + 0.01 * std::abs(scale * d(6));
    *R = R1;
    *T = T1;
    *delta = delta1;
    X.swap(X1);
    known.Set(c1);
    if (step < options_.convergence_threshold) break;
    if (it == options_.max_iterations) {
      std::ostringstream os;
      os << "not converged after " << it << " iterations (last step " << step << ")";
      *reason = os.str();
      return false;
    }
  }
  SandwichMeat<7> meat;
  ReprojNormalOffset(task_runner(), cam, pts, *R, *T, X, *delta, &S, &b, &Hmx, &Hxx_inv, &gx,
                     robust != nullptr ? &meat : nullptr);
  if (robust != nullptr) {
    // The prior on delta enters bread and meat with its own (model) information;
    // the motion block of the 7x7 sandwich has delta marginalised.
    Matrix7d bread = S;
    bread(6, 6) += prior_info;
    Matrix7d prior = Matrix7d::Zero();
    prior(6, 6) = prior_info;
    meat.AddExpected(prior);
    Matrix7d c7;
    robust->valid = SandwichCovariance<7>(bread, meat, &c7);
    if (robust->valid) robust->covariance = c7.topLeftCorner<6, 6>();
  }
  const Matrix6d Smm = S.topLeftCorner<6, 6>();
  const Vector6d smd = S.block<6, 1>(0, 6);
  Eigen::LDLT<Matrix6d> lm(Smm);
  if (lm.info() != Eigen::Success) {
    *reason = "singular reduced normal matrix at the solution";
    return false;
  }
  // This frame's information on delta (motion and points eliminated) and the
  // motion information with delta marginalised under its posterior.
  *frame_info = std::max(0.0, S(6, 6) - smd.dot(lm.solve(smd)));
  *H_motion = Smm - smd * smd.transpose() / (S(6, 6) + prior_info);
  *cost = CostReprojOffset(task_runner(), cam, pts, *R, *T, X, *delta);
  return H_motion->allFinite() && std::isfinite(*cost) && std::isfinite(*frame_info);
}

Status MlSolverImpl::DoSolve(const MotionProblem& problem, MotionEstimate* out) {
  motion3d::PointPairs pairs;
  std::string reason;
  auto fail = [&](const std::string& why) {
    out->success = false;
    out->covariance_valid = false;
    out->failure_reason = "ml: " + why;
    return OkStatus();
  };
  if (!motion3d::GatherRigidPairs(problem, options_.min_points, &pairs, &out->num_inliers,
                                  &reason)) {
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
  RobustFit robust;
  RobustFit* const want_robust = options_.covariance_scaling == "sandwich" ? &robust : nullptr;
  double cost = 0.0;
  int iterations = 0, dropped = 0;
  bool ok = false;
  if (options_.estimate_disparity_offset) {
    // One frame's solves (chain, refits, re-tracks) share frame_sequence;
    // -1 (a solver used on its own): every call is a new frame.
    const std::int64_t key = problem.frame_sequence;
    double delta = 0.0, prior_info = 0.0, frame_info = 0.0;
    offset_.Begin(key, &delta, &prior_info);
    ok = RefineReprojectionOffset(problem, pairs, prior_info, &R, &T, &delta, &H, want_robust,
                                  &frame_info, &cost, &iterations, &dropped, &reason);
    if (ok) offset_.Record(key, delta, frame_info, options_.disparity_offset_min_sigma);
  } else {
    ok = options_.residual == "3d"
             ? Refine3d(pairs, &R, &T, &H, want_robust, &cost, &iterations, &reason)
             : RefineReprojection(problem, pairs, &R, &T, &H, want_robust, &cost, &iterations,
                                  &dropped, &reason);
  }
  out->iterations = iterations;
  out->num_inliers -= dropped;
  if (!ok) return fail(reason);
  if (!R.allFinite() || !T.allFinite()) return fail("non-finite motion");
  Matrix6d cov;
  if (!motion3d::MatthiesCovarianceToRight(H, T, &cov)) {
    return fail("singular information matrix at the solution (degenerate points)");
  }
  double calibration = 1.0;
  if (options_.covariance_scaling != "none") {
    // A posteriori variance factor (not in the seeds): cost / redundancy, the
    // redundancy being 3 per point - 6 ("3d") or 8 - 3 per point - 6 (7 with
    // the disparity offset) ("reprojection", points eliminated). The fit's
    // own factor is never below 1: the input covariances are its floor. The
    // reported covariance takes it times residual_factor_gain, floored at
    // residual_factor_floor (header); covariance_calibration keeps the ratio,
    // so the fit's own covariance can be recovered.
    const int n = out->num_inliers;
    const int redundancy = options_.residual == "3d"
                               ? 3 * n - 6
                               : 5 * n - (options_.estimate_disparity_offset ? 7 : 6);
    if (redundancy > 0 && std::isfinite(cost)) {
      const double fit = std::max(1.0, cost / redundancy);
      const double reported = std::max(options_.residual_factor_floor,
                                       options_.residual_factor_gain * cost / redundancy);
      cov *= fit;
      calibration = reported / fit;
    }
  }
  if (robust.valid) {
    // Never below the scaled classical covariance, in any direction.
    const Matrix6d A = motion3d::MatthiesToRightPerturbation(T);
    cov = UpperEnvelope<Matrix6d>(cov, A * robust.covariance * A.transpose());
  }
  if (!motion3d::CheckObservable(cov, options_.max_rotation_sigma,
                                 options_.max_translation_sigma, &reason)) {
    return fail(reason);
  }
  Eigen::Isometry3d T_curr_prev = Eigen::Isometry3d::Identity();
  T_curr_prev.linear() = R;
  T_curr_prev.translation() = T;
  out->T_prev_curr = T_curr_prev.inverse();
  out->covariance = calibration * cov;  // exact when calibration is 1
  out->covariance_calibration = calibration;
  out->covariance_valid = true;
  out->cost = cost;
  out->success = true;
  return OkStatus();
}

}  // namespace
}  // namespace internal

StatusOr<std::unique_ptr<MlSolver>> MakeMlSolver(const MlOptions& options) {
  VO_RETURN_IF_ERROR(options.Validate());
  return std::unique_ptr<MlSolver>(new internal::MlSolverImpl(options));
}

}  // namespace vo
