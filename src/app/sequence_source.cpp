// Copyright (c) 2026 The vo authors. BSD-3-Clause.
//
// OpenSequence: KITTI, EuRoC or a synthetic scenario behind one
// SequenceSource, with the frame range applied.
#include <algorithm>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "vo/app/run.h"
#include "vo/io/euroc.h"
#include "vo/io/kitti.h"
#include "vo/sim/world.h"

namespace vo {
namespace {

// The selected indices first, first + step, … up to last (-1: n - 1).
std::vector<int> SelectFrames(const RunOptions& o, int n) {
  const int last = o.last < 0 ? n - 1 : std::min(o.last, n - 1);
  std::vector<int> idx;
  for (int i = o.first; i <= last; i += o.step) idx.push_back(i);
  return idx;
}

StatusOr<SequenceSource> OpenKitti(const RunOptions& o) {
  KittiOptions ko;
  ko.first = o.first;
  ko.last = o.last;
  ko.step = o.step;
  VO_RETURN_IF_ERROR(ko.Validate());
  VO_ASSIGN_OR_RETURN(KittiSequence seq,
                      o.cahv_left.empty()
                          ? KittiSequence::Open(o.kitti, ko)
                          : KittiSequence::OpenWithCahvModels(o.kitti, ko, o.cahv_left,
                                                              o.cahv_right));
  auto shared = std::make_shared<KittiSequence>(std::move(seq));
  SequenceSource src;
  src.size = shared->size();
  src.camera = shared->camera();
  src.ground_truth = shared->ground_truth();
  src.timestamps = shared->timestamps();
  src.read = [shared](int i) { return shared->Read(i); };
  for (int i = 0; i < src.size; ++i) src.frame_numbers.push_back(shared->frame_number(i));
  return src;
}

StatusOr<SequenceSource> OpenEuroc(const RunOptions& o) {
  SequenceSource src;
  VO_ASSIGN_OR_RETURN(EurocSequence seq, EurocSequence::Open(o.euroc));
  if (o.imu_prior && o.gyro_bias_seconds > 0 && seq.size() > 0) {
    // The platform is assumed still for the first S seconds: their mean gyro
    // rate is the bias (EuRoC sequences start on the ground).
    const std::int64_t t0 = seq.timestamp_ns(0);
    const std::int64_t t1 = t0 + static_cast<std::int64_t>(o.gyro_bias_seconds * 1e9);
    VO_ASSIGN_OR_RETURN(Eigen::Vector3d bias, seq.MeanGyro(t0, t1));
    EurocOptions eo;
    eo.gyro_bias = {bias.x(), bias.y(), bias.z()};
    VO_ASSIGN_OR_RETURN(seq, EurocSequence::Open(o.euroc, eo));
    src.warnings.push_back("gyro bias from the first " + std::to_string(o.gyro_bias_seconds) +
                           " s: " + std::to_string(bias.x()) + " " + std::to_string(bias.y()) +
                           " " + std::to_string(bias.z()) + " rad/s");
  }
  auto shared = std::make_shared<EurocSequence>(std::move(seq));
  const bool use_imu = o.imu_prior;
  const std::vector<int> idx = SelectFrames(o, shared->size());
  src.size = static_cast<int>(idx.size());
  src.camera = shared->camera();
  for (const std::string& w : shared->warnings()) src.warnings.push_back(w);
  if (src.size <= 0) return InvalidArgumentError("--first/--last select no EuRoC frame");
  if (shared->has_ground_truth() &&
      static_cast<int>(shared->ground_truth().size()) == shared->size()) {
    const Eigen::Isometry3d T0_inv =
        shared->ground_truth()[static_cast<std::size_t>(idx.front())].inverse();
    for (int i : idx) src.ground_truth.push_back(T0_inv * shared->ground_truth()[static_cast<std::size_t>(i)]);
  }
  for (int i : idx) {
    src.timestamps.push_back(
        1e-9 * static_cast<double>(shared->timestamp_ns(i) - shared->timestamp_ns(idx.front())));
  }
  src.frame_numbers = idx;
  src.read = [shared, idx, use_imu](int i) -> StatusOr<StereoFrame> {
    VO_ASSIGN_OR_RETURN(StereoFrame f, shared->Read(idx[static_cast<std::size_t>(i)]));
    f.index = i;
    f.prior = MotionPrior();
    if (use_imu && i > 0) {
      // Gyro rotation prior between the two selected frames, when the IMU is there.
      auto prior = shared->GyroPrior(shared->timestamp_ns(idx[static_cast<std::size_t>(i - 1)]),
                                     shared->timestamp_ns(idx[static_cast<std::size_t>(i)]));
      if (prior.ok()) f.prior = *prior;
    }
    return f;
  };
  return src;
}

// `scenario` receives the scenario (its platform prior serves --prior scenario).
StatusOr<SequenceSource> OpenSimulated(const RunOptions& o,
                                       std::shared_ptr<const sim::Scenario>* scenario) {
  const std::string name = o.simulate.empty() ? "drive" : o.simulate;
  VO_ASSIGN_OR_RETURN(sim::Scenario sc,
                      sim::MakeScenario(name, o.frames, static_cast<std::uint64_t>(o.seed)));
  auto shared = std::make_shared<const sim::Scenario>(std::move(sc));
  *scenario = shared;
  const std::vector<int> idx = SelectFrames(o, static_cast<int>(shared->T_world_cam.size()));
  if (idx.empty()) return InvalidArgumentError("--first/--last select no synthetic frame");
  SequenceSource src;
  src.size = static_cast<int>(idx.size());
  src.camera = shared->camera;
  const Eigen::Isometry3d T0_inv = shared->T_world_cam[static_cast<std::size_t>(idx.front())].inverse();
  for (int i : idx) {
    src.ground_truth.push_back(T0_inv * shared->T_world_cam[static_cast<std::size_t>(i)]);
    src.timestamps.push_back(shared->frame_interval_s * (i - idx.front()));
  }
  src.frame_numbers = idx;
  const std::uint64_t seed = static_cast<std::uint64_t>(o.seed);
  sim::RenderOptions ro;
  ro.noise_sigma = o.noise;
  ro.blur_sigma = o.blur;
  ro.gain_jitter = o.gain_jitter;
  ro.supersample = o.supersample;
  src.read = [shared, idx, seed, ro](int i) -> StatusOr<StereoFrame> {
    StereoFrame f;
    const int k = idx[static_cast<std::size_t>(i)];
    VO_RETURN_IF_ERROR(sim::RenderStereo(*shared->world, shared->camera,
                                         shared->T_world_cam[static_cast<std::size_t>(k)], ro,
                                         seed * 1000003ull + static_cast<std::uint64_t>(k), &f));
    f.index = i;
    f.timestamp = shared->frame_interval_s * k;
    return f;
  };
  return src;
}

// The scenario's own platform prior (RunOptions::prior "scenario"); `sc` is
// null when the source is not simulated.
StatusOr<PlatformPrior> ScenarioPrior(const RunOptions& o, const sim::Scenario* sc) {
  if (sc == nullptr || sc->platform_prior.empty()) {
    return InvalidArgumentError("--prior scenario: scenario '" + o.simulate +
                                "' has no platform prior (rover_slip has one)");
  }
  Eigen::Isometry3d X = sc->T_platform_cam;
  if (!o.prior_frame.empty()) {
    VO_ASSIGN_OR_RETURN(X, ReadPoseLine(o.prior_frame));
  }
  return PlatformPrior::Create(sc->platform_prior, X, o.prior_sigma);
}

// Gives every frame after the first the prior's motion from the previous
// frame, and fills prior_T_world_cam. The prior must cover every frame.
Status AttachPrior(std::shared_ptr<const PlatformPrior> prior, const std::string& name,
                   SequenceSource* src) {
  const std::vector<int> numbers = src->frame_numbers;
  for (int n : numbers) {
    if (n >= prior->size()) {
      return InvalidArgumentError(name + ": the prior has " + std::to_string(prior->size()) +
                                  " poses, frame " + std::to_string(n) + " needs one");
    }
  }
  src->prior_T_world_cam.clear();
  for (int n : numbers) src->prior_T_world_cam.push_back(prior->CameraPose(numbers.front(), n));
  auto read = src->read;
  src->read = [read, prior, numbers](int i) -> StatusOr<StereoFrame> {
    VO_ASSIGN_OR_RETURN(StereoFrame f, read(i));
    if (i > 0 && i < static_cast<int>(numbers.size())) {
      VO_ASSIGN_OR_RETURN(f.prior, prior->CameraMotion(numbers[static_cast<std::size_t>(i - 1)],
                                                       numbers[static_cast<std::size_t>(i)]));
    }
    return f;
  };
  return OkStatus();
}

// Real images with the renderer's nuisances (--noise, --blur, --gain-jitter
// on KITTI or EuRoC): every frame goes through sim::DegradeStereo, seeded by
// the run's seed and the frame's number in the data set, so a rerun is the same.
void AttachNuisance(const RunOptions& o, SequenceSource* src) {
  sim::RenderOptions ro;
  ro.noise_sigma = o.noise;
  ro.blur_sigma = o.blur;
  ro.gain_jitter = o.gain_jitter;
  const std::uint64_t seed = static_cast<std::uint64_t>(o.seed);
  const std::vector<int> numbers = src->frame_numbers;
  auto read = src->read;
  src->read = [read, ro, seed, numbers](int i) -> StatusOr<StereoFrame> {
    VO_ASSIGN_OR_RETURN(StereoFrame f, read(i));
    const int n = i >= 0 && i < static_cast<int>(numbers.size()) ? numbers[static_cast<std::size_t>(i)] : i;
    VO_RETURN_IF_ERROR(sim::DegradeStereo(ro, seed * 1000003ull + static_cast<std::uint64_t>(n), &f)
                           .WithContext("frame " + std::to_string(n)));
    return f;
  };
  src->warnings.push_back("real images degraded as asked: noise " + std::to_string(o.noise) +
                          " DN, blur " + std::to_string(o.blur) + " px, gain jitter " +
                          std::to_string(o.gain_jitter));
}

StatusOr<SequenceSource> OpenBase(const RunOptions& options,
                                  std::shared_ptr<const sim::Scenario>* scenario) {
  if (!options.kitti.empty()) return OpenKitti(options);
  if (!options.euroc.empty()) return OpenEuroc(options);
  return OpenSimulated(options, scenario);
}

}  // namespace

Status RunOptions::Validate() const {
  const int sources = !kitti.empty() + !euroc.empty() + !simulate.empty();
  if (sources > 1) {
    return InvalidArgumentError("RunOptions: give only one of kitti, euroc, simulate");
  }
  if (cahv_left.empty() != cahv_right.empty()) {
    return InvalidArgumentError("RunOptions: cahv_left and cahv_right go together (" +
                                std::string(cahv_left.empty() ? "cahv_left" : "cahv_right") +
                                " is empty)");
  }
  if (!cahv_left.empty() && kitti.empty()) {
    return InvalidArgumentError("RunOptions: cahv_left/cahv_right need kitti (a KITTI-layout folder)");
  }
  VO_VALIDATE(!config.empty(), "RunOptions::config", config);
  VO_VALIDATE(first >= 0, "RunOptions::first", first);
  VO_VALIDATE(last == -1 || last >= first, "RunOptions::last", last);
  VO_VALIDATE(step >= 1, "RunOptions::step", step);
  VO_VALIDATE(frames == -1 || frames >= 2, "RunOptions::frames", frames);
  VO_VALIDATE(seed >= 0, "RunOptions::seed", seed);
  VO_VALIDATE(noise >= 0 && noise <= 100, "RunOptions::noise", noise);
  VO_VALIDATE(blur >= 0 && blur <= 50, "RunOptions::blur", blur);
  VO_VALIDATE(gain_jitter >= 0 && gain_jitter < 1, "RunOptions::gain_jitter", gain_jitter);
  VO_VALIDATE(gyro_bias_seconds >= 0 && gyro_bias_seconds < 3600, "RunOptions::gyro_bias_seconds",
              gyro_bias_seconds);
  for (double l : lengths) VO_VALIDATE(l > 0, "RunOptions::lengths", l);
  VO_VALIDATE(threads >= 0 && threads <= 64, "RunOptions::threads", threads);
  VO_VALIDATE(supersample == 1 || supersample == 2, "RunOptions::supersample", supersample);
  if (supersample != 1 && simulate.empty()) {
    return InvalidArgumentError("RunOptions: supersample needs simulate (it is a rendering option)");
  }
  if (!prior.empty() && imu_prior) {
    return InvalidArgumentError("RunOptions: give only one of prior and imu_prior");
  }
  if (prior.empty() && !prior_frame.empty()) {
    return InvalidArgumentError("RunOptions: prior_frame needs prior");
  }
  if (prior == kScenarioPrior && simulate.empty()) {
    return InvalidArgumentError("RunOptions: prior \"scenario\" needs simulate (rover_slip)");
  }
  return prior_sigma.Validate().WithContext("RunOptions::prior_sigma");
}

StatusOr<SequenceSource> OpenSequence(const RunOptions& options) {
  VO_RETURN_IF_ERROR(options.Validate());
  std::shared_ptr<const sim::Scenario> scenario;
  VO_ASSIGN_OR_RETURN(SequenceSource src, OpenBase(options, &scenario));
  const bool nuisance = options.noise > 0 || options.blur > 0 || options.gain_jitter > 0;
  if (nuisance && scenario == nullptr) AttachNuisance(options, &src);  // real images only
  if (options.prior.empty()) return src;
  auto prior = options.prior == kScenarioPrior
                   ? ScenarioPrior(options, scenario.get())
                   : PlatformPrior::Open(options.prior, options.prior_frame, options.prior_sigma);
  if (!prior.ok()) return prior.status();
  VO_RETURN_IF_ERROR(AttachPrior(std::make_shared<const PlatformPrior>(std::move(*prior)),
                                 "--prior " + options.prior, &src));
  return src;
}

}  // namespace vo
