// Copyright (c) 2026 The vo authors. BSD-3-Clause.
//
// The public, non-virtual entry points of the stage interfaces: they check
// preconditions and then call the implementation.
#include <algorithm>
#include <string>

#include "vo/detector.h"
#include "vo/motion_solver.h"
#include "vo/outlier_rejector.h"
#include "vo/refiner.h"
#include "vo/stereo_matcher.h"
#include "vo/tracker.h"

namespace vo {
namespace {

Status CheckPyramid(const std::vector<cv::Mat>& pyramid, const char* what) {
  if (pyramid.empty() || pyramid[0].empty()) {
    return InvalidArgumentError(std::string(what) + ": empty image");
  }
  for (std::size_t k = 0; k < pyramid.size(); ++k) {
    if (pyramid[k].type() != CV_8UC1) {
      return InvalidArgumentError(std::string(what) + ": pyramid level " +
                                  std::to_string(k) +
                                  " is not an 8-bit single-channel image (CV_8UC1)");
    }
  }
  return OkStatus();
}

Status CheckFrame(const FrameState* frame, const char* what) {
  if (frame == nullptr) return InvalidArgumentError(std::string(what) + " is null");
  VO_RETURN_IF_ERROR(CheckPyramid(frame->left_pyramid, what));
  VO_RETURN_IF_ERROR(CheckPyramid(frame->right_pyramid, what));
  if (frame->left().size() != frame->right().size()) {
    return InvalidArgumentError(std::string(what) + ": left and right sizes differ");
  }
  return OkStatus();
}

}  // namespace

Status Detector::Detect(const std::vector<cv::Mat>& pyramid, ImageSide side,
                        const std::vector<Feature2D>& retained, FeatureSet* out) {
  if (out == nullptr) return InvalidArgumentError("Detector::Detect: out is null");
  out->clear();
  VO_RETURN_IF_ERROR(CheckPyramid(pyramid, "Detector::Detect"));
  return DoDetect(pyramid, side, retained, out);
}

Status Detector::DetectStereo(const std::vector<cv::Mat>& left,
                              const std::vector<cv::Mat>& right,
                              const std::vector<Feature2D>& retained, FeatureSet* left_out,
                              FeatureSet* right_out) {
  if (left_out == nullptr || right_out == nullptr) {
    return InvalidArgumentError("Detector::DetectStereo: an output is null");
  }
  left_out->clear();
  right_out->clear();
  VO_RETURN_IF_ERROR(CheckPyramid(left, "Detector::DetectStereo left"));
  VO_RETURN_IF_ERROR(CheckPyramid(right, "Detector::DetectStereo right"));
  return DoDetectStereo(left, right, retained, left_out, right_out);
}

Status Detector::DoDetectStereo(const std::vector<cv::Mat>& left,
                                const std::vector<cv::Mat>& right,
                                const std::vector<Feature2D>& retained, FeatureSet* left_out,
                                FeatureSet* right_out) {
  VO_RETURN_IF_ERROR(DoDetect(left, ImageSide::kLeft, retained, left_out));
  return DoDetect(right, ImageSide::kRight, {}, right_out);
}

Status StereoMatcher::Match(const FrameState& frame, const StereoCamera& camera,
                            const FeatureSet& left, std::vector<StereoFeature>* out) {
  if (out == nullptr) return InvalidArgumentError("StereoMatcher::Match: out is null");
  out->clear();
  VO_RETURN_IF_ERROR(CheckFrame(&frame, "StereoMatcher::Match frame"));
  VO_RETURN_IF_ERROR(camera.Validate());
  if (!left.descriptors.empty() &&
      left.descriptors.rows != static_cast<int>(left.features.size())) {
    return InvalidArgumentError(
        "StereoMatcher::Match: descriptors rows != number of left features");
  }
  if (NeedsDescriptors() && left.descriptors.empty() && !left.features.empty()) {
    return FailedPreconditionError("StereoMatcher '" + name() +
                                   "' needs descriptors on the left features");
  }
  return DoMatch(frame, camera, left, out);
}

Status Tracker::Track(const TrackingInput& input, TrackingOutput* out) {
  if (out == nullptr) return InvalidArgumentError("Tracker::Track: out is null");
  out->clear();
  VO_RETURN_IF_ERROR(CheckFrame(input.prev, "Tracker::Track prev"));
  VO_RETURN_IF_ERROR(CheckFrame(input.curr, "Tracker::Track curr"));
  if (input.camera == nullptr) return InvalidArgumentError("Tracker::Track: camera is null");
  VO_RETURN_IF_ERROR(DoTrack(input, out));
  if (mode() == TrackerMode::kTrackIntoLeft && out->curr_left.size() != out->matches.size()) {
    return InternalError("Tracker '" + name() + "': curr_left and matches differ in size");
  }
  for (const TemporalMatch& m : out->matches) {
    if (m.prev < 0 || m.prev >= static_cast<int>(input.prev->stereo.size())) {
      return InternalError("Tracker '" + name() + "': match refers to a missing feature");
    }
  }
  VO_RETURN_IF_ERROR(CheckOffsets(out->curr_offset, "curr_offset", out->matches.size()));
  if (!out->curr_right_offset.empty() && out->curr_offset.empty()) {
    return InternalError("Tracker '" + name() + "': curr_right_offset without curr_offset");
  }
  return CheckOffsets(out->curr_right_offset, "curr_right_offset", out->matches.size());
}

Status Tracker::CheckOffsets(const std::vector<Eigen::Vector2d>& offsets, const char* field,
                             std::size_t num_matches) const {
  if (offsets.empty()) return OkStatus();
  if (mode() != TrackerMode::kMatchStereoFeatures || offsets.size() != num_matches) {
    return InternalError("Tracker '" + name() + "': " + field +
                         " needs kMatchStereoFeatures and one entry per match");
  }
  for (const Eigen::Vector2d& o : offsets) {
    if (!o.allFinite() || o.cwiseAbs().maxCoeff() > 16.0) {
      return InternalError("Tracker '" + name() + "': " + field +
                           " entry not finite or beyond 16 px");
    }
  }
  return OkStatus();
}

Status OutlierRejector::Reject(const RejectionInput& input,
                               std::vector<std::uint8_t>* inlier) {
  if (inlier == nullptr || input.prev == nullptr || input.curr == nullptr ||
      input.camera == nullptr) {
    return InvalidArgumentError("OutlierRejector::Reject: null input");
  }
  if (input.prev->size() != input.curr->size() || inlier->size() != input.prev->size()) {
    return InvalidArgumentError("OutlierRejector::Reject: prev, curr and inlier sizes differ");
  }
  if (phase() == RejectorPhase::kAfterFit && input.motion == nullptr) {
    return InvalidArgumentError("OutlierRejector '" + name() +
                                "' runs after the fit and needs the motion");
  }
  return DoReject(input, inlier);
}

Status MotionSolver::Solve(const MotionProblem& problem, MotionEstimate* out) {
  if (out == nullptr || problem.prev == nullptr || problem.curr == nullptr ||
      problem.inlier == nullptr || problem.camera == nullptr) {
    return InvalidArgumentError("MotionSolver::Solve: null input");
  }
  if (problem.prev->size() != problem.curr->size() ||
      problem.inlier->size() != problem.prev->size()) {
    return InvalidArgumentError("MotionSolver::Solve: prev, curr and inlier sizes differ");
  }
  *out = MotionEstimate();
  return DoSolve(problem, out);
}

Status Refiner::Refine(const RefinerInput& input, RefinerOutput* out) {
  if (out == nullptr || input.frames == nullptr || input.camera == nullptr) {
    return InvalidArgumentError("Refiner::Refine: null input");
  }
  *out = RefinerOutput();
  VO_RETURN_IF_ERROR(input.camera->Validate());
  if (input.frames->empty()) return InvalidArgumentError("Refiner::Refine: no frames in the window");
  std::vector<std::int64_t> ids;
  for (std::size_t k = 0; k < input.frames->size(); ++k) {
    const WindowFrame& f = (*input.frames)[k];
    const std::string where = "Refiner::Refine: window frame " + std::to_string(k);
    if (!f.T_world_cam.matrix().allFinite()) return InvalidArgumentError(where + ": pose not finite");
    ids.clear();
    for (const LandmarkObservation& o : f.observations) {
      if (o.landmark_id < 0) return InvalidArgumentError(where + ": observation without a landmark id");
      ids.push_back(o.landmark_id);
    }
    std::sort(ids.begin(), ids.end());
    if (std::adjacent_find(ids.begin(), ids.end()) != ids.end()) {
      return InvalidArgumentError(where + ": two observations of one landmark");
    }
  }
  // The output starts as "nothing refined": the input poses.
  for (const WindowFrame& f : *input.frames) out->T_world_cam.push_back(f.T_world_cam);
  VO_RETURN_IF_ERROR(DoRefine(input, out));
  if (out->T_world_cam.size() != input.frames->size()) {
    return InternalError("Refiner '" + name() + "': " + std::to_string(out->T_world_cam.size()) +
                         " poses for a window of " + std::to_string(input.frames->size()));
  }
  return OkStatus();
}

}  // namespace vo
