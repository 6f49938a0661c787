// Copyright (c) 2026 The vo authors. BSD-3-Clause.
#include "correlation/patch_refine.h"

#include <algorithm>
#include <cmath>
#include <vector>

#include <opencv2/imgproc.hpp>

namespace vo {
namespace internal {
namespace {

// Vertex offset in [-0.5, 0.5] of the parabola through (-1, cm), (0, c0),
// (1, cp); false when it does not open upwards.
bool ParabolaVertex(double cm, double c0, double cp, double* delta) {
  const double curv = cm - 2.0 * c0 + cp;
  if (!(curv > 0.0)) return false;
  *delta = std::clamp(0.5 * (cm - cp) / curv, -0.5, 0.5);
  return true;
}

}  // namespace

bool RefineByPatchSsd(const cv::Mat& ref, const Eigen::Vector2d& ref_uv, const cv::Mat& img,
                      const Eigen::Vector2d& guess_uv, int window, int search_x, int search_y,
                      Eigen::Vector2d* refined) {
  if (ref.empty() || img.empty() || window < 3 || window % 2 == 0 || search_x < 0 ||
      search_y < 0 || (search_x == 0 && search_y == 0) || !ref_uv.allFinite() ||
      !guess_uv.allFinite()) {
    return false;
  }
  const int w = window;
  cv::Mat patch, strip;
  cv::getRectSubPix(ref, cv::Size(w, w),
                    cv::Point2f(static_cast<float>(ref_uv.x()), static_cast<float>(ref_uv.y())),
                    patch, CV_32F);
  cv::getRectSubPix(img, cv::Size(w + 2 * search_x, w + 2 * search_y),
                    cv::Point2f(static_cast<float>(guess_uv.x()), static_cast<float>(guess_uv.y())),
                    strip, CV_32F);
  const double n = static_cast<double>(w) * w;
  const double mean_ref = cv::sum(patch)[0] / n;
  const int nx = 2 * search_x + 1, ny = 2 * search_y + 1;
  std::vector<double> cost(static_cast<std::size_t>(nx * ny));
  for (int oy = 0; oy < ny; ++oy) {
    for (int ox = 0; ox < nx; ++ox) {
      double sum = 0.0;
      for (int y = 0; y < w; ++y) {
        const float* r = strip.ptr<float>(oy + y) + ox;
        for (int x = 0; x < w; ++x) sum += r[x];
      }
      const double dm = sum / n - mean_ref;
      double c = 0.0;
      for (int y = 0; y < w; ++y) {
        const float* p = patch.ptr<float>(y);
        const float* r = strip.ptr<float>(oy + y) + ox;
        for (int x = 0; x < w; ++x) {
          const double e = (r[x] - p[x]) - dm;
          c += e * e;
        }
      }
      cost[static_cast<std::size_t>(oy * nx + ox)] = c;
    }
  }
  const int best = static_cast<int>(std::min_element(cost.begin(), cost.end()) - cost.begin());
  const int bx = best % nx, by = best / nx;
  auto at = [&](int x, int y) { return cost[static_cast<std::size_t>(y * nx + x)]; };
  double dx = 0.0, dy = 0.0;
  if (search_x > 0) {
    if (bx == 0 || bx == nx - 1) return false;
    if (!ParabolaVertex(at(bx - 1, by), at(bx, by), at(bx + 1, by), &dx)) return false;
  }
  if (search_y > 0) {
    if (by == 0 || by == ny - 1) return false;
    if (!ParabolaVertex(at(bx, by - 1), at(bx, by), at(bx, by + 1), &dy)) return false;
  }
  const Eigen::Vector2d r = guess_uv + Eigen::Vector2d(bx - search_x + dx, by - search_y + dy);
  if (!r.allFinite()) return false;
  *refined = r;
  return true;
}

}  // namespace internal
}  // namespace vo
