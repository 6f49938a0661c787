// Copyright (c) 2026 The vo authors. BSD-3-Clause.
#include "vo/eval/consistency.h"

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <system_error>

#include <Eigen/Cholesky>

#include "vo/eval/metrics.h"
#include "vo/geometry/so3.h"
#include "vo/io/covariance.h"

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

// stats.csv's success column, one entry per data row.
StatusOr<std::vector<bool>> ReadSuccess(const std::string& path) {
  std::ifstream in(path);
  if (!in) return NotFoundError(path + ": cannot open");
  std::string line;
  if (!std::getline(in, line)) return InvalidArgumentError(path + ": empty");
  std::stringstream header(line);
  int column = -1;
  std::string name;
  for (int k = 0; std::getline(header, name, ','); ++k) {
    if (name == "success") column = k;
  }
  if (column < 0) return InvalidArgumentError(path + ":1: no 'success' column");
  std::vector<bool> ok;
  for (int row = 2; std::getline(in, line); ++row) {
    std::stringstream ss(line);
    std::string cell;
    for (int k = 0; k <= column && std::getline(ss, cell, ','); ++k) {
    }
    if (cell != "0" && cell != "1") {
      return InvalidArgumentError(path + ":" + std::to_string(row) + ": success '" + cell +
                                      "' is not 0 or 1");
    }
    ok.push_back(cell == "1");
  }
  return ok;
}

// The covariances of `path` as one matrix per frame (n frames, rows by index).
StatusOr<std::vector<Matrix6d>> CovariancesPerFrame(const std::string& path, std::size_t n) {
  auto file = ReadCovarianceFile(path);
  if (!file.ok()) return file.status();
  if (file->index.size() != n) {
    return InvalidArgumentError(path + " has " + std::to_string(file->index.size()) +
                                    " lines for " + std::to_string(n) + " frames");
  }
  for (std::size_t i = 0; i < n; ++i) {
    if (file->index[i] != static_cast<std::int64_t>(i)) {
      return InvalidArgumentError(path + ": line " + std::to_string(i + 1) + " is frame " +
                                      std::to_string(file->index[i]) + ", expected " +
                                      std::to_string(i));
    }
  }
  return file->covariance;
}

// Accumulates the checked frames of one covariance file (NEES, per-axis
// sigma counts) and finishes the summary.
class ConsistencyTally {
 public:
  // A frame whose covariance is not usable counts as skipped.
  void Add(int frame, const Vector6d& d, const Matrix6d& covariance) {
    if (!Usable(covariance, &llt_)) {
      ++c_.skipped;
      return;
    }
    const Vector6d sigma = covariance.diagonal().cwiseSqrt();
    bool b3 = false, b5 = false;
    for (int k = 0; k < 6; ++k) {
      const double z = std::abs(d[k]) / sigma[k];
      if (z > 3.0) ++n3_[static_cast<std::size_t>(k)], b3 = true;
      if (z > 5.0) ++n5_[static_cast<std::size_t>(k)], b5 = true;
    }
    any3_ += b3;
    any5_ += b5;
    c_.frame.push_back(frame);
    c_.error.push_back(d);
    c_.sigma.push_back(sigma);
    c_.nees.push_back(d.dot(llt_.solve(d)));
    sum_ += c_.nees.back();
  }
  void Skip() { ++c_.skipped; }
  StatusOr<CovarianceConsistency> Finish() {
    c_.frames = static_cast<int>(c_.nees.size());
    if (c_.frames == 0) {
      return FailedPreconditionError("covariance check: no frame with a usable covariance (" +
                                     std::to_string(c_.skipped) + " skipped)");
    }
    const double n = c_.frames;
    c_.mean_nees = sum_ / n;
    c_.lower95 = ChiSquareQuantile(0.025, 6.0 * n) / n;
    c_.upper95 = ChiSquareQuantile(0.975, 6.0 * n) / n;
    for (std::size_t k = 0; k < 6; ++k) {
      c_.beyond3_pct[k] = 100.0 * n3_[k] / n;
      c_.beyond5_pct[k] = 100.0 * n5_[k] / n;
    }
    c_.any_axis_beyond3_pct = 100.0 * any3_ / n;
    c_.any_axis_beyond5_pct = 100.0 * any5_ / n;
    for (std::size_t i = 0; i < c_.error.size(); ++i) {
      const Vector6d z = c_.error[i].cwiseQuotient(c_.sigma[i]);
      for (int k = 0; k < 6; ++k) c_.axis_mean_z2[static_cast<std::size_t>(k)] += z[k] * z[k] / n;
    }
    return c_;
  }

 private:
  CovarianceConsistency c_;
  std::array<int, 6> n3_{}, n5_{};
  int any3_ = 0, any5_ = 0;
  double sum_ = 0.0;
  Eigen::LLT<Matrix6d> llt_;
};

// One check's JSON member and summary line.
void Report(const char* key, const CovarianceConsistency& c, bool world, CovarianceReport* r) {
  r->json_members += std::string(", \"") + key + "\": " + ConsistencyToJson(c, world);
  char buf[384];
  std::snprintf(buf, sizeof(buf),
                "%s: %d frames, mean NEES %.3f (calibrated: [%.3f, %.3f]%s), beyond 3 / 5 "
                "sigma on some axis %.2f / %.2f %%, mean (error / sigma)^2 per axis "
                "%.2f %.2f %.2f %.2f %.2f %.2f (calibrated: 1)\n",
                key, c.frames, c.mean_nees, c.lower95, c.upper95,
                world ? ", not claimed: errors correlated" : "", c.any_axis_beyond3_pct,
                c.any_axis_beyond5_pct, c.axis_mean_z2[0], c.axis_mean_z2[1], c.axis_mean_z2[2],
                c.axis_mean_z2[3], c.axis_mean_z2[4], c.axis_mean_z2[5]);
  r->text += buf;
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
  ConsistencyTally tally;
  const std::size_t first = of == CovarianceOf::kMotion ? 1 : 0;
  for (std::size_t i = first; i < est.size(); ++i) {
    if (!use.empty() && !use[i]) {
      tally.Skip();
      continue;
    }
    const Vector6d d = of == CovarianceOf::kMotion
                           ? RightPerturbationError(est[i - 1].inverse() * est[i],
                                                    gt[i - 1].inverse() * gt[i])
                           : RightPerturbationError(est[i], gt[i]);
    tally.Add(static_cast<int>(i), d, covariance[i]);
  }
  return tally.Finish();
}

StatusOr<CovarianceConsistency> CheckWindowCovariances(const std::vector<Eigen::Isometry3d>& gt,
                                                       const WindowCovarianceFile& window,
                                                       const std::vector<bool>& use) {
  ConsistencyTally tally;
  for (std::size_t k = 0; k < window.row.size(); ++k) {
    const std::int64_t i = window.row[k], j = window.reference_row[k];
    if (i >= static_cast<std::int64_t>(gt.size()) || j < 0 || j >= i) {
      return InvalidArgumentError("window covariance check: row " + std::to_string(i) +
                                  " (reference " + std::to_string(j) + ") is outside the " +
                                  std::to_string(gt.size()) + " ground-truth poses");
    }
    if (!use.empty() && (static_cast<std::size_t>(i) >= use.size() ||
                         !use[static_cast<std::size_t>(i)])) {
      tally.Skip();
      continue;
    }
    const Eigen::Isometry3d truth =
        gt[static_cast<std::size_t>(j)].inverse() * gt[static_cast<std::size_t>(i)];
    tally.Add(static_cast<int>(i), RightPerturbationError(window.T_reference_curr[k], truth),
              window.covariance[k]);
  }
  return tally.Finish();
}

std::string ConsistencyToJson(const CovarianceConsistency& c, bool with_nees_at) {
  std::ostringstream o;
  o << "{\"frames\": " << c.frames << ", \"skipped\": " << c.skipped
    << ", \"mean_nees\": " << Num(c.mean_nees) << ", \"lower95\": " << Num(c.lower95)
    << ", \"upper95\": " << Num(c.upper95)
    << ", \"beyond_3sigma_pct\": " << Array6(c.beyond3_pct)
    << ", \"beyond_5sigma_pct\": " << Array6(c.beyond5_pct)
    << ", \"any_axis_beyond_3sigma_pct\": " << Num(c.any_axis_beyond3_pct)
    << ", \"any_axis_beyond_5sigma_pct\": " << Num(c.any_axis_beyond5_pct)
    << ", \"axis_mean_z2\": " << Array6(c.axis_mean_z2);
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

CovarianceFiles FindCovarianceFiles(const std::string& est_path, const CovarianceFiles& given) {
  auto beside = [&](const std::string& explicit_path, const char* name) {
    if (!explicit_path.empty()) return explicit_path;
    const std::filesystem::path p = std::filesystem::path(est_path).parent_path() / name;
    std::error_code ec;
    return std::filesystem::exists(p, ec) ? p.string() : std::string();
  };
  return {beside(given.motion, "covariance.txt"), beside(given.world, "covariance_world.txt"),
          beside(given.stats, "stats.csv"), beside(given.window, "covariance_window.txt")};
}

StatusOr<CovarianceReport> CheckCovarianceFiles(const std::vector<Eigen::Isometry3d>& g,
                                                const std::vector<Eigen::Isometry3d>& e,
                                                const CovarianceFiles& files,
                                                const std::string& plot_dir) {
  const std::string& cov_path = files.motion;
  const std::string& world_path = files.world;
  const std::string& stats_path = files.stats;
  CovarianceReport r;
  std::vector<bool> use;
  if (!stats_path.empty()) {
    auto s = ReadSuccess(stats_path);
    if (!s.ok()) return s.status();
    if (s->size() != e.size()) {
      return InvalidArgumentError(stats_path + " has " + std::to_string(s->size()) +
                                      " rows for " + std::to_string(e.size()) + " frames");
    }
    use = *s;
  }
  const struct {
    const std::string& path;
    CovarianceOf of;
    const char* key;
  } checks[] = {{cov_path, CovarianceOf::kMotion, "motion_covariance"},
                {world_path, CovarianceOf::kWorld, "world_covariance"}};
  for (const auto& ck : checks) {
    if (ck.path.empty()) continue;
    auto cov = CovariancesPerFrame(ck.path, e.size());
    if (!cov.ok()) return cov.status();
    auto c = CheckCovariances(g, e, *cov, ck.of, use);
    if (!c.ok()) return Status(c.status()).WithContext(ck.path);
    const bool world = ck.of == CovarianceOf::kWorld;
    Report(ck.key, *c, world, &r);
    if (!world && !plot_dir.empty()) {
      vo::Status s = PlotErrorsWithSigma(plot_dir + "/errors_sigma.png", *c);
      if (!s.ok()) return s;
    }
  }
  if (!files.window.empty()) {
    auto window = ReadWindowCovarianceFile(files.window);
    if (!window.ok()) return window.status();
    auto c = CheckWindowCovariances(g, *window, use);
    if (!c.ok()) return Status(c.status()).WithContext(files.window);
    Report("window_covariance", *c, false, &r);
  }
  return r;
}


std::string AddJsonMembers(const std::string& object, const std::string& members) {
  const std::size_t end = object.rfind('}');
  if (members.empty() || end == std::string::npos) return object;
  return object.substr(0, end) + members + object.substr(end);
}

}  // namespace eval
}  // namespace vo
