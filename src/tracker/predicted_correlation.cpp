// Copyright (c) 2026 The vo authors. BSD-3-Clause.
//
// "predicted_correlation" tracker (Doc 6.5 p.20-23, p.5, p.13). See the header
// for the algorithm; this file documents the details.
//
// Pixel convention between pyramid levels (frame_state.h, Level0ToLevel):
// u_k = u_0 / 2^k, so OFFSETS between two points scale exactly by s = 2^-k.
//
// Local warp (Doc 6.5 p.22). With x = a pixel's offset from the previous
// feature position u_prev and u_ref = the correlation result in the current
// image (both level-0 pixels), the warp is
//   y(x) = u_ref + (A x + t) / (1 + g^T x),
// A 2x2, t 2-vector, g 2-vector (g = 0 for "affine"). The feature moves to
// u_ref + t. At level k (x_k = s x) the same warp has A_k = A, t_k = s t,
// g_k = g / s. The residual of one patch pixel is
//   r(x) = alpha I_curr(y(x)) + beta - I_prev(u_prev + x),
// gain alpha and bias beta absorbing the brightness change that the
// pseudo-normalised correlation ignores (Doc 6.5 p.14). Parameters
// theta = [A00 A01 A10 A11 t0 t1 g0 g1 alpha beta].
//
// Refined covariance: at the LM optimum the Gauss-Newton covariance of theta is
// sigma_r^2 (J^T J)^-1 with sigma_r^2 = SSR / (n - p), the residual variance
// (it already contains the noise of BOTH images, since r subtracts the noisy
// template), floored at min_noise_sigma^2. The 2x2 block of t (marginal over
// A, g, alpha, beta) at level k is scaled by 4^k to level-0 px^2.
#include "vo/tracker/predicted_correlation.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include <Eigen/Cholesky>
#include <Eigen/LU>

#include "tracker/normal_equations.h"
#include "tracker/warp_residuals.h"
#include "vo/correlation/nav_corimg.h"
#include "vo/geometry/prediction.h"
#include "vo/geometry/so3.h"

namespace vo {

Status PredictedCorrelationOptions::Validate() const {
  VO_VALIDATE(!levels.empty(), "levels", levels.size());
  for (std::size_t i = 0; i < levels.size(); ++i) {
    VO_VALIDATE(levels[i] >= 0 && levels[i] <= 8, "levels", levels[i]);
    if (i > 0) VO_VALIDATE(levels[i] < levels[i - 1], "levels (strictly decreasing)", levels[i]);
  }
  VO_VALIDATE(template_size % 2 == 1 && template_size >= 5 && template_size <= 41,
              "template_size", template_size);
  VO_VALIDATE(min_search_half >= 2, "min_search_half", min_search_half);
  VO_VALIDATE(max_search_half >= min_search_half && max_search_half <= 512, "max_search_half",
              max_search_half);
  VO_VALIDATE(std::isfinite(sigma_multiplier) && sigma_multiplier > 0.0, "sigma_multiplier",
              sigma_multiplier);
  VO_VALIDATE(std::isfinite(window_margin) && window_margin >= 0.0, "window_margin",
              window_margin);
  VO_VALIDATE(!min_score.empty(), "min_score", min_score.size());
  for (double s : min_score) VO_VALIDATE(s >= -1.0 && s <= 1.0, "min_score", s);
  VO_VALIDATE(next_level_margin >= 2 && next_level_margin <= 32, "next_level_margin",
              next_level_margin);
  VO_VALIDATE(refine == "homography" || refine == "affine" || refine == "none", "refine",
              refine);
  if (refine != "none") {
    VO_VALIDATE(!refine_levels.empty(), "refine_levels", refine_levels.size());
  }
  for (std::size_t i = 0; i < refine_levels.size(); ++i) {
    VO_VALIDATE(std::find(levels.begin(), levels.end(), refine_levels[i]) != levels.end(),
                "refine_levels (each must be in levels)", refine_levels[i]);
    if (i > 0) {
      VO_VALIDATE(refine_levels[i] < refine_levels[i - 1], "refine_levels (strictly decreasing)",
                  refine_levels[i]);
    }
  }
  VO_VALIDATE(refine_patch_size % 2 == 1 && refine_patch_size >= 5 && refine_patch_size <= 41,
              "refine_patch_size", refine_patch_size);
  VO_VALIDATE(helper_window_min <= -1 && helper_window_min >= -32, "helper_window_min",
              helper_window_min);
  VO_VALIDATE(helper_window_max >= 1 && helper_window_max <= 32, "helper_window_max",
              helper_window_max);
  VO_VALIDATE(helper_min_score >= -1.0 && helper_min_score <= 1.0, "helper_min_score",
              helper_min_score);
  VO_VALIDATE(helper_search_half >= 2 && helper_search_half <= 16, "helper_search_half",
              helper_search_half);
  VO_VALIDATE(std::isfinite(helper_min_area) && helper_min_area >= 0.0, "helper_min_area",
              helper_min_area);
  VO_VALIDATE(refine_min_score >= -1.0 && refine_min_score <= 1.0, "refine_min_score",
              refine_min_score);
  VO_VALIDATE(std::isfinite(max_refine_shift) && max_refine_shift > 0.0, "max_refine_shift",
              max_refine_shift);
  VO_VALIDATE(max_iterations >= 1 && max_iterations <= 200, "max_iterations", max_iterations);
  VO_VALIDATE(cost_tolerance >= 0.0 && cost_tolerance < 1.0, "cost_tolerance", cost_tolerance);
  VO_VALIDATE(max_rejections >= 0 && max_rejections <= 200, "max_rejections", max_rejections);
  VO_VALIDATE(std::isfinite(min_noise_sigma) && min_noise_sigma > 0.0, "min_noise_sigma",
              min_noise_sigma);
  return OkStatus();
}

namespace internal {
namespace {

constexpr int kNumParams = kNormalEquationParams;
using Vector10d = Eigen::Matrix<double, kNumParams, 1>;
using Matrix10d = Eigen::Matrix<double, kNumParams, kNumParams>;

// Level mapping of frame_state.h.
inline Eigen::Vector2d ToLevel(const Eigen::Vector2d& u0, int k) { return Level0ToLevel(u0, k); }
inline Eigen::Vector2d FromLevel(const Eigen::Vector2d& uk, int k) { return LevelToLevel0(uk, k); }

inline int RoundToInt(double v) { return static_cast<int>(std::lround(v)); }

// Pseudo-normalised correlation (Doc 6.5 p.14) of two equally long samples.
double PseudoNormalisedScore(const std::vector<double>& a, const std::vector<double>& b) {
  const double n = static_cast<double>(a.size());
  if (a.empty()) return 0.0;
  double sa = 0, sb = 0;
  for (std::size_t i = 0; i < a.size(); ++i) {
    sa += a[i];
    sb += b[i];
  }
  const double ma = sa / n, mb = sb / n;
  double sab = 0, saa = 0, sbb = 0;
  for (std::size_t i = 0; i < a.size(); ++i) {
    const double da = a[i] - ma, db = b[i] - mb;
    sab += da * db;
    saa += da * da;
    sbb += db * db;
  }
  const double den = saa + sbb;
  return den > 0.0 ? 2.0 * sab / den : 0.0;
}

struct Match {
  Eigen::Vector2d uv = Eigen::Vector2d::Zero();  // level-k pixels
  Eigen::Matrix2d covariance = Eigen::Matrix2d::Identity();  // level-k px^2
  double score = 0.0;
};

// Warp parameters in LEVEL-0 units (see the file comment).
struct Warp {
  Eigen::Matrix2d A = Eigen::Matrix2d::Identity();
  Eigen::Vector2d t = Eigen::Vector2d::Zero();
  Eigen::Vector2d g = Eigen::Vector2d::Zero();
  double alpha = 1.0;
  double beta = 0.0;
};

class PredictedCorrelationTracker final : public Tracker {
 public:
  explicit PredictedCorrelationTracker(const PredictedCorrelationOptions& options)
      : options_(options) {}

  std::string name() const override { return "predicted_correlation"; }
  TrackerMode mode() const override { return TrackerMode::kTrackIntoLeft; }
  void WriteOptions(cv::FileStorage* fs) const override { vo::WriteOptions(options_, fs); }
  int RequiredPyramidLevels() const override {
    return *std::max_element(options_.levels.begin(), options_.levels.end()) + 1;
  }

 private:
  Status DoTrack(const TrackingInput& input, TrackingOutput* out) override {
    const FrameState& prev = *input.prev;
    const FrameState& curr = *input.curr;
    const StereoCamera& cam = *input.camera;
    const int need = RequiredPyramidLevels();
    if (static_cast<int>(prev.left_pyramid.size()) < need ||
        static_cast<int>(curr.left_pyramid.size()) < need) {
      return FailedPreconditionError(
          "predicted_correlation: needs " + std::to_string(need) +
          " left pyramid levels, prev has " + std::to_string(prev.left_pyramid.size()) +
          ", curr has " + std::to_string(curr.left_pyramid.size()));
    }
    if (!input.T_prev_curr_predicted.matrix().allFinite()) {
      return InvalidArgumentError("predicted_correlation: T_prev_curr_predicted is not finite");
    }
    if (!input.prediction_covariance.allFinite()) {
      return InvalidArgumentError("predicted_correlation: prediction_covariance is not finite");
    }
    if (!(cam.fx > 0.0 && cam.fy > 0.0)) {
      return InvalidArgumentError("predicted_correlation: camera focal length must be > 0");
    }
    // Doc 6.5 p.5, p.21: the expected 2-D motion from the 3-D feature and the
    // predicted camera motion (T_curr_prev = T_prev_curr^-1, types.h).
    const Eigen::Isometry3d T_curr_prev = input.T_prev_curr_predicted.inverse();
    const Matrix6d& S6 = input.prediction_covariance;

    // The features in contiguous chunks, one task each (each feature's track
    // depends on it alone), joined in order: the same output for any number
    // of chunks.
    const int n = static_cast<int>(prev.stereo.size());
    const int chunks = TaskChunks(task_runner(), n, 16);
    std::vector<std::vector<std::pair<int, Feature2D>>> parts(static_cast<std::size_t>(chunks));
    RunChunks(task_runner(), n, chunks, [&](int c, int begin, int end) {
      for (int i = begin; i < end; ++i) {
        Feature2D f;
        if (TrackOne(prev, curr, cam, T_curr_prev, S6, i, &f)) {
          parts[static_cast<std::size_t>(c)].emplace_back(i, f);
        }
      }
    });
    for (const auto& part : parts) {
      for (const auto& [i, f] : part) {
        TemporalMatch tm;
        tm.prev = i;
        out->matches.push_back(tm);
        out->curr_left.push_back(f);
      }
    }
    return OkStatus();
  }

  // Previous feature i tracked into the current left image (Doc 6.5 steps
  // 1-3); false when it is not found.
  bool TrackOne(const FrameState& prev, const FrameState& curr, const StereoCamera& cam,
                const Eigen::Isometry3d& T_curr_prev, const Matrix6d& S6, int i,
                Feature2D* out) const {
    const cv::Mat& curr0 = curr.left_pyramid[0];
    const StereoFeature& sf = prev.stereo[static_cast<std::size_t>(i)];
    if (!sf.p_cam.allFinite() || !sf.left.uv.allFinite() || !sf.covariance.allFinite()) {
      return false;
    }
    const Eigen::Vector3d p = T_curr_prev * sf.p_cam;
    if (!(p.z() > 1e-6)) return false;  // behind (or on) the current camera
    const Eigen::Vector2d uv_pred = cam.ProjectLeft(p);
    if (!uv_pred.allFinite() || uv_pred.x() < 0.0 || uv_pred.y() < 0.0 ||
        uv_pred.x() > curr0.cols - 1 || uv_pred.y() > curr0.rows - 1) {
      return false;  // predicted outside the current image
    }
    // Pixel covariance of the prediction (header, step 1).
    const Eigen::Matrix2d Suv = PredictedPixelCovariance(sf, p, T_curr_prev, S6, cam);
    Eigen::Vector2d half0;
    for (int a = 0; a < 2; ++a) {
      const double var = Suv(a, a);
      double h = std::isfinite(var) && var >= 0.0
                     ? options_.sigma_multiplier * std::sqrt(var) + options_.window_margin
                     : static_cast<double>(options_.max_search_half);
      h = std::min<double>(options_.max_search_half, std::max<double>(options_.min_search_half, h));
      half0[a] = h;
    }

    Match m;
    int final_level = 0;
    if (!TrackCoarseToFine(prev, curr, sf.left.uv, uv_pred, half0, &m, &final_level)) return false;
    Feature2D f;
    f.uv = FromLevel(m.uv, final_level);
    f.covariance = m.covariance * std::ldexp(1.0, 2 * final_level);
    f.score = m.score;
    if (options_.refine != "none") {
      Feature2D refined;
      if (Refine(prev, curr, sf.left.uv, f.uv, &refined)) f = refined;
    }
    if (!f.uv.allFinite() || !f.covariance.allFinite()) return false;
    if (f.uv.x() < 0.0 || f.uv.y() < 0.0 || f.uv.x() > curr0.cols - 1 ||
        f.uv.y() > curr0.rows - 1) {
      return false;
    }
    f.track_id = sf.track_id;
    f.age = sf.left.age;
    *out = f;
    return true;
  }

  double MinScore(int level) const {
    const std::size_t k = static_cast<std::size_t>(level);
    return k < options_.min_score.size() ? options_.min_score[k] : options_.min_score.back();
  }

  // One nav_corimg call (Doc 6.5 p.13): a template_size template of `prev_img`
  // around the integer pixel nearest `u_prev`, a window of +-half positions of
  // `curr_img` around `center` (where the feature is expected), clipped to the
  // image. The correlator locates the template's centre PIXEL; the feature's
  // sub-pixel offset from it is added back ("the img1-feature non-int offset",
  // p.13). False when the template does not fit, the window is too small after
  // clipping, or the match is ambiguous / below `min_score`.
  bool Correlate(const cv::Mat& prev_img, const cv::Mat& curr_img, const Eigen::Vector2d& u_prev,
                 const Eigen::Vector2d& center, const Eigen::Vector2i& half, double min_score,
                 bool subpixel_refine, Match* m) const {
    const int T = options_.template_size, r = T / 2;
    if (!u_prev.allFinite() || !center.allFinite()) return false;
    if (std::abs(u_prev.x()) > 1e7 || std::abs(u_prev.y()) > 1e7 || std::abs(center.x()) > 1e7 ||
        std::abs(center.y()) > 1e7) {
      return false;
    }
    const int tx = RoundToInt(u_prev.x()), ty = RoundToInt(u_prev.y());
    if (tx - r < 0 || ty - r < 0 || tx + r >= prev_img.cols || ty + r >= prev_img.rows) return false;
    const Eigen::Vector2d frac(u_prev.x() - tx, u_prev.y() - ty);
    const int cx = RoundToInt(center.x() - frac.x()), cy = RoundToInt(center.y() - frac.y());
    int x0 = cx - half.x() - r, x1 = cx + half.x() + r;  // inclusive
    int y0 = cy - half.y() - r, y1 = cy + half.y() + r;
    x0 = std::max(x0, 0);
    y0 = std::max(y0, 0);
    x1 = std::min(x1, curr_img.cols - 1);
    y1 = std::min(y1, curr_img.rows - 1);
    if (x1 - x0 + 1 < T + 2 || y1 - y0 + 1 < T + 2) return false;
    const cv::Mat templ = prev_img(cv::Rect(tx - r, ty - r, T, T));
    const cv::Mat search = curr_img(cv::Rect(x0, y0, x1 - x0 + 1, y1 - y0 + 1));
    CorrelationResult res;
    NavCorimgOptions copt;
    if (!subpixel_refine) copt.refine_iterations = 0;  // the parabola is enough to seed
    if (!NavCorimg(templ, search, &res, nullptr, copt).ok() || !res.ok) return false;
    if (!(res.score >= min_score) || !res.offset.allFinite() || !res.covariance.allFinite()) {
      return false;
    }
    m->uv = res.offset + Eigen::Vector2d(x0, y0) + frac;
    m->covariance = res.covariance;
    m->score = res.score;
    return true;
  }

  // Coarse-to-fine search (MatchOneAffineFeature, Doc 6.5 p.13). Levels whose
  // template does not fit the previous image (or whose predicted match does
  // not fit the current one) are skipped while nothing has been matched yet (the first matched level gets the level-0 window shrunk
  // by 2^k, at least 2 px); after a match, every finer level must succeed.
  bool TrackCoarseToFine(const FrameState& prev, const FrameState& curr,
                         const Eigen::Vector2d& u_prev0, const Eigen::Vector2d& u_pred0,
                         const Eigen::Vector2d& half0, Match* out, int* out_level) const {
    bool have = false;
    int have_level = 0;
    Match m;
    const int r = options_.template_size / 2;
    for (std::size_t li = 0; li < options_.levels.size(); ++li) {
      const int k = options_.levels[li];
      const cv::Mat& P = prev.left_pyramid[static_cast<std::size_t>(k)];
      const cv::Mat& C = curr.left_pyramid[static_cast<std::size_t>(k)];
      const Eigen::Vector2d up = ToLevel(u_prev0, k);
      Eigen::Vector2d center;
      Eigen::Vector2i half;
      if (!have) {
        const int tx = RoundToInt(up.x()), ty = RoundToInt(up.y());
        if (tx - r < 0 || ty - r < 0 || tx + r >= P.cols || ty + r >= P.rows) continue;
        center = ToLevel(u_pred0, k);
        // Nor is it used when the predicted match itself (template plus the
        // 3x3 peak neighbourhood) would not fit the current image at this
        // level: a feature near the border is searched at finer levels only.
        const int px = RoundToInt(center.x()), py = RoundToInt(center.y());
        if (px - r - 1 < 0 || py - r - 1 < 0 || px + r + 1 >= C.cols || py + r + 1 >= C.rows) {
          continue;
        }
        const double s = std::ldexp(1.0, -k);
        half << std::max(2, static_cast<int>(std::ceil(half0.x() * s))),
            std::max(2, static_cast<int>(std::ceil(half0.y() * s)));
      } else {
        // "change search window to 2*recovered move +/- margin" (p.13).
        center = ToLevel(FromLevel(m.uv, have_level), k);
        const int margin = options_.next_level_margin << std::max(0, have_level - k - 1);
        half << margin, margin;
      }
      Match next;
      // nav_corimg's Lucas-Kanade step only at the finest level: coarser
      // results only seed the next level's +-margin window.
      const bool finest = li + 1 == options_.levels.size();
      if (!Correlate(P, C, up, center, half, MinScore(k), finest, &next)) return false;
      m = next;
      have = true;
      have_level = k;
    }
    if (!have) return false;
    *out = m;
    *out_level = have_level;
    return true;
  }

  // computeLocalHomography, first half (Doc 6.5 p.22): track pixels of the
  // (-4,-4)..(7,7) window in reading order until two with score >
  // helper_min_score whose offsets span a triangle of at least helper_min_area
  // with the feature; A = [y1 y2][d1 d2]^-1 with y_i the helper's motion
  // relative to the feature's new position. False (A = I) when none is found.
  bool InitialAffine(const cv::Mat& P, const cv::Mat& C, const Eigen::Vector2d& u_prev0,
                     const Eigen::Vector2d& u_new0, Eigen::Matrix2d* A) const {
    std::array<Eigen::Vector2d, 2> d, y;
    int found = 0;
    const Eigen::Vector2i half(options_.helper_search_half, options_.helper_search_half);
    for (int dy = options_.helper_window_min; dy <= options_.helper_window_max && found < 2;
         ++dy) {
      for (int dx = options_.helper_window_min; dx <= options_.helper_window_max && found < 2;
           ++dx) {
        if (dx == 0 && dy == 0) continue;
        const Eigen::Vector2d off(dx, dy);
        if (found == 1) {
          const double area = std::abs(d[0].x() * off.y() - d[0].y() * off.x());
          if (area < options_.helper_min_area) continue;
        }
        Match hm;
        // Strict ">" of the slide: reject equality by nudging the threshold.
        if (!Correlate(P, C, u_prev0 + off, u_new0 + off, half,
                       std::nextafter(options_.helper_min_score, 2.0), false, &hm)) {
          continue;
        }
        d[static_cast<std::size_t>(found)] = off;
        y[static_cast<std::size_t>(found)] = hm.uv - u_new0;
        ++found;
      }
    }
    if (found < 2) return false;
    Eigen::Matrix2d D, Y;
    D << d[0], d[1];
    Y << y[0], y[1];
    const Eigen::Matrix2d a = Y * D.inverse();
    const double det = a.determinant();
    if (!a.allFinite() || !(det > 0.5 && det < 2.0)) return false;
    *A = a;
    return true;
  }

  // Evaluates residuals (and the normal equations when ne != nullptr) of the patch at
  // level k for level-k parameters theta; false if any sample leaves the image.
  // The Gauss-Newton normal equations JᵀJ, Jᵀr: the Jacobian rows are kept
  // and summed in pixel order by one kernel (tracker/normal_equations.h).
  struct NormalEquations {
    Matrix10d H = Matrix10d::Zero();
    Vector10d b = Vector10d::Zero();
    std::vector<double> rows;  // n x 10, the scratch of the last evaluation
  };

  // The residuals at th and, with `ne`, the normal equations (their Jacobian
  // rows kept in ne->rows) and the warped patch (`warped`, then required):
  // tracker/warp_residuals.h's kernels, Doc 6.5 p.22's "mrq minimize" model.
  bool Evaluate(const cv::Mat& C, const std::vector<double>& xs_x,
                const std::vector<double>& xs_y, const std::vector<double>& templ,
                const Eigen::Vector2d& uref_k, const Vector10d& th, std::vector<double>* res,
                NormalEquations* ne, std::vector<double>* warped) const {
    const std::size_t n = xs_x.size();
    res->resize(n);
    WarpTrial trial;
    trial.image = &C;
    trial.xs_x = xs_x.data();
    trial.xs_y = xs_y.data();
    trial.templ = templ.data();
    trial.n = static_cast<int>(n);
    trial.uref_x = uref_k.x();
    trial.uref_y = uref_k.y();
    trial.th = th.data();
    if (ne == nullptr) return WarpResiduals(trial, res->data());
    ne->H.setZero();
    ne->b.setZero();
    ne->rows.resize(n * kNumParams);
    warped->resize(n);
    if (!WarpJacobian(trial, res->data(), warped->data(), ne->rows.data())) return false;
    // H is symmetric, so its storage order does not matter.
    NormalEquations10(ne->rows.data(), res->data(), static_cast<int>(n), ne->H.data(),
                      ne->b.data());
    return true;
  }

  // computeLocalHomography, second half (Doc 6.5 p.22): per level, LM
  // ("mrq minimize") on the intensity residual; then the new position and its
  // covariance from the final warp, accepted only when the warped patch
  // correlates well ("if residue is low, use improved estimate", p.21).
  bool Refine(const FrameState& prev, const FrameState& curr, const Eigen::Vector2d& u_prev0,
              const Eigen::Vector2d& u_ref0, Feature2D* out) const {
    const bool homography = options_.refine == "homography";
    Warp warp;
    Eigen::Matrix2d A0;
    if (InitialAffine(prev.left_pyramid[0], curr.left_pyramid[0], u_prev0, u_ref0, &A0)) {
      warp.A = A0;
    }
    const int R = options_.refine_patch_size / 2;
    bool refined_any = false;
    Matrix10d H_final = Matrix10d::Identity();
    double sigma2_final = 0.0;
    int level_final = 0;
    double score_final = 0.0;
    std::vector<double> xs_x, xs_y;  // the patch pixels' offsets from its centre
    std::vector<double> templ, res, res_try, warped;
    NormalEquations ne;
    for (int k : options_.refine_levels) {
      const cv::Mat& P = prev.left_pyramid[static_cast<std::size_t>(k)];
      const cv::Mat& C = curr.left_pyramid[static_cast<std::size_t>(k)];
      const double s = std::ldexp(1.0, -k);
      const Eigen::Vector2d up = ToLevel(u_prev0, k);
      const Eigen::Vector2d uref = ToLevel(u_ref0, k);
      const int cx = RoundToInt(up.x()), cy = RoundToInt(up.y());
      if (cx - R < 0 || cy - R < 0 || cx + R >= P.cols || cy + R >= P.rows) continue;
      xs_x.clear();
      xs_y.clear();
      templ.clear();
      for (int r = cy - R; r <= cy + R; ++r) {
        const std::uint8_t* row = P.ptr<std::uint8_t>(r);
        for (int c = cx - R; c <= cx + R; ++c) {
          xs_x.push_back(c - up.x());
          xs_y.push_back(r - up.y());
          templ.push_back(row[c]);
        }
      }
      Vector10d th;
      th << warp.A(0, 0), warp.A(0, 1), warp.A(1, 0), warp.A(1, 1), s * warp.t.x(),
          s * warp.t.y(), warp.g.x() / s, warp.g.y() / s, warp.alpha, warp.beta;
      // A level whose warped patch leaves the current image is skipped. res,
      // ne and warped are kept at th (SampleWithGradient's value is
      // Bilinear's, bit for bit: tracker/bilinear.h).
      if (!Evaluate(C, xs_x, xs_y, templ, uref, th, &res, &ne, &warped)) continue;
      double cost = 0.0;
      for (double e : res) cost += e * e;
      double lambda = 1e-3;
      int rejections = 0;
      for (int it = 0; it < options_.max_iterations; ++it) {
        Matrix10d H = ne.H;
        Vector10d b = ne.b;
        if (!homography) {  // affine: freeze g (decoupled rows, zero step)
          for (int j : {6, 7}) {
            H.row(j).setZero();
            H.col(j).setZero();
            H(j, j) = 1.0;
            b[j] = 0.0;
          }
        }
        Matrix10d Ha = H;
        for (int j = 0; j < kNumParams; ++j) Ha(j, j) += lambda * H(j, j) + 1e-12;
        const Vector10d delta = -Ha.ldlt().solve(b);
        if (!delta.allFinite()) break;
        const Vector10d th_try = th + delta;
        double cost_try = 0.0;
        // The trial's residuals only: most trials are rejected.
        const bool ok = Evaluate(C, xs_x, xs_y, templ, uref, th_try, &res_try, nullptr, nullptr);
        if (ok) {
          for (double e : res_try) cost_try += e * e;
        }
        if (ok && cost_try < cost) {
          const bool negligible = cost - cost_try < options_.cost_tolerance * cost;
          th = th_try;
          cost = cost_try;
          rejections = 0;
          lambda = std::max(lambda * 0.1, 1e-9);
          if (!Evaluate(C, xs_x, xs_y, templ, uref, th, &res, &ne, &warped)) return false;
          if (negligible ||
              (delta.segment<2>(4).norm() < 1e-4 && delta.head<4>().cwiseAbs().maxCoeff() < 1e-5)) {
            break;
          }
        } else {
          lambda *= 10.0;
          if (lambda > 1e8) break;
          if (options_.max_rejections > 0 && ++rejections >= options_.max_rejections) break;
        }
      }
      warp.A << th[0], th[1], th[2], th[3];
      warp.t = Eigen::Vector2d(th[4], th[5]) / s;
      warp.g = Eigen::Vector2d(th[6], th[7]) * s;
      warp.alpha = th[8];
      warp.beta = th[9];
      if (!th.allFinite()) return false;
      // Final statistics at this level (ne and res are at th).
      Matrix10d H = ne.H;
      if (!homography) {
        for (int j : {6, 7}) {
          H.row(j).setZero();
          H.col(j).setZero();
          H(j, j) = 1.0;
        }
      }
      const int dof = static_cast<int>(res.size()) - (homography ? 10 : 8);
      if (dof <= 0) return false;
      const double floor2 = options_.min_noise_sigma * options_.min_noise_sigma;
      sigma2_final = std::max(cost / dof, floor2);
      H_final = H;
      level_final = k;
      // warped is at th (issue 17, session 19: it was sampled once more here).
      score_final = PseudoNormalisedScore(templ, warped);
      refined_any = true;
    }
    if (!refined_any) return false;
    if (!(score_final >= options_.refine_min_score)) return false;
    if (!(warp.t.norm() <= options_.max_refine_shift)) return false;
    Eigen::LDLT<Matrix10d> ldlt(H_final);
    if (ldlt.info() != Eigen::Success) return false;
    const Matrix10d Hinv = ldlt.solve(Matrix10d::Identity());
    Eigen::Matrix2d cov = sigma2_final * Hinv.block<2, 2>(4, 4) * std::ldexp(1.0, 2 * level_final);
    cov = 0.5 * (cov + cov.transpose());
    if (!cov.allFinite() || !(cov(0, 0) > 0.0) || !(cov.determinant() > 0.0)) return false;
    out->uv = u_ref0 + warp.t;
    out->covariance = cov;
    out->score = score_final;
    return true;
  }

  PredictedCorrelationOptions options_;
};

}  // namespace
}  // namespace internal

StatusOr<std::unique_ptr<Tracker>> MakePredictedCorrelationTracker(
    const PredictedCorrelationOptions& options) {
  VO_RETURN_IF_ERROR(options.Validate());
  return std::unique_ptr<Tracker>(std::make_unique<internal::PredictedCorrelationTracker>(options));
}

}  // namespace vo
