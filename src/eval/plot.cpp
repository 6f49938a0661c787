// Copyright (c) 2026 The vo authors. BSD-3-Clause.
#include <algorithm>
#include <cmath>
#include <cstdio>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "vo/eval/consistency.h"
#include "vo/eval/metrics.h"

namespace vo {
namespace eval {
namespace {

struct Axes {
  double x0, x1, y0, y1;  // data range
  int W, H, margin;
  cv::Point ToPx(double x, double y) const {
    const double u = margin + (x - x0) / (x1 - x0) * (W - 2 * margin);
    const double v = H - margin - (y - y0) / (y1 - y0) * (H - 2 * margin);
    return cv::Point(static_cast<int>(std::lround(u)), static_cast<int>(std::lround(v)));
  }
};

std::string Fmt(double v) {
  char buf[32];
  std::snprintf(buf, sizeof(buf), "%.3g", v);
  return buf;
}

void DrawFrame(cv::Mat* img, const Axes& a, const std::string& xlabel, const std::string& ylabel,
               const std::string& title) {
  const cv::Scalar black(0, 0, 0), grid(220, 220, 220);
  for (int k = 0; k <= 5; ++k) {
    const double x = a.x0 + (a.x1 - a.x0) * k / 5.0, y = a.y0 + (a.y1 - a.y0) * k / 5.0;
    cv::line(*img, a.ToPx(x, a.y0), a.ToPx(x, a.y1), grid, 1);
    cv::line(*img, a.ToPx(a.x0, y), a.ToPx(a.x1, y), grid, 1);
    cv::putText(*img, Fmt(x), a.ToPx(x, a.y0) + cv::Point(-15, 20), cv::FONT_HERSHEY_SIMPLEX, 0.4,
                black, 1, cv::LINE_AA);
    cv::putText(*img, Fmt(y), a.ToPx(a.x0, y) + cv::Point(-55, 4), cv::FONT_HERSHEY_SIMPLEX, 0.4,
                black, 1, cv::LINE_AA);
  }
  cv::rectangle(*img, a.ToPx(a.x0, a.y1), a.ToPx(a.x1, a.y0), black, 1);
  cv::putText(*img, xlabel, cv::Point(a.W / 2 - 40, a.H - 12), cv::FONT_HERSHEY_SIMPLEX, 0.5,
              black, 1, cv::LINE_AA);
  cv::putText(*img, ylabel, cv::Point(8, a.margin - 20), cv::FONT_HERSHEY_SIMPLEX, 0.5, black, 1,
              cv::LINE_AA);
  cv::putText(*img, title, cv::Point(a.margin, 22), cv::FONT_HERSHEY_SIMPLEX, 0.6, black, 1,
              cv::LINE_AA);
}

Status Save(const std::string& path, const cv::Mat& img) {
  try {
    if (!cv::imwrite(path, img)) return NotFoundError(path + ": cannot write PNG");
  } catch (const cv::Exception& e) {
    return InvalidArgumentError(path + ": cannot write PNG: " + e.what());
  }
  return OkStatus();
}

}  // namespace

Status PlotTopView(const std::string& png_path, const std::vector<Eigen::Isometry3d>& gt,
                   const std::vector<Eigen::Isometry3d>& est) {
  if (gt.empty() && est.empty()) return InvalidArgumentError(png_path + ": nothing to plot");
  double x0 = 1e300, x1 = -1e300, z0 = 1e300, z1 = -1e300;
  for (const auto* traj : {&gt, &est}) {
    for (const auto& T : *traj) {
      if (!T.translation().allFinite()) continue;
      x0 = std::min(x0, T.translation().x());
      x1 = std::max(x1, T.translation().x());
      z0 = std::min(z0, T.translation().z());
      z1 = std::max(z1, T.translation().z());
    }
  }
  if (x0 > x1) return InvalidArgumentError(png_path + ": no finite positions");
  // Equal scale on both axes.
  const double span = std::max({x1 - x0, z1 - z0, 1e-3}) * 1.1;
  const double xc = 0.5 * (x0 + x1), zc = 0.5 * (z0 + z1);
  Axes a{xc - span / 2, xc + span / 2, zc - span / 2, zc + span / 2, 800, 800, 70};
  cv::Mat img(a.H, a.W, CV_8UC3, cv::Scalar(255, 255, 255));
  DrawFrame(&img, a, "x [m]", "z [m]", "top view: ground truth (green), estimate (red)");
  auto draw = [&](const std::vector<Eigen::Isometry3d>& t, const cv::Scalar& colour) {
    std::vector<cv::Point> pts;
    for (const auto& T : t) {
      if (T.translation().allFinite()) pts.push_back(a.ToPx(T.translation().x(), T.translation().z()));
    }
    if (pts.size() >= 2) cv::polylines(img, pts, false, colour, 2, cv::LINE_AA);
    if (!pts.empty()) cv::circle(img, pts.front(), 5, colour, 2, cv::LINE_AA);
  };
  draw(gt, cv::Scalar(0, 160, 0));
  draw(est, cv::Scalar(0, 0, 220));
  return Save(png_path, img);
}

Status PlotErrorOverDistance(const std::string& png_path, const Evaluation& e,
                             const std::vector<Eigen::Isometry3d>& gt) {
  if (e.segments.empty()) {
    return FailedPreconditionError(png_path + ": no KITTI segments to plot (sequence too short)");
  }
  const std::vector<double> dist = CumulativeDistance(gt);
  double ymax = 0;
  for (const auto& s : e.segments) ymax = std::max(ymax, 100.0 * s.t_err);
  if (!(ymax > 0)) ymax = 1.0;
  Axes a{0.0, std::max(1e-3, e.path_m), 0.0, ymax * 1.1, 900, 500, 70};
  cv::Mat img(a.H, a.W, CV_8UC3, cv::Scalar(255, 255, 255));
  DrawFrame(&img, a, "segment start [m]", "t_err [%]", "translational error per segment length");
  const cv::Scalar colours[] = {{200, 0, 0},   {0, 150, 0},   {0, 0, 200}, {200, 0, 200},
                                {0, 150, 150}, {150, 150, 0}, {90, 90, 90}, {0, 90, 200}};
  for (std::size_t li = 0; li < e.segment_lengths_m.size(); ++li) {
    const cv::Scalar c = colours[li % 8];
    std::vector<cv::Point> pts;
    for (const auto& s : e.segments) {
      if (s.length_m != e.segment_lengths_m[li] || s.first >= static_cast<int>(dist.size())) continue;
      pts.push_back(a.ToPx(dist[s.first], 100.0 * s.t_err));
    }
    if (pts.size() >= 2) cv::polylines(img, pts, false, c, 1, cv::LINE_AA);
    cv::putText(img, "L=" + Fmt(e.segment_lengths_m[li]) + " m",
                cv::Point(a.W - a.margin - 90, a.margin + 18 * static_cast<int>(li + 1)),
                cv::FONT_HERSHEY_SIMPLEX, 0.45, c, 1, cv::LINE_AA);
  }
  return Save(png_path, img);
}

Status PlotErrorsWithSigma(const std::string& png_path, const CovarianceConsistency& c) {
  if (c.frame.empty()) return InvalidArgumentError(png_path + ": no frames to plot");
  // Six panels (rows): rotation in degrees, translation in metres.
  const char* names[6] = {"rx [deg]", "ry [deg]", "rz [deg]", "tx [m]", "ty [m]", "tz [m]"};
  const int W = 900, H = 200;
  cv::Mat img(6 * H, W, CV_8UC3, cv::Scalar(255, 255, 255));
  const double f0 = c.frame.front(), f1 = std::max<double>(c.frame.back(), f0 + 1);
  for (int k = 0; k < 6; ++k) {
    const double unit = k < 3 ? 180.0 / M_PI : 1.0;
    double ymax = 0.0;
    for (std::size_t i = 0; i < c.frame.size(); ++i) {
      ymax = std::max({ymax, std::abs(c.error[i][k]) * unit, 3.0 * c.sigma[i][k] * unit});
    }
    if (!(ymax > 0.0) || !std::isfinite(ymax)) ymax = 1.0;
    Axes a{f0, f1, -1.1 * ymax, 1.1 * ymax, W, H, 60};
    cv::Mat panel = img(cv::Rect(0, k * H, W, H));
    DrawFrame(&panel, a, k == 5 ? "frame" : "", names[k],
              k == 0 ? "error per frame (blue) and +-3 sigma of its covariance (grey)" : "");
    std::vector<cv::Point> up, down, err;
    for (std::size_t i = 0; i < c.frame.size(); ++i) {
      const double s3 = 3.0 * c.sigma[i][k] * unit;
      up.push_back(a.ToPx(c.frame[i], s3));
      down.push_back(a.ToPx(c.frame[i], -s3));
      err.push_back(a.ToPx(c.frame[i], c.error[i][k] * unit));
    }
    cv::polylines(panel, up, false, cv::Scalar(150, 150, 150), 1, cv::LINE_AA);
    cv::polylines(panel, down, false, cv::Scalar(150, 150, 150), 1, cv::LINE_AA);
    cv::polylines(panel, err, false, cv::Scalar(200, 60, 0), 1, cv::LINE_AA);
  }
  return Save(png_path, img);
}

}  // namespace eval
}  // namespace vo
