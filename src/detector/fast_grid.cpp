// Copyright (c) 2026 The vo authors. BSD-3-Clause.
//
// Adaptive-grid FAST (Johansson 2.4 "each sub frame has its own unique
// threshold ... adjusted so that the features are approximately equally spread
// ... and the total number of features approximately constant", 3.4.1 FAST with
// non-maximal suppression), plus BRIEF (3.5.1) when descriptor == "brief".
#include "vo/detector/fast_grid.h"
#include "core/stable_order.h"
#include "detector/blur_measure.h"
#include "detector/fast9.h"

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <array>
#include <cmath>
#include <unordered_map>

#include <opencv2/features2d.hpp>

namespace vo {
namespace internal {
namespace {

// Exact "is any retained feature closer than r" queries via a bucket grid.
class RetainedIndex {
 public:
  RetainedIndex(const std::vector<Feature2D>& retained, double r) : r_(r), cell_(std::max(r, 1.0)) {
    for (std::size_t i = 0; i < retained.size(); ++i) {
      const Eigen::Vector2d& p = retained[i].uv;
      if (!p.allFinite()) continue;
      buckets_[Key(Bx(p.x()), Bx(p.y()))].push_back(p);
    }
  }
  bool Near(const Eigen::Vector2d& p) const {
    if (r_ <= 0.0 || buckets_.empty()) return false;
    const long bx = Bx(p.x()), by = Bx(p.y());
    for (long dy = -1; dy <= 1; ++dy) {
      for (long dx = -1; dx <= 1; ++dx) {
        auto it = buckets_.find(Key(bx + dx, by + dy));
        if (it == buckets_.end()) continue;
        for (const Eigen::Vector2d& q : it->second) {
          if ((q - p).squaredNorm() < r_ * r_) return true;
        }
      }
    }
    return false;
  }
  // Number of retained features inside [x0, x1) x [y0, y1).
  int CountIn(const std::vector<Feature2D>& retained, int x0, int x1, int y0, int y1) const {
    int n = 0;
    for (const Feature2D& f : retained) {
      if (f.uv.x() >= x0 && f.uv.x() < x1 && f.uv.y() >= y0 && f.uv.y() < y1) ++n;
    }
    return n;
  }

 private:
  long Bx(double x) const { return static_cast<long>(std::floor(x / cell_)); }
  static long long Key(long x, long y) { return (static_cast<long long>(x) << 32) ^ (y & 0xffffffffLL); }
  double r_, cell_;
  std::unordered_map<long long, std::vector<Eigen::Vector2d>> buckets_;
};

// std::stable_sort of *f by score, largest first, through the order of the
// negated scores (core/stable_order.h: the same permutation, without moving
// the 72-byte features in a merge sort); the scratch vectors are the caller's.
void SortByScoreDescending(std::vector<Feature2D>* f, std::vector<double>* keys,
                           std::vector<int>* order, std::vector<Feature2D>* sorted) {
  keys->resize(f->size());
  for (std::size_t i = 0; i < f->size(); ++i) (*keys)[i] = -(*f)[i].score;
  StableOrder(*keys, order);
  sorted->clear();
  sorted->reserve(f->size());
  for (const int i : *order) sorted->push_back((*f)[static_cast<std::size_t>(i)]);
  f->swap(*sorted);
}

class FastGridDetectorImpl final : public FastGridDetector {
 public:
  FastGridDetectorImpl(const FastGridOptions& o, std::unique_ptr<BriefExtractor> brief)
      : options_(o), brief_(std::move(brief)) {
    Reset();
  }

  std::string name() const override { return "fast_grid"; }
  void WriteOptions(cv::FileStorage* fs) const override { vo::WriteOptions(options_, fs); }
  bool ProducesDescriptors() const override { return brief_ != nullptr; }
  void Reset() override {
    level_ = -1;
    pending_ = 0;
    for (SideState& s : sides_) {
      s.size = cv::Size();
      s.thresholds.assign(options_.grid_rows * options_.grid_cols, options_.initial_threshold);
      s.counts.clear();
      s.adapted = false;
    }
  }

  double threshold(ImageSide side, int row, int col) const override {
    const SideState& s = sides_[static_cast<int>(side)];
    if (row < 0 || col < 0 || row >= options_.grid_rows || col >= options_.grid_cols) return 0.0;
    return s.thresholds[row * options_.grid_cols + col];
  }
  const std::vector<int>& last_cell_counts(ImageSide side) const override {
    return sides_[static_cast<int>(side)].counts;
  }

 private:
  struct SideState {
    cv::Size size;
    std::vector<double> thresholds;
    std::vector<int> counts;
    bool adapted = false;  // a frame has been detected since Reset / the size change
    cv::Mat brief_smoothed;  // BRIEF's smoothed image, its buffer kept between frames
    Fast9 fast9;             // the image's FAST-9 maps, their buffers kept between frames
    std::vector<Fast9Cell> fast9_cells;  // the cells the maps are made for, kept likewise
    std::vector<double> sort_keys;       // SortByScoreDescending's scratch
    std::vector<int> sort_order;
    std::vector<Feature2D> sorted;
  };

  int FastType() const {
    switch (options_.fast_type) {
      case 12: return cv::FastFeatureDetector::TYPE_7_12;
      case 8: return cv::FastFeatureDetector::TYPE_5_8;
      default: return cv::FastFeatureDetector::TYPE_9_16;
    }
  }

  int RequiredPyramidLevels() const override {
    return (options_.detect_level < 0 ? options_.max_level : options_.detect_level) + 1;
  }
  int detect_level() const override { return level_; }

  // detect_level "auto" (header): the level the left image asks for, from
  // the noise-corrected blur ratios q_L (detector/blur_measure.h).
  int MeasuredLevel(const std::vector<cv::Mat>& pyramid) const {
    const int top = std::min<int>(options_.max_level, static_cast<int>(pyramid.size()) - 1);
    if (top <= 0) return 0;
    const std::vector<cv::Mat> used(pyramid.begin(), pyramid.begin() + top + 1);
    const std::vector<double> q = BlurRatios(used);
    // Hysteresis: a level is entered when q exceeds auto_blur_ratio and kept
    // while q exceeds auto_blur_ratio_down, so a sequence whose blur sits near
    // the threshold does not switch back and forth (descriptors of two levels
    // do not match each other).
    int level = 0;
    while (level < top) {
      const double enter = level < level_ ? options_.auto_blur_ratio_down : options_.auto_blur_ratio;
      if (!(q[static_cast<std::size_t>(level)] > enter)) break;
      ++level;
    }
    return level;
  }

  void ChooseLevel(const std::vector<cv::Mat>& pyramid) {
    if (options_.detect_level >= 0) {
      level_ = options_.detect_level;
      return;
    }
    const int m = MeasuredLevel(pyramid);
    if (level_ < 0) {
      level_ = m;  // first frame
    } else if (m == level_) {
      pending_ = 0;
    } else if (++pending_ >= 3) {  // sticky: a change needs 3 frames that agree
      level_ = m;
      pending_ = 0;
    }
  }

  Status DoDetect(const std::vector<cv::Mat>& pyramid, ImageSide side,
                  const std::vector<Feature2D>& retained_level0, FeatureSet* out) override {
    if (side == ImageSide::kLeft || level_ < 0) ChooseLevel(pyramid);
    return DetectAtChosenLevel(pyramid, side, retained_level0, out);
  }

  // The level is chosen on the left image (as Detect(left) then Detect(right)
  // does); then the two sides touch disjoint state (their SideState and
  // smoothing buffer) and run as two tasks.
  Status DoDetectStereo(const std::vector<cv::Mat>& left, const std::vector<cv::Mat>& right,
                        const std::vector<Feature2D>& retained, FeatureSet* left_out,
                        FeatureSet* right_out) override {
    ChooseLevel(left);
    Status status[2];
    task_runner().Run(2, [&](int k) {
      status[k] = k == 0 ? DetectAtChosenLevel(left, ImageSide::kLeft, retained, left_out)
                         : DetectAtChosenLevel(right, ImageSide::kRight, {}, right_out);
    });
    VO_RETURN_IF_ERROR(status[0]);
    return status[1];
  }

  static constexpr int kMaxSettlePasses = 64;

  // cv::FAST in the sub-frame [x0, x1) x [y0, y1) of `image` at threshold
  // `thr`; keeps the detections whose centre lies inside it (the margin only
  // lets FAST and its NMS see across cell edges). With `fast9` (the image's
  // FAST-9 maps, detector/fast9.h) the same corners are read from the maps.
  Status DetectInCell(const cv::Mat& image, const Fast9* fast9, int x0, int x1, int y0, int y1,
                      int thr, std::vector<cv::KeyPoint>* kps, std::vector<Feature2D>* out) const {
    out->clear();
    if (fast9 != nullptr) {
      fast9->Collect(cv::Rect(x0, y0, x1 - x0, y1 - y0), thr, options_.nonmax_suppression, out);
      return OkStatus();
    }
    constexpr int kMargin = 4;  // FAST skips 3 px at ROI edges; +1 for the 3x3 NMS
    const cv::Rect roi =
        cv::Rect(x0 - kMargin, y0 - kMargin, x1 - x0 + 2 * kMargin, y1 - y0 + 2 * kMargin) &
        cv::Rect(0, 0, image.cols, image.rows);
    kps->clear();
    try {
      cv::FAST(image(roi), *kps, thr, options_.nonmax_suppression,
               static_cast<cv::FastFeatureDetector::DetectorType>(FastType()));
    } catch (const cv::Exception& e) {
      return InternalError(std::string("fast_grid: cv::FAST failed: ") + e.what());
    }
    for (const cv::KeyPoint& kp : *kps) {
      const double u = kp.pt.x + roi.x, v = kp.pt.y + roi.y;
      if (u < x0 || u >= x1 || v < y0 || v >= y1) continue;
      Feature2D f;
      f.uv = Eigen::Vector2d(u, v);
      f.score = kp.response;
      out->push_back(f);
    }
    return OkStatus();
  }

  // Cell (r, c)'s pixel rectangle in the valid centres [x_lo, x_hi) x [y_lo, y_hi).
  cv::Rect CellRect(int x_lo, int x_hi, int y_lo, int y_hi, int r, int c) const {
    const int y0 = y_lo + (y_hi - y_lo) * r / options_.grid_rows;
    const int y1 = y_lo + (y_hi - y_lo) * (r + 1) / options_.grid_rows;
    const int x0 = x_lo + (x_hi - x_lo) * c / options_.grid_cols;
    const int x1 = x_lo + (x_hi - x_lo) * (c + 1) / options_.grid_cols;
    return cv::Rect(x0, y0, x1 - x0, y1 - y0);
  }

  // *cells = the cells and the lowest threshold each is read at this frame:
  // its own, or min_threshold where the first frame settles (its passes go
  // down to it).
  void Fast9Cells(int x_lo, int x_hi, int y_lo, int y_hi, const std::vector<double>& thresholds,
                  bool settle, std::vector<Fast9Cell>* cells) const {
    cells->clear();
    for (int r = 0; r < options_.grid_rows; ++r) {
      for (int c = 0; c < options_.grid_cols; ++c) {
        const double t = thresholds[static_cast<std::size_t>(r * options_.grid_cols + c)];
        cells->push_back({CellRect(x_lo, x_hi, y_lo, y_hi, r, c),
                          settle ? options_.min_threshold : static_cast<int>(std::lround(t))});
      }
    }
  }

  // Threshold adaptation toward the target (Johansson 2.4) from a cell's raw
  // FAST count n, independent of retention, so it tracks the image contrast.
  // Returns -1 / +1 when the threshold went down / up, 0 when it stayed.
  int AdaptThreshold(int n, int target_per_cell, double* t) const {
    const double target = target_per_cell;
    const double before = *t;
    if (n > target * (1.0 + options_.adapt_tolerance)) {
      *t *= options_.adapt_factor;
    } else if (n < target * (1.0 - options_.adapt_tolerance)) {
      *t /= options_.adapt_factor;
    }
    *t = std::min<double>(options_.max_threshold, std::max<double>(options_.min_threshold, *t));
    return *t < before ? -1 : (*t > before ? 1 : 0);
  }

  // Reads level_ and writes only `side`'s state.
  Status DetectAtChosenLevel(const std::vector<cv::Mat>& pyramid, ImageSide side,
                             const std::vector<Feature2D>& retained_level0, FeatureSet* out) {
    const int L = std::min<int>(level_, static_cast<int>(pyramid.size()) - 1);
    const cv::Mat& image = pyramid[static_cast<std::size_t>(L)];
    const double scale = std::ldexp(1.0, -L);
    std::vector<Feature2D> retained = retained_level0;
    if (L > 0) {
      for (Feature2D& f : retained) f.uv = Level0ToLevel(f.uv, L);
    }
    SideState& st = sides_[static_cast<int>(side) & 1];
    if (st.size != image.size()) {  // new sequence geometry: restart adaptation
      st.size = image.size();
      st.thresholds.assign(options_.grid_rows * options_.grid_cols, options_.initial_threshold);
      st.adapted = false;
    }
    const bool settle = options_.settle_first_frame && !st.adapted;
    st.adapted = true;
    const int B = std::max(options_.border, brief_ ? brief_->border() : 0);
    const int x_lo = B, x_hi = image.cols - B;  // valid centres: [lo, hi)
    const int y_lo = B, y_hi = image.rows - B;
    st.counts.assign(options_.grid_rows * options_.grid_cols, 0);
    if (x_hi - x_lo < options_.grid_cols || y_hi - y_lo < options_.grid_rows) {
      return OkStatus();  // image too small for the border: nothing to detect
    }
    const RetainedIndex index(retained, options_.min_distance * scale);
    const int target = L > 0 && options_.coarse_target_per_cell > 0
                           ? options_.coarse_target_per_cell
                           : options_.target_per_cell;
    // The 9/16 test from one pair of maps for every cell and pass (the same
    // corners as cv::FAST's, detector/fast9.h); other circles: cv::FAST.
    const Fast9* fast9 = nullptr;
    if (options_.fast_type == 16 && Fast9::Available() && image.type() == CV_8UC1) {
      Fast9Cells(x_lo, x_hi, y_lo, y_hi, st.thresholds, settle, &st.fast9_cells);
      st.fast9.Compute(image, st.fast9_cells);
      fast9 = &st.fast9;
    }
    std::vector<Feature2D> all;
    std::vector<cv::KeyPoint> kps;
    for (int r = 0; r < options_.grid_rows; ++r) {
      for (int c = 0; c < options_.grid_cols; ++c) {
        const cv::Rect rect = CellRect(x_lo, x_hi, y_lo, y_hi, r, c);
        const int x0 = rect.x, x1 = rect.x + rect.width, y0 = rect.y, y1 = rect.y + rect.height;
        const int cell = r * options_.grid_cols + c;
        std::vector<Feature2D> cell_feats;
        double& t = st.thresholds[cell];
        // settle_first_frame (header): a starved cell detects again after each
        // lowering of its threshold until its count reaches the band or the
        // threshold its clamp (a few passes: the clamps bound them).
        for (int pass = 0;; ++pass) {
          VO_RETURN_IF_ERROR(DetectInCell(image, fast9, x0, x1, y0, y1,
                                          static_cast<int>(std::lround(t)), &kps, &cell_feats));
          const int step = AdaptThreshold(static_cast<int>(cell_feats.size()), target, &t);
          if (!settle || step >= 0 || pass + 1 >= kMaxSettlePasses) break;
        }
        st.counts[cell] = static_cast<int>(cell_feats.size());

        SortByScoreDescending(&cell_feats, &st.sort_keys, &st.sort_order, &st.sorted);
        // Retained features use up the cell's quota (Doc 6.5 p.9: detect only
        // where tracks are missing).
        const int quota =
            options_.max_per_cell -
            (retained.empty() ? 0 : index.CountIn(retained, x0, x1, y0, y1));
        int taken = 0;
        for (const Feature2D& f : cell_feats) {
          if (taken >= quota) break;
          if (index.Near(f.uv)) continue;
          all.push_back(f);
          ++taken;
        }
      }
    }
    SortByScoreDescending(&all, &st.sort_keys, &st.sort_order, &st.sorted);
    if (static_cast<int>(all.size()) > options_.max_features) all.resize(options_.max_features);
    out->features = std::move(all);
    if (brief_) {
      VO_RETURN_IF_ERROR(
          brief_->Compute(image, &out->features, &out->descriptors, &st.brief_smoothed));
    }
    out->level = L;
    if (L > 0) {
      const double up = std::ldexp(1.0, L);
      for (Feature2D& f : out->features) {
        f.uv = LevelToLevel0(f.uv, L);
        f.covariance *= up * up;
      }
    }
    return OkStatus();
  }

  FastGridOptions options_;
  std::unique_ptr<BriefExtractor> brief_;
  int level_ = -1;   // detection level in use (-1: not chosen yet)
  int pending_ = 0;  // frames in a row whose measure asked for another level
  std::array<SideState, 2> sides_;
};

}  // namespace
}  // namespace internal

StatusOr<std::unique_ptr<FastGridDetector>> MakeFastGridDetector(const FastGridOptions& options) {
  VO_RETURN_IF_ERROR(options.Validate());
  std::unique_ptr<BriefExtractor> brief;
  if (options.descriptor == "brief") {
    BriefOptions b;
    b.patch_size = options.brief_patch_size;
    b.smoothing_sigma = options.brief_sigma;
    b.seed = options.brief_seed;
    StatusOr<BriefExtractor> e = BriefExtractor::Create(b);
    if (!e.ok()) return e.status();
    brief = std::make_unique<BriefExtractor>(std::move(e).value());
  }
  return std::unique_ptr<FastGridDetector>(
      std::make_unique<internal::FastGridDetectorImpl>(options, std::move(brief)));
}

}  // namespace vo
