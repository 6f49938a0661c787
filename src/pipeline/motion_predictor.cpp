// Copyright (c) 2026 The vo authors. BSD-3-Clause.
#include "pipeline/motion_predictor.h"

#include <cmath>
#include <limits>

#include <Eigen/Cholesky>

#include "vo/geometry/so3.h"

namespace vo {
namespace internal {
namespace {

// Documented 1-sigma spreads of the guesses (rad, m). Constant velocity:
// the change of motion between frames of normal driving or walking
// (kCvRotation, kCvTranslation; before issue 12 0.05 rad / 0.5 m, which made
// every JPL window the 64 px maximum); the sudden change at a corner onset
// is the alternates' job. Zero motion 0.1 rad / 1.5 m. The image-motion
// rotation 0.02 rad about x and y (the shift pins them), 0.05 about the
// optical axis (phase correlation does not see roll).
constexpr double kCvRotation = 0.02;
constexpr double kCvTranslation = 0.3;
Matrix6d Spread(double rx, double ry, double rz, double t) {
  Matrix6d S = Matrix6d::Zero();
  S.diagonal() << rx * rx, ry * ry, rz * rz, t * t, t * t, t * t;
  return S;
}

MotionHypothesis ZeroMotion() {
  MotionHypothesis h;
  h.source = PredictionSource::kZeroMotion;
  h.covariance = Spread(0.1, 0.1, 0.1, 1.5);
  return h;
}

bool SameMotion(const Eigen::Isometry3d& a, const Eigen::Isometry3d& b) {
  const Eigen::Isometry3d d = a.inverse() * b;
  return RotationAngle(d.linear()) < 0.25 * M_PI / 180.0 && d.translation().norm() < 0.1;
}

}  // namespace

Eigen::Isometry3d MotionPredictor::LastMotionScaled() const {
  if (!(dt_ > 0.0 && last_dt_ > 0.0) || dt_ == last_dt_) return last_;
  const double s = std::min(10.0, dt_ / last_dt_);
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = ExpSO3(s * LogSO3(last_.linear()));
  T.translation() = s * last_.translation();
  return T;
}

MotionHypothesis MotionPredictor::ConstantVelocity(double scale) const {
  MotionHypothesis h;
  h.source = PredictionSource::kConstantVelocity;
  h.T_prev_curr = LastMotionScaled();
  h.covariance = Spread(kCvRotation * scale, kCvRotation * scale, kCvRotation * scale,
                        kCvTranslation * scale);
  return h;
}

bool MotionPredictor::Primary(const MotionPrior& prior, MotionHypothesis* h) const {
  if (prior.valid && !prior.rotation_only) {
    h->source = PredictionSource::kPrior;
    h->T_prev_curr = prior.T_prev_curr;
    h->covariance = prior.covariance;
    return true;
  }
  if (options_.prediction == "constant_velocity" && has_last_ && !(lost_ && options_.acquisition)) {
    *h = ConstantVelocity(1.0);
  } else if (options_.prediction == "identity" || !options_.acquisition || !has_last_) {
    *h = ZeroMotion();
  } else {
    return false;  // lost: acquire
  }
  if (prior.valid && prior.rotation_only) {
    h->T_prev_curr.linear() = prior.T_prev_curr.linear();
    h->prior_rotation = true;
  }
  return true;
}

MotionHypothesis MotionPredictor::ImageMotion(const ImageShift& shift,
                                              const StereoCamera& camera) const {
  MotionHypothesis h;
  h.source = PredictionSource::kImageMotion;
  h.T_prev_curr.linear() = RotationFromImageShift(shift.shift_px, camera);
  if (has_last_) {
    h.T_prev_curr.translation() = LastMotionScaled().translation();
    h.covariance = Spread(0.02, 0.02, 0.05, kCvTranslation);
  } else {
    h.covariance = Spread(0.02, 0.02, 0.05, 1.5);
  }
  return h;
}

std::vector<MotionHypothesis> MotionPredictor::Plausible(const MotionPrior& prior,
                                                         const ImageShift& shift,
                                                         const StereoCamera& camera) const {
  std::vector<MotionHypothesis> out;
  MotionHypothesis h;
  if (prior.valid && !prior.rotation_only) {
    h.source = PredictionSource::kPrior;
    h.T_prev_curr = prior.T_prev_curr;
    h.covariance = prior.covariance;
    out.push_back(h);
  }
  if (has_last_) out.push_back(ConstantVelocity(1.0));
  if (shift.valid) out.push_back(ImageMotion(shift, camera));
  if (!has_last_) {
    out.push_back(ZeroMotion());
  }
  return out;
}

std::vector<MotionHypothesis> MotionPredictor::Alternates(
    const ImageShift& shift, const StereoCamera& camera,
    const std::vector<MotionHypothesis>& tried) const {
  std::vector<MotionHypothesis> all;
  if (shift.valid) all.push_back(ImageMotion(shift, camera));
  all.push_back(ZeroMotion());
  if (has_last_) all.push_back(ConstantVelocity(2.0));
  std::vector<MotionHypothesis> out;
  for (const MotionHypothesis& h : all) {
    bool repeat = false;
    for (const MotionHypothesis& t : tried) repeat = repeat || SameMotion(t.T_prev_curr, h.T_prev_curr);
    for (const MotionHypothesis& t : out) repeat = repeat || SameMotion(t.T_prev_curr, h.T_prev_curr);
    if (!repeat) out.push_back(h);
  }
  return out;
}

bool MotionPredictor::Accept(int prefit_inliers) const {
  if (!options_.acquisition) return true;
  if (prefit_inliers < options_.min_inliers) return false;
  return prefit_inliers >= options_.acquire_ratio * reference_inliers_;
}

void MotionPredictor::OnSuccess(const Eigen::Isometry3d& motion, int prefit_inliers) {
  last_ = motion;
  last_dt_ = dt_;
  has_last_ = true;
  lost_ = false;
  reference_inliers_ = prefit_inliers;
}

Eigen::Isometry3d MotionPredictor::Fallback(const MotionPrior& prior, std::string* name) const {
  // A full prior (the platform's dead reckoning, issue 15) is a better guess
  // than extrapolating the last motion: it is the fallback unless the config
  // asks for identity. Without one, "prior" means constant velocity.
  const bool full_prior = prior.valid && !prior.rotation_only;
  std::string fb = options_.fallback;
  if (fb == "constant_velocity" && full_prior) fb = "prior";
  if (fb == "prior" && !full_prior) fb = "constant_velocity";
  if (fb == "prior") {
    *name = fb;
    return prior.T_prev_curr;
  }
  if (fb == "constant_velocity" && has_last_) {
    *name = fb;
    return LastMotionScaled();
  }
  *name = "identity";
  return Eigen::Isometry3d::Identity();
}

Matrix6d MotionPredictor::FallbackCovariance(const MotionPrior& prior,
                                             const std::string& name) const {
  // How wrong a fallback motion may be (issue 16: a failed frame's motion is
  // part of the trajectory, its covariance must cover it). The prior brings
  // its own. Constant velocity: a corner onset changes the rotation by up to
  // ~0.08 rad per frame (town) and braking the step by half; 0.1 rad and
  // half the step plus 0.1 m. Identity (nothing known): the zero-motion spread.
  if (name == "prior" && prior.covariance.allFinite()) return prior.covariance;
  if (name == "constant_velocity") {
    return Spread(0.1, 0.1, 0.1, 0.1 + 0.5 * LastMotionScaled().translation().norm());
  }
  return ZeroMotion().covariance;
}

void MotionPredictor::Reset() {
  has_last_ = false;
  lost_ = false;
  last_.setIdentity();
  reference_inliers_ = 0;
  dt_ = last_dt_ = 0.0;
}

double MinHypothesisDistance2(const std::vector<MotionHypothesis>& hypotheses,
                              const Eigen::Isometry3d& estimate, const Matrix6d& covariance,
                              bool covariance_valid) {
  double best = std::numeric_limits<double>::infinity();
  for (const MotionHypothesis& h : hypotheses) {
    const Vector6d e = RightPerturbationError(h.T_prev_curr, estimate);
    Matrix6d S = h.covariance;
    if (covariance_valid && covariance.allFinite()) S += covariance;
    const Eigen::LDLT<Matrix6d> ldlt(S);
    if (ldlt.info() != Eigen::Success) continue;
    const double d2 = e.dot(ldlt.solve(e));
    if (std::isfinite(d2) && d2 < best) best = d2;
  }
  return best;
}

}  // namespace internal
}  // namespace vo
