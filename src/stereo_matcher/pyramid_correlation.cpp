// Copyright (c) 2026 The vo authors. BSD-3-Clause.
//
// Pyramid correlation stereo matcher (Doc 6.5 p.10-13, 16-18). See the header.
#include "vo/stereo_matcher/pyramid_correlation.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include <Eigen/LU>

#include "geometry/ray_approach.h"

namespace vo {

Status PyramidCorrelationOptions::Validate() const {
  VO_VALIDATE(!levels.empty(), "levels", levels.size());
  for (std::size_t i = 0; i < levels.size(); ++i) {
    VO_VALIDATE(levels[i] >= 0 && levels[i] <= 10, "levels", levels[i]);
    if (i > 0) VO_VALIDATE(levels[i] < levels[i - 1], "levels (strictly decreasing)", levels[i]);
  }
  VO_VALIDATE(template_size >= 5 && template_size <= 41 && template_size % 2 == 1,
              "template_size", template_size);
  VO_VALIDATE(std::isfinite(min_range) && min_range > 0.0, "min_range", min_range);
  VO_VALIDATE(max_range > min_range, "max_range", max_range);
  VO_VALIDATE(std::isfinite(epipolar_margin) && epipolar_margin >= 0.0, "epipolar_margin",
              epipolar_margin);
  VO_VALIDATE(min_score.size() == 1 || min_score.size() == levels.size(), "min_score",
              min_score.size());
  for (double s : min_score) VO_VALIDATE(s >= -1.0 && s <= 1.0, "min_score", s);
  VO_VALIDATE(std::isfinite(next_level_margin) && next_level_margin >= 1.0, "next_level_margin",
              next_level_margin);
  VO_VALIDATE(min_window >= 1, "min_window", min_window);
  VO_VALIDATE(ray_gap_threshold > 0.0, "ray_gap_threshold", ray_gap_threshold);
  VO_VALIDATE(std::isfinite(pixel_sigma_floor) && pixel_sigma_floor >= 0.0, "pixel_sigma_floor",
              pixel_sigma_floor);
  VO_VALIDATE(covariance_scale > 0.0, "covariance_scale", covariance_scale);
  VO_VALIDATE(refine_iterations >= 0 && refine_iterations <= 50, "refine_iterations",
              refine_iterations);
  return OkStatus();
}

namespace {

struct Range {  // inclusive, feature coordinates at one level
  double u_lo, u_hi, v_lo, v_hi;
};

double ToLevel(double x, int level) { return Level0ToLevel(x, level); }
double FromLevel(double x, int level) { return LevelToLevel0(x, level); }

class PyramidCorrelationMatcher final : public StereoMatcher {
 public:
  explicit PyramidCorrelationMatcher(const PyramidCorrelationOptions& o) : options_(o) {
    corr_.covariance_scale = o.covariance_scale;
    corr_.refine_iterations = o.refine_iterations;
  }
  std::string name() const override { return "pyramid_correlation"; }
  void WriteOptions(cv::FileStorage* fs) const override { vo::WriteOptions(options_, fs); }
  int RequiredPyramidLevels() const override { return options_.levels.front() + 1; }

 private:
  Status DoMatch(const FrameState& frame, const StereoCamera& camera, const FeatureSet& left,
                 std::vector<StereoFeature>* out) override;
  // MatchOneAffineFeature (Doc 6.5 p.13): returns false when rejected.
  bool MatchOne(const FrameState& frame, const Eigen::Vector2d& uv, const Range& box0,
                Eigen::Vector2d* right, Eigen::Matrix2d* cov, double* score) const;
  bool Triangulate(const StereoCamera& cam, const Eigen::Vector2d& l, const Eigen::Vector2d& r,
                   Eigen::Vector3d* p, double* gap) const;
  // Left feature i's stereo feature (search box, correlation, triangulation,
  // covariance); false when rejected.
  // F: camera.FundamentalLeftRight().
  bool MatchFeature(const FrameState& frame, const StereoCamera& camera, const Eigen::Matrix3d& F,
                    const FeatureSet& left, int i, StereoFeature* out) const;

  PyramidCorrelationOptions options_;
  NavCorimgOptions corr_;
};

bool PyramidCorrelationMatcher::MatchOne(const FrameState& frame, const Eigen::Vector2d& uv,
                                         const Range& box0, Eigen::Vector2d* right,
                                         Eigen::Matrix2d* cov, double* score) const {
  const int h = options_.template_size / 2;
  Range range{ToLevel(box0.u_lo, options_.levels[0]), ToLevel(box0.u_hi, options_.levels[0]),
              ToLevel(box0.v_lo, options_.levels[0]), ToLevel(box0.v_hi, options_.levels[0])};
  Eigen::Vector2d found;
  CorrelationResult res;
  for (std::size_t li = 0; li < options_.levels.size(); ++li) {
    const int level = options_.levels[li];
    const cv::Mat& L = frame.left_pyramid[static_cast<std::size_t>(level)];
    const cv::Mat& R = frame.right_pyramid[static_cast<std::size_t>(level)];
    const Eigen::Vector2d fl(ToLevel(uv.x(), level), ToLevel(uv.y(), level));
    const int tx = static_cast<int>(std::lround(fl.x())), ty = static_cast<int>(std::lround(fl.y()));
    const Eigen::Vector2d frac = fl - Eigen::Vector2d(tx, ty);  // the slide's "HACK" offset
    if (tx - h < 0 || ty - h < 0 || tx + h >= L.cols || ty + h >= L.rows) return false;
    // Template-centre positions to search, +1 each side so an edge peak has its
    // 3x3 neighbourhood, at least min_window wide (p.13).
    auto span = [&](double lo, double hi, double f, int* a, int* b) {
      *a = static_cast<int>(std::floor(lo - f)) - 1;
      *b = static_cast<int>(std::ceil(hi - f)) + 1;
      const int need = options_.min_window + 2 - (*b - *a + 1);
      if (need > 0) {
        *a -= need / 2;
        *b += need - need / 2;
      }
    };
    if (!(std::isfinite(range.u_lo) && std::isfinite(range.u_hi) && std::isfinite(range.v_lo) &&
          std::isfinite(range.v_hi)) ||
        std::max(std::abs(range.u_lo), std::abs(range.u_hi)) > 1e6 ||
        std::max(std::abs(range.v_lo), std::abs(range.v_hi)) > 1e6) {
      return false;
    }
    int cx0, cx1, cy0, cy1;
    span(range.u_lo, range.u_hi, frac.x(), &cx0, &cx1);
    span(range.v_lo, range.v_hi, frac.y(), &cy0, &cy1);
    // Clip so the search image stays inside the right image (never read out).
    cx0 = std::max(cx0, h);
    cy0 = std::max(cy0, h);
    cx1 = std::min(cx1, R.cols - 1 - h);
    cy1 = std::min(cy1, R.rows - 1 - h);
    if (cx1 - cx0 + 1 < 3 || cy1 - cy0 + 1 < 3) return false;
    const cv::Mat templ = L(cv::Rect(tx - h, ty - h, 2 * h + 1, 2 * h + 1));
    const cv::Mat search = R(cv::Rect(cx0 - h, cy0 - h, cx1 - cx0 + 2 * h + 1, cy1 - cy0 + 2 * h + 1));
    NavCorimgOptions opt = corr_;
    if (level != options_.levels.back()) opt.refine_iterations = 0;  // only the final level
    if (!NavCorimg(templ, search, &res, nullptr, opt).ok() || !res.ok) return false;
    const double min_score =
        options_.min_score.size() == 1 ? options_.min_score[0] : options_.min_score[li];
    if (res.score < min_score) return false;
    found = res.offset + Eigen::Vector2d(cx0 - h, cy0 - h) + frac;  // right feature, this level
    if (li + 1 < options_.levels.size()) {
      // Next level: 2^(dl) x the recovered move ± margin (p.13).
      const int next = options_.levels[li + 1];
      const double scale = static_cast<double>(1 << (level - next));
      const Eigen::Vector2d move = (found - fl) * scale;
      const Eigen::Vector2d pred =
          Eigen::Vector2d(ToLevel(uv.x(), next), ToLevel(uv.y(), next)) + move;
      const double m = options_.next_level_margin;
      range = {pred.x() - m, pred.x() + m, pred.y() - m, pred.y() + m};
    }
  }
  const int last = options_.levels.back();
  *right = Eigen::Vector2d(FromLevel(found.x(), last), FromLevel(found.y(), last));
  const double s2 = static_cast<double>(1 << last) * static_cast<double>(1 << last);
  *cov = res.covariance * s2;
  *score = res.score;
  return cov->allFinite();
}

bool PyramidCorrelationMatcher::Triangulate(const StereoCamera& cam, const Eigen::Vector2d& l,
                                            const Eigen::Vector2d& r, Eigen::Vector3d* p,
                                            double* gap) const {
  // Rays (Doc 6.5 p.17): both cameras share K and orientation; right centre at
  // (b, 0, 0).
  const Eigen::Vector3d dl((l.x() - cam.cx) / cam.fx, (l.y() - cam.cy) / cam.fy, 1.0);
  const Eigen::Vector3d dr((r.x() - cam.cx) / cam.fx, (r.y() - cam.cy) / cam.fy, 1.0);
  const Eigen::Vector3d cr(cam.baseline, 0.0, 0.0);
  const internal::RayApproach ra = internal::ClosestApproach(Eigen::Vector3d::Zero(), dl, cr, dr);
  if (ra.parallel || ra.p1.z() <= 0.0 || ra.p2.z() <= 0.0) return false;
  if (gap != nullptr) {
    const double g_left = (cam.ProjectLeft(ra.p1) - cam.ProjectLeft(ra.p2)).lpNorm<1>();
    const double g_right = (cam.ProjectRight(ra.p1) - cam.ProjectRight(ra.p2)).lpNorm<1>();
    *gap = std::max(g_left, g_right);
  }
  *p = 0.5 * (ra.p1 + ra.p2);
  return p->allFinite();
}

Status PyramidCorrelationMatcher::DoMatch(const FrameState& frame, const StereoCamera& camera,
                                          const FeatureSet& left, std::vector<StereoFeature>* out) {
  const int need = RequiredPyramidLevels();
  if (static_cast<int>(frame.left_pyramid.size()) < need ||
      static_cast<int>(frame.right_pyramid.size()) < need) {
    return FailedPreconditionError("pyramid_correlation needs " + std::to_string(need) +
                                   " pyramid levels, the frame has " +
                                   std::to_string(std::min(frame.left_pyramid.size(),
                                                           frame.right_pyramid.size())));
  }
  for (int k = 0; k < need; ++k) {
    if (frame.left_pyramid[static_cast<std::size_t>(k)].size() !=
        frame.right_pyramid[static_cast<std::size_t>(k)].size()) {
      return InvalidArgumentError("pyramid_correlation: left/right pyramid level " +
                                  std::to_string(k) + " sizes differ");
    }
  }
  // The features in contiguous chunks, one task each (a feature's match
  // depends on it alone), joined in order: the same output for any number of
  // chunks.
  const Eigen::Matrix3d F = camera.FundamentalLeftRight();
  const int n = static_cast<int>(left.features.size());
  const int chunks = TaskChunks(task_runner(), n, 16);
  std::vector<std::vector<StereoFeature>> parts(static_cast<std::size_t>(chunks));
  RunChunks(task_runner(), n, chunks, [&](int c, int begin, int end) {
    for (int i = begin; i < end; ++i) {
      StereoFeature sf;
      if (MatchFeature(frame, camera, F, left, i, &sf)) parts[static_cast<std::size_t>(c)].push_back(sf);
    }
  });
  for (const auto& part : parts) out->insert(out->end(), part.begin(), part.end());
  return OkStatus();
}

bool PyramidCorrelationMatcher::MatchFeature(const FrameState& frame, const StereoCamera& camera,
                                             const Eigen::Matrix3d& F, const FeatureSet& left,
                                             int i, StereoFeature* out) const {
  const cv::Mat& L0 = frame.left();
  // Disparity range from the range limits (Doc 6.5 p.12).
  const double d_max = camera.fx * camera.baseline / options_.min_range;
  const double d_min = camera.fx * camera.baseline / options_.max_range;
  const double m = options_.epipolar_margin;
  const Feature2D& f = left.features[static_cast<std::size_t>(i)];
  const Eigen::Vector2d uv = f.uv;
  if (!uv.allFinite() || uv.x() < 0 || uv.y() < 0 || uv.x() > L0.cols - 1 || uv.y() > L0.rows - 1) {
    return false;
  }
  // Epipolar search box (Doc 6.5 p.12), general line a u + b v + c = 0.
  const Eigen::Vector3d line = F * Eigen::Vector3d(uv.x(), uv.y(), 1.0);
  const double a = line.x(), b = line.y(), c = line.z();
  Range box;
  box.u_lo = std::max(0.0, uv.x() - d_max);
  box.u_hi = std::min(static_cast<double>(L0.cols - 1), uv.x() - d_min);
  if (box.u_hi < box.u_lo) return false;
  if (std::abs(b) > 1e-9 * std::hypot(a, b)) {
    // Not vertical: rows spanned by the line over the columns, ± margin. A
    // horizontal line spans a single row; the margin still gives the box its
    // height (the slide's suspected window bug).
    const double v1 = -(a * box.u_lo + c) / b, v2 = -(a * box.u_hi + c) / b;
    box.v_lo = std::max(0.0, std::min(v1, v2) - m);
    box.v_hi = std::min(static_cast<double>(L0.rows - 1), std::max(v1, v2) + m);
    if (std::abs(a) > 1e-9 * std::abs(b)) {
      // A slanted line: the columns it crosses inside the row band are what we
      // have; the rectangle above already contains them.
    }
  } else if (std::abs(a) > 0.0) {
    // Vertical line u = -c / a: a column band, all rows.
    const double u_line = -c / a;
    box.u_lo = std::max(box.u_lo, u_line - m);
    box.u_hi = std::min(box.u_hi, u_line + m);
    box.v_lo = 0.0;
    box.v_hi = L0.rows - 1.0;
  } else {
    return false;  // degenerate F (no epipolar constraint)
  }
  if (box.u_hi < box.u_lo || box.v_hi < box.v_lo) return false;

  Eigen::Vector2d right;
  Eigen::Matrix2d cov_d;
  double score = 0;
  if (!MatchOne(frame, uv, box, &right, &cov_d, &score)) return false;
  const double disparity = uv.x() - right.x();
  if (!(disparity > 0.0)) return false;

  Eigen::Vector3d p;
  double gap = 0;
  if (!Triangulate(camera, uv, right, &p, &gap)) return false;
  if (gap > options_.ray_gap_threshold) return false;  // FeaturesRayGaps (p.16-17)

  // Per-image Sigma: half the relative offset's Sigma plus the floor.
  const double fl2 = options_.pixel_sigma_floor * options_.pixel_sigma_floor;
  const Eigen::Matrix2d cov_img = 0.5 * cov_d + fl2 * Eigen::Matrix2d::Identity();
  // FeaturesCov (p.16, 18), Sigma form: J diag(Sl, Sr) J^T, J numerical.
  Eigen::Matrix<double, 3, 4> J;
  bool ok = true;
  const double hstep = 1e-3;
  for (int k = 0; k < 4 && ok; ++k) {
    Eigen::Vector4d x(uv.x(), uv.y(), right.x(), right.y()), xp = x, xm = x;
    xp(k) += hstep;
    xm(k) -= hstep;
    Eigen::Vector3d pp, pm;
    ok = Triangulate(camera, xp.head<2>(), xp.tail<2>(), &pp, nullptr) &&
         Triangulate(camera, xm.head<2>(), xm.tail<2>(), &pm, nullptr);
    if (ok) J.col(k) = (pp - pm) / (2.0 * hstep);
  }
  if (!ok) return false;
  Eigen::Matrix4d S = Eigen::Matrix4d::Zero();
  S.topLeftCorner<2, 2>() = cov_img;
  S.bottomRightCorner<2, 2>() = cov_img;
  const Eigen::Matrix3d cov3 = J * S * J.transpose();
  if (!cov3.allFinite()) return false;

  StereoFeature sf;
  sf.left = f;
  sf.left.covariance = cov_img;
  sf.right = f;
  sf.right.uv = right;
  sf.right.covariance = cov_img;
  sf.right.score = score;
  sf.p_cam = p;
  sf.covariance = cov3;
  sf.left_index = i;
  sf.right_index = -1;
  sf.track_id = f.track_id;
  *out = sf;
  return true;
}

}  // namespace

StatusOr<std::unique_ptr<StereoMatcher>> MakePyramidCorrelationMatcher(
    const PyramidCorrelationOptions& options) {
  VO_RETURN_IF_ERROR(options.Validate());
  return std::unique_ptr<StereoMatcher>(new PyramidCorrelationMatcher(options));
}

}  // namespace vo
