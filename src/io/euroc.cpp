// Copyright (c) 2026 The vo authors. BSD-3-Clause.
#include "vo/io/euroc.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>

#include "io/io_util.h"
#include "vo/geometry/so3.h"
#include "vo/io/trajectory.h"

namespace vo {
namespace fs = std::filesystem;
using io_internal::ParseNumbers;
using io_internal::Trim;

namespace {

std::string StripComment(const std::string& s) {
  const std::size_t h = s.find('#');
  return h == std::string::npos ? s : s.substr(0, h);
}

// Parses "[a, b, c]" (possibly spanning lines already joined) into numbers.
Status ParseBracketList(const std::string& text, const std::string& where,
                        std::vector<double>* v) {
  const std::size_t a = text.find('['), b = text.rfind(']');
  if (a == std::string::npos || b == std::string::npos || b < a) {
    return InvalidArgumentError(where + ": expected a [ ... ] list");
  }
  return ParseNumbers(text.substr(a + 1, b - a - 1), where, v);
}

// Reads the "T_BS:" block (data: [16 numbers], possibly over several lines).
Status ParseYaml(const std::string& path, std::map<std::string, std::vector<double>>* lists,
                 std::map<std::string, std::string>* scalars,
                 std::map<std::string, int>* key_lines) {
  std::ifstream in(path);
  if (!in) return NotFoundError(path + ": cannot open sensor file");
  std::vector<std::string> lines;
  std::string line;
  while (std::getline(in, line)) lines.push_back(StripComment(line));
  std::string parent;
  for (std::size_t i = 0; i < lines.size(); ++i) {
    const std::string raw = lines[i];
    const std::string t = Trim(raw);
    if (t.empty() || t[0] == '%') continue;
    const bool indented = !raw.empty() && (raw[0] == ' ' || raw[0] == '\t');
    const std::size_t colon = t.find(':');
    if (colon == std::string::npos) continue;  // continuation lines are consumed below
    const std::string key = Trim(t.substr(0, colon));
    std::string value = Trim(t.substr(colon + 1));
    if (!indented) parent = key;
    const std::string full = indented ? parent + "." + key : key;
    const int line_no = static_cast<int>(i) + 1;
    (*key_lines)[full] = line_no;
    if (!value.empty() && value[0] == '[') {
      // Join continuation lines until the closing bracket.
      std::size_t j = i;
      while (value.find(']') == std::string::npos && j + 1 < lines.size()) {
        value += " " + Trim(lines[++j]);
      }
      if (value.find(']') == std::string::npos) {
        return InvalidArgumentError(path + ":" + std::to_string(line_no) + ": " + full +
                                    ": list is not closed with ']'");
      }
      std::vector<double> v;
      VO_RETURN_IF_ERROR(
          ParseBracketList(value, path + ":" + std::to_string(line_no) + ": " + full, &v));
      (*lists)[full] = v;
      i = j;
    } else {
      (*scalars)[full] = value;
    }
  }
  return OkStatus();
}

Status ReadTBS(const std::string& path, const std::map<std::string, std::vector<double>>& lists,
               const std::map<std::string, int>& lines, Eigen::Isometry3d* T) {
  auto it = lists.find("T_BS.data");
  if (it == lists.end()) return InvalidArgumentError(path + ": no 'T_BS: data: [...]' block");
  const std::string where = path + ":" + std::to_string(lines.at("T_BS.data")) + ": T_BS.data";
  if (it->second.size() != 16) {
    return InvalidArgumentError(where + " has " + std::to_string(it->second.size()) +
                                " numbers, expected 16 (4x4 row-major)");
  }
  Eigen::Matrix4d M;
  for (int r = 0; r < 4; ++r)
    for (int c = 0; c < 4; ++c) M(r, c) = it->second[4 * r + c];
  const Eigen::Matrix3d R = M.topLeftCorner<3, 3>();
  if ((R * R.transpose() - Eigen::Matrix3d::Identity()).norm() > 1e-4 || R.determinant() < 0 ||
      (M.row(3) - Eigen::RowVector4d(0, 0, 0, 1)).norm() > 1e-9) {
    return InvalidArgumentError(where + " is not a rigid transform");
  }
  T->setIdentity();
  T->linear() = NearestRotation(R);
  T->translation() = M.topRightCorner<3, 1>();
  return OkStatus();
}

struct CsvRow {
  std::int64_t t_ns;
  std::string file;
  int line;
};

Status ReadImageCsv(const std::string& path, std::vector<CsvRow>* rows) {
  std::ifstream in(path);
  if (!in) return NotFoundError(path + ": cannot open");
  std::string line;
  int line_no = 0;
  while (std::getline(in, line)) {
    ++line_no;
    const std::string t = Trim(line);
    if (t.empty() || t[0] == '#') continue;
    const std::size_t comma = t.find(',');
    const std::string where = path + ":" + std::to_string(line_no);
    if (comma == std::string::npos) {
      return InvalidArgumentError(where + ": expected 'timestamp,filename'");
    }
    const std::string ts = Trim(t.substr(0, comma));
    char* end = nullptr;
    const long long v = std::strtoll(ts.c_str(), &end, 10);
    if (ts.empty() || *end != '\0' || v < 0) {
      return InvalidArgumentError(where + ": '" + ts + "' is not a nanosecond timestamp");
    }
    const std::string file = Trim(t.substr(comma + 1));
    if (file.empty()) return InvalidArgumentError(where + ": empty file name");
    rows->push_back({static_cast<std::int64_t>(v), file, line_no});
  }
  return OkStatus();
}

}  // namespace

StatusOr<EurocCameraSensor> ReadEurocCameraYaml(const std::string& path) {
  std::map<std::string, std::vector<double>> lists;
  std::map<std::string, std::string> scalars;
  std::map<std::string, int> lines;
  VO_RETURN_IF_ERROR(ParseYaml(path, &lists, &scalars, &lines));
  EurocCameraSensor s;
  VO_RETURN_IF_ERROR(ReadTBS(path, lists, lines, &s.T_body_cam));
  auto need = [&](const std::string& key, std::size_t n,
                  std::vector<double>* v) -> Status {
    auto it = lists.find(key);
    if (it == lists.end()) return InvalidArgumentError(path + ": no '" + key + ": [...]' entry");
    if (it->second.size() != n) {
      return InvalidArgumentError(path + ":" + std::to_string(lines[key]) + ": " + key + " has " +
                                  std::to_string(it->second.size()) + " numbers, expected " +
                                  std::to_string(n));
    }
    *v = it->second;
    return OkStatus();
  };
  std::vector<double> intr, dist, res;
  VO_RETURN_IF_ERROR(need("intrinsics", 4, &intr));
  VO_RETURN_IF_ERROR(need("resolution", 2, &res));
  auto model = scalars.find("camera_model");
  if (model != scalars.end() && model->second != "pinhole") {
    return UnimplementedError(path + ":" + std::to_string(lines["camera_model"]) +
                              ": camera_model '" + model->second + "' (only pinhole)");
  }
  auto dmodel = scalars.find("distortion_model");
  if (dmodel != scalars.end() && dmodel->second != "radial-tangential" &&
      dmodel->second != "radtan") {
    return UnimplementedError(path + ":" + std::to_string(lines["distortion_model"]) +
                              ": distortion_model '" + dmodel->second +
                              "' (only radial-tangential)");
  }
  auto dit = lists.find("distortion_coefficients");
  if (dit == lists.end()) return InvalidArgumentError(path + ": no distortion_coefficients");
  dist = dit->second;
  if (dist.size() != 4 && dist.size() != 5) {
    return InvalidArgumentError(path + ":" + std::to_string(lines["distortion_coefficients"]) +
                                ": distortion_coefficients has " + std::to_string(dist.size()) +
                                " numbers, expected 4 (k1 k2 p1 p2) or 5");
  }
  PinholeCamera& c = s.camera;
  c.fx = intr[0];
  c.fy = intr[1];
  c.cx = intr[2];
  c.cy = intr[3];
  c.distortion.k1 = dist[0];
  c.distortion.k2 = dist[1];
  c.distortion.p1 = dist[2];
  c.distortion.p2 = dist[3];
  if (dist.size() == 5) c.distortion.k3 = dist[4];
  c.width = static_cast<int>(res[0]);
  c.height = static_cast<int>(res[1]);
  VO_RETURN_IF_ERROR(c.Validate(path));
  return s;
}

StatusOr<EurocSequence> EurocSequence::Open(const std::string& dir, const EurocOptions& options) {
  VO_RETURN_IF_ERROR(options.Validate().WithContext("EurocOptions"));
  std::error_code ec;
  fs::path mav0(dir);
  if (!fs::is_directory(mav0, ec)) return NotFoundError(dir + ": folder does not exist");
  if (!fs::is_directory(mav0 / "cam0", ec) && fs::is_directory(mav0 / "mav0", ec)) {
    mav0 /= "mav0";
  }
  for (const char* sub : {"cam0", "cam1"}) {
    if (!fs::is_directory(mav0 / sub, ec)) {
      return NotFoundError((mav0 / sub).string() + ": camera folder does not exist");
    }
  }
  EurocSequence seq;
  seq.mav0_ = mav0.string();
  seq.options_ = options;
  VO_ASSIGN_OR_RETURN(EurocCameraSensor s0,
                      ReadEurocCameraYaml((mav0 / "cam0" / "sensor.yaml").string()));
  VO_ASSIGN_OR_RETURN(EurocCameraSensor s1,
                      ReadEurocCameraYaml((mav0 / "cam1" / "sensor.yaml").string()));
  seq.calibration_.left = s0.camera;
  seq.calibration_.right = s1.camera;
  // p_c1 = T_C1_B * T_B_C0 * p_c0.
  seq.calibration_.T_right_left = s1.T_body_cam.inverse() * s0.T_body_cam;
  {
    auto r = StereoRectifier::Create(seq.calibration_);
    if (!r.ok()) return r.status().WithContext(seq.mav0_);
    seq.rectifier_ = std::move(r).value();
  }

  std::vector<CsvRow> rows0, rows1;
  VO_RETURN_IF_ERROR(ReadImageCsv((mav0 / "cam0" / "data.csv").string(), &rows0));
  VO_RETURN_IF_ERROR(ReadImageCsv((mav0 / "cam1" / "data.csv").string(), &rows1));
  // Drop rows whose image is missing ("skip") or cut the sequence there ("stop").
  const bool stop = options.missing_images == "stop";
  std::int64_t stop_at = INT64_MAX;
  auto filter = [&](std::vector<CsvRow>* rows, const char* cam) {
    std::vector<CsvRow> kept;
    for (const auto& r : *rows) {
      const fs::path p = mav0 / cam / "data" / r.file;
      if (fs::exists(p, ec)) {
        kept.push_back(r);
        continue;
      }
      seq.warnings_.push_back(std::string(cam) + "/data.csv:" + std::to_string(r.line) +
                              ": image data/" + r.file + " does not exist; " +
                              (stop ? "sequence stops here" : "row skipped"));
      if (stop) stop_at = std::min(stop_at, r.t_ns);
    }
    *rows = kept;
  };
  filter(&rows0, "cam0");
  filter(&rows1, "cam1");
  std::sort(rows1.begin(), rows1.end(),
            [](const CsvRow& a, const CsvRow& b) { return a.t_ns < b.t_ns; });
  std::vector<bool> used1(rows1.size(), false);
  const auto tol = static_cast<std::int64_t>(options.max_pair_offset_s * 1e9);
  for (const auto& r0 : rows0) {
    if (r0.t_ns >= stop_at) break;
    auto it = std::lower_bound(rows1.begin(), rows1.end(), r0.t_ns,
                               [](const CsvRow& a, std::int64_t t) { return a.t_ns < t; });
    int best = -1;
    std::int64_t best_dt = INT64_MAX;
    for (auto c : {it, it == rows1.begin() ? it : it - 1}) {
      if (c == rows1.end()) continue;
      const std::int64_t dt = std::llabs(c->t_ns - r0.t_ns);
      if (dt < best_dt) {
        best_dt = dt;
        best = static_cast<int>(c - rows1.begin());
      }
    }
    if (best < 0 || best_dt > tol) {
      seq.warnings_.push_back("cam0/data.csv:" + std::to_string(r0.line) +
                              ": no cam1 image within " + std::to_string(options.max_pair_offset_s) +
                              " s of t = " + std::to_string(r0.t_ns) + " ns; row skipped");
      continue;
    }
    used1[best] = true;
    seq.left_files_.push_back((mav0 / "cam0" / "data" / r0.file).string());
    seq.right_files_.push_back((mav0 / "cam1" / "data" / rows1[best].file).string());
    seq.stamps_ns_.push_back(r0.t_ns);
  }
  for (std::size_t k = 0; k < rows1.size(); ++k) {
    if (!used1[k] && rows1[k].t_ns < stop_at) {
      seq.warnings_.push_back("cam1/data.csv:" + std::to_string(rows1[k].line) +
                              ": no cam0 partner; row skipped");
    }
  }
  if (seq.left_files_.empty()) return NotFoundError(seq.mav0_ + ": no stereo pairs found");

  // IMU (optional).
  const fs::path imu_csv = mav0 / "imu0" / "data.csv";
  if (fs::exists(imu_csv, ec)) {
    Eigen::Isometry3d T_body_imu = Eigen::Isometry3d::Identity();
    const fs::path imu_yaml = mav0 / "imu0" / "sensor.yaml";
    if (fs::exists(imu_yaml, ec)) {
      std::map<std::string, std::vector<double>> lists;
      std::map<std::string, std::string> scalars;
      std::map<std::string, int> lines;
      VO_RETURN_IF_ERROR(ParseYaml(imu_yaml.string(), &lists, &scalars, &lines));
      VO_RETURN_IF_ERROR(ReadTBS(imu_yaml.string(), lists, lines, &T_body_imu));
      auto nd = scalars.find("gyroscope_noise_density");
      if (nd != scalars.end()) {
        std::vector<double> v;
        VO_RETURN_IF_ERROR(ParseNumbers(nd->second,
                                        imu_yaml.string() + ":" +
                                            std::to_string(lines["gyroscope_noise_density"]),
                                        &v));
        if (v.size() == 1 && v[0] > 0) seq.gyro_noise_density_ = v[0];
      }
    }
    // R_rect_imu = R_rect_raw * R_cam0_body * R_body_imu.
    seq.R_rect_imu_ = seq.rectifier_.R_rectleft_rawleft() * s0.T_body_cam.linear().transpose() *
                      T_body_imu.linear();
    std::ifstream in(imu_csv);
    std::string line;
    int line_no = 0;
    std::vector<double> v;
    while (std::getline(in, line)) {
      ++line_no;
      const std::string t = Trim(line);
      if (t.empty() || t[0] == '#') continue;
      const std::string where = imu_csv.string() + ":" + std::to_string(line_no);
      const std::size_t comma = t.find(',');
      if (comma == std::string::npos) return InvalidArgumentError(where + ": expected 7 values");
      char* end = nullptr;
      const std::string ts = t.substr(0, comma);
      const long long ns = std::strtoll(ts.c_str(), &end, 10);
      if (*end != '\0') return InvalidArgumentError(where + ": bad timestamp '" + ts + "'");
      VO_RETURN_IF_ERROR(ParseNumbers(t.substr(comma + 1), where, &v));
      if (v.size() != 6) {
        return InvalidArgumentError(where + ": " + std::to_string(v.size() + 1) +
                                    " values, expected 7 (t, gyro xyz, accel xyz)");
      }
      ImuSample s;
      s.t_ns = ns;
      s.gyro = Eigen::Vector3d(v[0], v[1], v[2]);
      s.accel = Eigen::Vector3d(v[3], v[4], v[5]);
      if (!seq.imu_.empty() && s.t_ns <= seq.imu_.back().t_ns) {
        return InvalidArgumentError(where + ": timestamp not increasing");
      }
      seq.imu_.push_back(s);
    }
  }

  // Ground truth (optional): T_W_C0 of the raw cam0; expressed for the
  // rectified left camera: T_W_rect = T_W_C0 * R_raw_rect.
  const fs::path gt_path = mav0.parent_path() / "gt" / "cam0_T_W_C0_tum.txt";
  if (fs::exists(gt_path, ec)) {
    VO_ASSIGN_OR_RETURN(Trajectory gt, ReadTrajectory(gt_path.string(), TrajectoryFormat::kTum));
    Eigen::Isometry3d R_raw_rect = Eigen::Isometry3d::Identity();
    R_raw_rect.linear() = seq.rectifier_.R_rectleft_rawleft().transpose();
    std::vector<Eigen::Isometry3d> poses;
    for (std::int64_t t_ns : seq.stamps_ns_) {
      const double t = static_cast<double>(t_ns) * 1e-9;
      int best = -1;
      double best_dt = 1e-3;
      for (std::size_t k = 0; k < gt.timestamps.size(); ++k) {
        const double dt = std::abs(gt.timestamps[k] - t);
        if (dt <= best_dt) {
          best_dt = dt;
          best = static_cast<int>(k);
        }
      }
      if (best < 0) {
        seq.warnings_.push_back(gt_path.string() + ": no pose within 1 ms of t = " +
                                std::to_string(t_ns) + " ns; ground truth not used");
        poses.clear();
        break;
      }
      poses.push_back(gt.poses[best] * R_raw_rect);
    }
    if (!poses.empty()) {
      const Eigen::Isometry3d inv0 = poses[0].inverse();
      for (const auto& p : poses) seq.ground_truth_.push_back(inv0 * p);
    }
  }
  return seq;
}

StatusOr<MotionPrior> EurocSequence::GyroPrior(std::int64_t t0, std::int64_t t1) const {
  if (imu_.size() < 2) return FailedPreconditionError(mav0_ + ": no IMU data");
  if (t1 < t0) return InvalidArgumentError("GyroPrior: t1 < t0");
  if (t0 < imu_.front().t_ns || t1 > imu_.back().t_ns) {
    return OutOfRangeError(mav0_ + ": IMU data does not cover [" + std::to_string(t0) + ", " +
                           std::to_string(t1) + "] ns");
  }
  const Eigen::Vector3d bias(options_.gyro_bias[0], options_.gyro_bias[1], options_.gyro_bias[2]);
  // Piecewise-constant (midpoint of neighbouring samples) integration of
  // dR/dt = R [w]x over [t0, t1]: R_imu0_imu1 = prod Exp(w dt).
  Eigen::Matrix3d R = Eigen::Matrix3d::Identity();
  // First sample interval [imu_[j], imu_[j+1]] that ends after t0.
  auto it = std::upper_bound(imu_.begin(), imu_.end(), t0,
                             [](std::int64_t t, const ImuSample& s) { return t < s.t_ns; });
  std::size_t j = it == imu_.begin() ? 0 : static_cast<std::size_t>(it - imu_.begin()) - 1;
  for (; j + 1 < imu_.size() && imu_[j].t_ns < t1; ++j) {
    const std::int64_t a = std::max(t0, imu_[j].t_ns);
    const std::int64_t b = std::min(t1, imu_[j + 1].t_ns);
    if (b <= a) continue;
    const double dt = static_cast<double>(b - a) * 1e-9;
    const Eigen::Vector3d w = 0.5 * (imu_[j].gyro + imu_[j + 1].gyro) - bias;
    R = R * ExpSO3(w * dt);
  }
  MotionPrior prior;
  prior.valid = true;
  prior.rotation_only = true;
  prior.T_prev_curr = Eigen::Isometry3d::Identity();
  prior.T_prev_curr.linear() = NearestRotation(R_rect_imu_ * R * R_rect_imu_.transpose());
  const double T = static_cast<double>(t1 - t0) * 1e-9;
  const double var = gyro_noise_density_ * gyro_noise_density_ * T +
                     std::pow(options_.gyro_bias_sigma * T, 2);
  prior.covariance = Matrix6d::Identity() * 1e6;  // translation unknown
  prior.covariance.topLeftCorner<3, 3>() = Eigen::Matrix3d::Identity() * std::max(var, 1e-12);
  return prior;
}

StatusOr<Eigen::Vector3d> EurocSequence::MeanGyro(std::int64_t t0, std::int64_t t1) const {
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  int n = 0;
  for (const auto& s : imu_) {
    if (s.t_ns >= t0 && s.t_ns <= t1) {
      sum += s.gyro;
      ++n;
    }
  }
  if (n == 0) return OutOfRangeError(mav0_ + ": no IMU samples in the interval");
  return Eigen::Vector3d(sum / n);
}

StatusOr<StereoFrame> EurocSequence::Read(int i) const {
  if (i < 0 || i >= size()) {
    return OutOfRangeError(mav0_ + ": frame " + std::to_string(i) + " outside [0, " +
                           std::to_string(size()) + ")");
  }
  cv::Mat raw_l, raw_r;
  VO_RETURN_IF_ERROR(io_internal::LoadGray8(left_files_[i], &raw_l));
  VO_RETURN_IF_ERROR(io_internal::LoadGray8(right_files_[i], &raw_r));
  StereoFrame f;
  f.index = i;
  f.timestamp = static_cast<double>(stamps_ns_[i]) * 1e-9;
  Status s = rectifier_.Rectify(raw_l, raw_r, &f.left, &f.right);
  if (!s.ok()) return s.WithContext(left_files_[i] + " / " + right_files_[i]);
  if (options_.imu_prior && i > 0 && imu_.size() >= 2) {
    auto p = GyroPrior(stamps_ns_[i - 1], stamps_ns_[i]);
    if (p.ok()) f.prior = *p;
  }
  return f;
}

}  // namespace vo
