// Copyright (c) 2026 The vo authors. BSD-3-Clause.
#include "vo/eval/consistency.h"

#include <cmath>
#include <cstdio>
#include <sstream>

#include <Eigen/Cholesky>

#include "vo/eval/metrics.h"
#include "vo/geometry/so3.h"

namespace vo {
namespace eval {
namespace {

// The covariance is usable: finite, symmetric to rounding, positive definite.
bool Usable(const Matrix6d& S, Eigen::LLT<Matrix6d>* llt) {
  if (!S.allFinite()) return false;
  if (!((S - S.transpose()).cwiseAbs().maxCoeff() <= 1e-9 * (1.0 + S.cwiseAbs().maxCoeff()))) {
    return false;
  }
  llt->compute(S);
  return llt->info() == Eigen::Success && S.diagonal().minCoeff() > 0.0;
}

std::string Num(double v) {
  if (!std::isfinite(v)) return "null";
  char buf[32];
  std::snprintf(buf, sizeof(buf), "%.6g", v);
  return buf;
}

std::string Array6(const std::array<double, 6>& a) {
  std::string s = "[";
  for (int k = 0; k < 6; ++k) s += (k ? ", " : "") + Num(a[static_cast<std::size_t>(k)]);
  return s + "]";
}

}  // namespace

StatusOr<CovarianceConsistency> CheckCovariances(const std::vector<Eigen::Isometry3d>& gt,
                                                 const std::vector<Eigen::Isometry3d>& est,
                                                 const std::vector<Matrix6d>& covariance,
                                                 CovarianceOf of, const std::vector<bool>& use) {
  if (gt.size() != est.size() || covariance.size() != est.size()) {
    return InvalidArgumentError("covariance check: " + std::to_string(gt.size()) +
                                " ground-truth poses, " + std::to_string(est.size()) +
                                " estimated poses and " + std::to_string(covariance.size()) +
                                " covariances (one each per frame)");
  }
  if (!use.empty() && use.size() != est.size()) {
    return InvalidArgumentError("covariance check: the frame mask has " +
                                std::to_string(use.size()) + " entries for " +
                                std::to_string(est.size()) + " frames");
  }
  CovarianceConsistency c;
  std::array<int, 6> n3{}, n5{};
  int any3 = 0, any5 = 0;
  double sum = 0.0;
  Eigen::LLT<Matrix6d> llt;
  const std::size_t first = of == CovarianceOf::kMotion ? 1 : 0;
  for (std::size_t i = first; i < est.size(); ++i) {
    if ((!use.empty() && !use[i]) || !Usable(covariance[i], &llt)) {
      ++c.skipped;
      continue;
    }
    const Vector6d d = of == CovarianceOf::kMotion
                           ? RightPerturbationError(est[i - 1].inverse() * est[i],
                                                    gt[i - 1].inverse() * gt[i])
                           : RightPerturbationError(est[i], gt[i]);
    const Vector6d sigma = covariance[i].diagonal().cwiseSqrt();
    const double nees = d.dot(llt.solve(d));
    bool b3 = false, b5 = false;
    for (int k = 0; k < 6; ++k) {
      const double z = std::abs(d[k]) / sigma[k];
      if (z > 3.0) ++n3[static_cast<std::size_t>(k)], b3 = true;
      if (z > 5.0) ++n5[static_cast<std::size_t>(k)], b5 = true;
    }
    any3 += b3;
    any5 += b5;
    c.frame.push_back(static_cast<int>(i));
    c.error.push_back(d);
    c.sigma.push_back(sigma);
    c.nees.push_back(nees);
    sum += nees;
  }
  c.frames = static_cast<int>(c.nees.size());
  if (c.frames == 0) {
    return FailedPreconditionError("covariance check: no frame with a usable covariance (" +
                                   std::to_string(c.skipped) + " skipped)");
  }
  const double n = c.frames;
  c.mean_nees = sum / n;
  c.lower95 = ChiSquareQuantile(0.025, 6.0 * n) / n;
  c.upper95 = ChiSquareQuantile(0.975, 6.0 * n) / n;
  for (std::size_t k = 0; k < 6; ++k) {
    c.beyond3_pct[k] = 100.0 * n3[k] / n;
    c.beyond5_pct[k] = 100.0 * n5[k] / n;
  }
  c.any_axis_beyond3_pct = 100.0 * any3 / n;
  c.any_axis_beyond5_pct = 100.0 * any5 / n;
  return c;
}

std::string ConsistencyToJson(const CovarianceConsistency& c, bool with_nees_at) {
  std::ostringstream o;
  o << "{\"frames\": " << c.frames << ", \"skipped\": " << c.skipped
    << ", \"mean_nees\": " << Num(c.mean_nees) << ", \"lower95\": " << Num(c.lower95)
    << ", \"upper95\": " << Num(c.upper95)
    << ", \"beyond_3sigma_pct\": " << Array6(c.beyond3_pct)
    << ", \"beyond_5sigma_pct\": " << Array6(c.beyond5_pct)
    << ", \"any_axis_beyond_3sigma_pct\": " << Num(c.any_axis_beyond3_pct)
    << ", \"any_axis_beyond_5sigma_pct\": " << Num(c.any_axis_beyond5_pct);
  if (with_nees_at) {
    o << ", \"nees_at_frames\": {";
    bool first = true;
    for (std::size_t i = 0; i < c.frame.size(); ++i) {
      if (c.frame[i] == 0 || c.frame[i] % 100 != 0) continue;
      o << (first ? "" : ", ") << "\"" << c.frame[i] << "\": " << Num(c.nees[i]);
      first = false;
    }
    o << "}";
  }
  o << "}";
  return o.str();
}

}  // namespace eval
}  // namespace vo
