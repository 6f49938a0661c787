// Copyright (c) 2026 The vo authors. BSD-3-Clause.
#include "vo/io/trajectory.h"

#include <cmath>
#include <fstream>

#include "io/io_util.h"
#include "vo/geometry/so3.h"

namespace vo {

StatusOr<TrajectoryFormat> ParseTrajectoryFormat(const std::string& name) {
  if (name == "kitti") return TrajectoryFormat::kKitti;
  if (name == "tum") return TrajectoryFormat::kTum;
  return InvalidArgumentError("unknown trajectory format '" + name + "' (expected kitti or tum)");
}

StatusOr<Trajectory> ReadTrajectory(const std::string& path, TrajectoryFormat format) {
  std::ifstream in(path);
  if (!in) {
    return NotFoundError(path + ": cannot open trajectory file");
  }
  Trajectory traj;
  std::string line;
  int line_no = 0;
  std::vector<double> v;
  const std::size_t expected = format == TrajectoryFormat::kKitti ? 12 : 8;
  while (std::getline(in, line)) {
    ++line_no;
    const std::string t = io_internal::Trim(line);
    if (t.empty() || t[0] == '#') continue;
    const std::string where = path + ":" + std::to_string(line_no);
    VO_RETURN_IF_ERROR(io_internal::ParseNumbers(t, where, &v));
    if (v.size() != expected) {
      return InvalidArgumentError(where + ": " + std::to_string(v.size()) +
                                  " numbers, expected " + std::to_string(expected));
    }
    Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
    if (format == TrajectoryFormat::kKitti) {
      Eigen::Matrix3d R;
      R << v[0], v[1], v[2], v[4], v[5], v[6], v[8], v[9], v[10];
      if ((R * R.transpose() - Eigen::Matrix3d::Identity()).norm() > 1e-3 ||
          R.determinant() < 0) {
        return InvalidArgumentError(where + ": the 3x3 block is not a rotation matrix");
      }
      T.linear() = NearestRotation(R);
      T.translation() = Eigen::Vector3d(v[3], v[7], v[11]);
      traj.timestamps.push_back(static_cast<double>(traj.poses.size()));
    } else {
      Eigen::Quaterniond q(v[7], v[4], v[5], v[6]);
      if (q.norm() < 1e-6) return InvalidArgumentError(where + ": zero quaternion");
      if (std::abs(q.norm() - 1.0) > 1e-3) {
        return InvalidArgumentError(where + ": quaternion norm " + std::to_string(q.norm()) +
                                    " is not 1");
      }
      T.linear() = q.normalized().toRotationMatrix();
      T.translation() = Eigen::Vector3d(v[1], v[2], v[3]);
      traj.timestamps.push_back(v[0]);
    }
    traj.poses.push_back(T);
  }
  if (in.bad()) return DataLossError(path + ": read error");
  return traj;
}

StatusOr<std::vector<Eigen::Isometry3d>> ReadKittiPoses(const std::string& path) {
  VO_ASSIGN_OR_RETURN(Trajectory t, ReadTrajectory(path, TrajectoryFormat::kKitti));
  return t.poses;
}

std::string FormatKittiPose(const Eigen::Isometry3d& T) {
  char buf[512];
  const Eigen::Matrix<double, 3, 4> M = T.matrix().topRows<3>();
  std::snprintf(buf, sizeof(buf),
                "%.12g %.12g %.12g %.12g %.12g %.12g %.12g %.12g %.12g %.12g %.12g %.12g",
                M(0, 0), M(0, 1), M(0, 2), M(0, 3), M(1, 0), M(1, 1), M(1, 2), M(1, 3),
                M(2, 0), M(2, 1), M(2, 2), M(2, 3));
  return buf;
}

std::string FormatTumPose(double t, const Eigen::Isometry3d& T) {
  Eigen::Quaterniond q(T.linear());
  q.normalize();
  if (q.w() < 0) q.coeffs() = -q.coeffs();  // one canonical sign
  char buf[512];
  const Eigen::Vector3d p = T.translation();
  std::snprintf(buf, sizeof(buf), "%.9f %.12g %.12g %.12g %.12g %.12g %.12g %.12g", t, p.x(),
                p.y(), p.z(), q.x(), q.y(), q.z(), q.w());
  return buf;
}

Status WriteTrajectory(const std::string& path, const Trajectory& traj,
                       TrajectoryFormat format) {
  if (format == TrajectoryFormat::kTum && !traj.timestamps.empty() &&
      traj.timestamps.size() != traj.poses.size()) {
    return InvalidArgumentError(path + ": " + std::to_string(traj.timestamps.size()) +
                                " timestamps for " + std::to_string(traj.poses.size()) + " poses");
  }
  VO_ASSIGN_OR_RETURN(auto writer, TrajectoryWriter::Open(path, format));
  for (std::size_t i = 0; i < traj.poses.size(); ++i) {
    const double t = traj.timestamps.empty() ? 0.1 * static_cast<double>(i) : traj.timestamps[i];
    VO_RETURN_IF_ERROR(writer->Append(t, traj.poses[i]));
  }
  return writer->Close();
}

Status WriteKittiPoses(const std::string& path, const std::vector<Eigen::Isometry3d>& poses) {
  Trajectory t;
  t.poses = poses;
  return WriteTrajectory(path, t, TrajectoryFormat::kKitti);
}

StatusOr<std::unique_ptr<TrajectoryWriter>> TrajectoryWriter::Open(const std::string& path,
                                                                   TrajectoryFormat format) {
  std::FILE* f = std::fopen(path.c_str(), "w");
  if (!f) return NotFoundError(path + ": cannot open for writing");
  return std::unique_ptr<TrajectoryWriter>(new TrajectoryWriter(f, path, format));
}

TrajectoryWriter::~TrajectoryWriter() {
  if (file_) std::fclose(file_);
}

Status TrajectoryWriter::Append(double t, const Eigen::Isometry3d& T) {
  if (!file_) return FailedPreconditionError(path_ + ": writer is closed");
  if (!T.matrix().allFinite()) {
    return InvalidArgumentError(path_ + ": pose " + std::to_string(count_) + " is not finite");
  }
  const std::string line =
      format_ == TrajectoryFormat::kKitti ? FormatKittiPose(T) : FormatTumPose(t, T);
  if (std::fprintf(file_, "%s\n", line.c_str()) < 0 || std::fflush(file_) != 0) {
    return DataLossError(path_ + ": write failed");
  }
  ++count_;
  return OkStatus();
}

Status TrajectoryWriter::Close() {
  if (!file_) return OkStatus();
  const int rc = std::fclose(file_);
  file_ = nullptr;
  if (rc != 0) return DataLossError(path_ + ": close failed");
  return OkStatus();
}

// ---------------------------------------------------------------------------
StatusOr<std::unique_ptr<FrameStatsWriter>> FrameStatsWriter::Open(
    const std::string& path, const std::vector<std::string>& stage_names) {
  std::FILE* f = std::fopen(path.c_str(), "w");
  if (!f) return NotFoundError(path + ": cannot open for writing");
  return std::unique_ptr<FrameStatsWriter>(new FrameStatsWriter(f, path, stage_names));
}

FrameStatsWriter::~FrameStatsWriter() {
  if (file_) std::fclose(file_);
}

namespace {
std::string CsvQuote(const std::string& s) {
  if (s.find_first_of(",\"\n\r") == std::string::npos) return s;
  std::string out = "\"";
  for (char c : s) {
    if (c == '"') out += '"';
    out += (c == '\n' || c == '\r') ? ' ' : c;
  }
  return out + "\"";
}
std::string Num(double v) {
  char buf[64];
  std::snprintf(buf, sizeof(buf), "%.6g", v);
  return buf;
}
}  // namespace

Status FrameStatsWriter::WriteHeader() {
  std::string h =
      "frame,success,failure_reason,fallback,features,matches,inliers,prediction,hypotheses,"
      "prediction_inliers";
  for (const auto& s : stages_) {
    h += "," + CsvQuote(s + "_ms") + "," + CsvQuote(s + "_in") + "," + CsvQuote(s + "_out");
  }
  h += ",other_ms,total_ms,cov_rx,cov_ry,cov_rz,cov_tx,cov_ty,cov_tz,prior_m,slip,stationary,blur_floor_px";
  if (std::fprintf(file_, "%s\n", h.c_str()) < 0) return DataLossError(path_ + ": write failed");
  header_written_ = true;
  return OkStatus();
}

Status FrameStatsWriter::Append(const MotionResult& r, const MotionPrior* prior) {
  if (!file_) return FailedPreconditionError(path_ + ": writer is closed");
  if (!header_written_) {
    if (stages_.empty()) {
      for (const auto& s : r.stages) stages_.push_back(s.stage);
    }
    VO_RETURN_IF_ERROR(WriteHeader());
  }
  // Per column: summed ms, the input count of the FIRST call of that stage
  // in the frame and the output count of its LAST call (e.g. rejectors in a
  // chain: matches in, survivors out).
  std::vector<double> ms(stages_.size(), 0.0);
  std::vector<int> in(stages_.size(), 0), out(stages_.size(), 0);
  std::vector<bool> seen(stages_.size(), false);
  double other = 0.0;
  for (const auto& s : r.stages) {
    bool found = false;
    for (std::size_t k = 0; k < stages_.size(); ++k) {
      if (stages_[k] == s.stage) {
        ms[k] += s.ms;
        if (!seen[k]) in[k] = s.input_count;
        out[k] = s.output_count;
        seen[k] = true;
        found = true;
        break;
      }
    }
    if (!found) other += s.ms;
  }
  std::string row = std::to_string(r.frame_index) + "," + (r.success ? "1" : "0") + "," +
                    CsvQuote(r.failure_reason) + "," + CsvQuote(r.fallback) + "," +
                    std::to_string(r.num_features) + "," + std::to_string(r.num_matches) + "," +
                    std::to_string(r.num_inliers) + "," +
                    (r.hypotheses_tried > 0 ? PredictionSourceName(r.prediction) : "") + "," +
                    std::to_string(r.hypotheses_tried) + "," + std::to_string(r.prediction_inliers);
  for (std::size_t k = 0; k < stages_.size(); ++k) {
    row += seen[k] ? "," + Num(ms[k]) + "," + std::to_string(in[k]) + "," + std::to_string(out[k])
                   : std::string(",,,");
  }
  row += "," + Num(other) + "," + Num(r.total_ms);
  for (int k = 0; k < 6; ++k) row += "," + (r.covariance_valid ? Num(r.covariance(k, k)) : "");
  const double prior_m = prior ? prior->T_prev_curr.translation().norm() : 0.0;
  row += "," + (prior ? Num(prior_m) : "");
  row += "," + (prior && r.success && prior_m >= 1e-3
                    ? Num(1.0 - r.T_prev_curr.translation().norm() / prior_m)
                    : "");
  row += std::string(",") + (r.stationary ? "1" : "0");
  row += "," + Num(r.blur_floor_px);
  if (std::fprintf(file_, "%s\n", row.c_str()) < 0 || std::fflush(file_) != 0) {
    return DataLossError(path_ + ": write failed");
  }
  return OkStatus();
}

Status FrameStatsWriter::Close() {
  if (!file_) return OkStatus();
  const int rc = std::fclose(file_);
  file_ = nullptr;
  if (rc != 0) return DataLossError(path_ + ": close failed");
  return OkStatus();
}

}  // namespace vo
