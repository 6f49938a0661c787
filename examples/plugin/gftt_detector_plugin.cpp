// Copyright (c) 2026 The vo authors. BSD-3-Clause.
//
// An example vo plugin: adds the detector "gftt", OpenCV's Shi-Tomasi corners
// (cv::goodFeaturesToTrack), honouring retained features. Build it as a shared
// library linked against vo::vo and list it under `plugins:` in a config.
#include <memory>

#include <opencv2/imgproc.hpp>

#include "vo/config.h"
#include "vo/detector.h"
#include "vo/plugin.h"
#include "vo/registry.h"

namespace {

struct GfttOptions {
  int max_features = 300;       ///< >= 1
  double quality_level = 0.01;  ///< (0, 1)
  double min_distance = 10.0;   ///< px, >= 0
  int border = 10;              ///< px, >= 0
  template <class V>
  void ForEachField(V& v) {
    v("max_features", max_features);
    v("quality_level", quality_level);
    v("min_distance", min_distance);
    v("border", border);
  }
  vo::Status Validate() const {
    VO_VALIDATE(max_features >= 1, "max_features", max_features);
    VO_VALIDATE(quality_level > 0 && quality_level < 1, "quality_level", quality_level);
    VO_VALIDATE(min_distance >= 0, "min_distance", min_distance);
    VO_VALIDATE(border >= 0, "border", border);
    return vo::OkStatus();
  }
};

class GfttDetector final : public vo::Detector {
 public:
  explicit GfttDetector(const GfttOptions& o) : options_(o) {}
  std::string name() const override { return "gftt"; }
  void WriteOptions(cv::FileStorage* fs) const override { vo::WriteOptions(options_, fs); }

 private:
  vo::Status DoDetect(const std::vector<cv::Mat>& pyramid, vo::ImageSide,
                      const std::vector<vo::Feature2D>& retained, vo::FeatureSet* out) override {
    const cv::Mat& image = pyramid[0];
    const int wanted = options_.max_features - static_cast<int>(retained.size());
    if (wanted <= 0 || image.cols <= 2 * options_.border || image.rows <= 2 * options_.border) {
      return vo::OkStatus();
    }
    cv::Mat mask(image.size(), CV_8UC1, cv::Scalar(0));
    mask(cv::Rect(options_.border, options_.border, image.cols - 2 * options_.border,
                  image.rows - 2 * options_.border))
        .setTo(255);
    for (const vo::Feature2D& f : retained) {
      cv::circle(mask, cv::Point(static_cast<int>(f.uv.x()), static_cast<int>(f.uv.y())),
                 static_cast<int>(options_.min_distance), cv::Scalar(0), -1);
    }
    std::vector<cv::Point2f> corners;
    cv::goodFeaturesToTrack(image, corners, wanted, options_.quality_level,
                            options_.min_distance, mask);
    for (const cv::Point2f& c : corners) {
      vo::Feature2D f;
      f.uv = Eigen::Vector2d(c.x, c.y);
      out->features.push_back(f);
    }
    return vo::OkStatus();
  }
  GfttOptions options_;
};

int RegisterStages(const char** error) {
  vo::Status s = vo::Registry<vo::Detector>::Register(
      "gftt", vo::OptionsFactory<vo::Detector, GfttOptions>(
                  [](const GfttOptions& o) -> vo::StatusOr<std::unique_ptr<vo::Detector>> {
                    return std::unique_ptr<vo::Detector>(std::make_unique<GfttDetector>(o));
                  }));
  if (!s.ok()) {
    *error = "could not register detector 'gftt' (already registered?)";
    return 1;
  }
  return 0;
}

}  // namespace

extern "C" VO_PLUGIN_EXPORT const VoPluginInfo* vo_plugin_info(void) {
  static const VoPluginInfo info = {VO_STAGE_API_VERSION, "gftt_detector", &RegisterStages};
  return &info;
}
