// vo-test-libs: vo_core vo_sim vo_io vo_camera vo_geometry_so3
// Copyright (c) 2026 The vo authors. BSD-3-Clause.
//
// The issue-12 scenarios ("test worlds as hard as users' data"): the motion
// statistics each promises, read back from its ground-truth poses, and a
// render smoke test per scenario.
#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <opencv2/core.hpp>
#include <ostream>

#include "vo/geometry/so3.h"
#include "vo/sim/trajectories.h"
#include "vo/sim/world.h"

namespace vo {
namespace sim {
namespace {
constexpr double kDeg = M_PI / 180.0;

// Heading (rad, from +z towards +x) of the camera's optical axis.
double Heading(const Eigen::Isometry3d& T) {
  return std::atan2(T.linear()(0, 2), T.linear()(2, 2));
}
double Wrap(double a) { return std::remainder(a, 2 * M_PI); }
double Step(const Poses& p, std::size_t i) {
  return (p[i + 1].translation() - p[i].translation()).norm();
}
// Pitch (> 0 nose up) and roll (> 0 right side down) of R = Ry(h) Rx(p) Rz(r).
double Pitch(const Eigen::Matrix3d& R) { return -std::asin(R(1, 2)); }
double Roll(const Eigen::Matrix3d& R) { return std::asin(R(1, 0) / std::cos(Pitch(R))); }

// Runs of consecutive indices i with pred(i) true: (first, last).
template <class F>
std::vector<std::pair<int, int>> Runs(int n, F pred) {
  std::vector<std::pair<int, int>> runs;
  for (int i = 0; i < n; ++i) {
    if (!pred(i)) continue;
    if (!runs.empty() && runs.back().second == i - 1) {
      runs.back().second = i;
    } else {
      runs.push_back({i, i});
    }
  }
  return runs;
}

double MaxPositionDifference(const Poses& a, const Poses& b) {
  double d = 0;
  for (std::size_t i = 0; i < std::min(a.size(), b.size()); ++i) {
    d = std::max(d, (a[i].translation() - b[i].translation()).norm());
  }
  return d;
}

TEST(TownTrajectory, SharpCornersStopAndStart) {
  for (std::uint64_t seed : {1, 2, 3, 4}) {
    SCOPED_TRACE(seed);
    const Poses p = TownTrajectory(300, seed);
    ASSERT_EQ(p.size(), 300u);
    EXPECT_TRUE(p[0].isApprox(Eigen::Isometry3d::Identity()));
    const int n = static_cast<int>(p.size()) - 1;  // motions
    std::vector<double> yaw(n), speed(n);
    for (int i = 0; i < n; ++i) {
      yaw[i] = Wrap(Heading(p[i + 1]) - Heading(p[i])) / kDeg;
      speed[i] = Step(p, i) / 0.1;
    }
    double max_yaw = 0;
    for (double y : yaw) max_yaw = std::max(max_yaw, std::abs(y));
    EXPECT_GE(max_yaw, 4.0);
    EXPECT_LE(max_yaw, 5.0);
    // Corners: the yaw rate goes from 0 to full between two frames and back.
    const auto corners = Runs(n, [&](int i) { return std::abs(yaw[i]) > 0.5; });
    EXPECT_GE(corners.size(), 3u);
    bool left = false, right = false;
    for (const auto& [a, b] : corners) {
      double total = 0;
      for (int i = a; i <= b; ++i) {
        EXPECT_GE(std::abs(yaw[i]), 4.0) << "frame " << i;
        EXPECT_LE(std::abs(yaw[i]), 5.0) << "frame " << i;
        // Radius 10-15 m at 8-10 m/s.
        EXPECT_GE(speed[i], 8.0);
        EXPECT_LE(speed[i], 10.0);
        const double radius = Step(p, i) / (std::abs(yaw[i]) * kDeg);
        EXPECT_GE(radius, 10.0);
        EXPECT_LE(radius, 15.0);
        total += yaw[i];
      }
      if (a > 0) {
        EXPECT_LT(std::abs(yaw[a - 1]), 0.05) << "frame " << a - 1;
      }
      if (b + 1 < n) {
        EXPECT_LT(std::abs(yaw[b + 1]), 0.05) << "frame " << b + 1;
        EXPECT_NEAR(std::abs(total), 90.0, 0.5);
      }
      (total > 0 ? right : left) = true;
    }
    EXPECT_TRUE(left);
    EXPECT_TRUE(right);
    // A stop of 20-40 frames (2-4 s) and accelerations of at most 3 m/s^2,
    // reaching 3 m/s^2 when starting.
    const auto stops = Runs(n, [&](int i) { return speed[i] < 1e-6; });
    ASSERT_GE(stops.size(), 1u);
    for (const auto& [a, b] : stops) {
      if (b + 1 < n) {
        EXPECT_GE(b - a + 1, 20);
        EXPECT_LE(b - a + 1, 41);
      }
      // At rest for real after the suspension settles (<= 8 frames): the
      // poses are identical, not creeping.
      ASSERT_LE(a + 8, b);
      for (int i = a + 8; i <= b; ++i) {
        EXPECT_EQ(p[i].matrix(), p[i + 1].matrix()) << "frame " << i;
      }
    }
    double max_acc = 0, max_start = 0;
    for (int i = 0; i + 1 < n; ++i) {
      const double acc = (speed[i + 1] - speed[i]) / 0.1;
      max_acc = std::max(max_acc, std::abs(acc));
      max_start = std::max(max_start, acc);
    }
    EXPECT_LE(max_acc, 3.05);  // 3 m/s^2 plus the bounce's share of the step
    EXPECT_GE(max_start, 2.9);
    for (const auto& T : p) {
      EXPECT_LT(std::abs(Pitch(T.linear())), 1.0 * kDeg);
      EXPECT_LT(std::abs(Roll(T.linear())), 2.0 * kDeg);
    }
  }
}

TEST(HighwayTrajectory, FastWithLaneChangesOnGentleCurves) {
  for (std::uint64_t seed : {1, 2, 3}) {
    SCOPED_TRACE(seed);
    Poses centre;
    const Poses p = HighwayTrajectory(300, seed, &centre);
    ASSERT_EQ(p.size(), 300u);
    ASSERT_EQ(centre.size(), 300u);
    EXPECT_TRUE(p[0].isApprox(Eigen::Isometry3d::Identity()));
    const int n = static_cast<int>(p.size()) - 1;
    double min_step = 1e9, max_step = 0, max_kappa = 0;
    for (int i = 0; i < n; ++i) {
      min_step = std::min(min_step, Step(p, i));
      max_step = std::max(max_step, Step(p, i));
      const double ds = Step(centre, i);
      max_kappa =
          std::max(max_kappa, std::abs(Wrap(Heading(centre[i + 1]) - Heading(centre[i]))) / ds);
    }
    EXPECT_GE(min_step, 2.5);
    EXPECT_LE(max_step, 3.0);
    EXPECT_LE(max_kappa, 1.0 / 500);
    EXPECT_GT(max_kappa, 1.0 / 5000);  // it does curve
    // Lateral offset from the centre line: on a lane (-3.5, 0, 3.5) or
    // changing lanes; each change covers 3.5 m in 3-4 s with the heading
    // turned towards the new lane.
    std::vector<double> d(p.size()), dh(p.size());
    for (std::size_t i = 0; i < p.size(); ++i) {
      const double hc = Heading(centre[i]);
      const Eigen::Vector3d n_c(std::cos(hc), 0, -std::sin(hc));
      d[i] = (p[i].translation() - centre[i].translation()).dot(n_c);
      dh[i] = Wrap(Heading(p[i]) - hc);
    }
    auto on_lane = [&](int i) {
      return std::abs(d[i]) < 0.01 || std::abs(std::abs(d[i]) - 3.5) < 0.01;
    };
    const auto changes = Runs(static_cast<int>(p.size()), [&](int i) { return !on_lane(i); });
    EXPECT_GE(changes.size(), 2u);
    for (const auto& [a, b] : changes) {
      if (a == 0 || b + 1 >= static_cast<int>(p.size())) continue;
      EXPECT_NEAR(std::abs(d[b + 1] - d[a - 1]), 3.5, 0.02);
      // Off a lane (by > 1 cm) for ~0.93 T of the raised cosine, T = 3-4 s.
      const double seconds = 0.1 * (b - a + 2);
      EXPECT_GE(seconds, 2.7);
      EXPECT_LE(seconds, 4.1);
      double peak = 0;
      for (int i = a; i <= b; ++i) {
        if (std::abs(dh[i]) > std::abs(peak)) peak = dh[i];
      }
      EXPECT_GT(std::abs(peak), 1.5 * kDeg);
      EXPECT_LT(std::abs(peak), 5.0 * kDeg);
      EXPECT_EQ(peak > 0, d[b + 1] > d[a - 1]) << "heading follows the lane change";
    }
    for (const auto& T : p) {
      EXPECT_LT(std::abs(Pitch(T.linear())), 1.0 * kDeg);
      EXPECT_LT(std::abs(Roll(T.linear())), 1.5 * kDeg);
    }
  }
}

TEST(RoverTrajectory, SlowDriveRoughGroundAndPointTurns) {
  const Eigen::Matrix3d R_body_cam =
      Eigen::AngleAxisd(-20 * kDeg, Eigen::Vector3d::UnitX()).toRotationMatrix();
  for (std::uint64_t seed : {1, 2, 3}) {
    SCOPED_TRACE(seed);
    const Poses p = RoverTrajectory(300, seed);
    ASSERT_EQ(p.size(), 300u);
    EXPECT_LT(p[0].translation().norm(), 1e-12);
    const int n = static_cast<int>(p.size()) - 1;
    std::vector<Eigen::Matrix3d> body;
    for (const auto& T : p) body.push_back(T.linear() * R_body_cam.transpose());
    double max_att = 0, max_att_step = 0;
    int driving = 0;
    // Headings of the body (the tilted camera's axis would pick up the roll).
    auto body_heading = [&](int i) { return std::atan2(body[i](0, 2), body[i](2, 2)); };
    for (int i = 0; i < n; ++i) {
      const double yaw = std::abs(Wrap(body_heading(i + 1) - body_heading(i))) / kDeg;
      if (yaw < 0.5) {  // driving
        ++driving;
        EXPECT_GE(Step(p, i), 0.05) << "frame " << i;
        EXPECT_LE(Step(p, i), 0.10) << "frame " << i;
      } else {  // point turn; the camera, 0.3 m ahead of the centre, moves a little
        EXPECT_GE(yaw, 5.0 - 1e-6) << "frame " << i;
        EXPECT_LE(yaw, 10.0 + 1e-6) << "frame " << i;
        EXPECT_LE(Step(p, i), 0.06) << "frame " << i;
      }
      max_att_step = std::max({max_att_step, std::abs(Pitch(body[i + 1]) - Pitch(body[i])),
                               std::abs(Roll(body[i + 1]) - Roll(body[i]))});
    }
    for (const auto& R : body) {
      max_att = std::max({max_att, std::abs(Pitch(R)), std::abs(Roll(R))});
    }
    EXPECT_GT(driving, 150);
    EXPECT_LE(max_att, 3.0 * kDeg);
    EXPECT_GE(max_att, 2.0 * kDeg);
    EXPECT_GE(max_att_step, 0.6 * kDeg);
    EXPECT_LE(max_att_step, 1.5 * kDeg);
    // 30-90 deg turns, at least three in 300 frames.
    std::vector<double> yaw(n);
    for (int i = 0; i < n; ++i) yaw[i] = Wrap(body_heading(i + 1) - body_heading(i)) / kDeg;
    const auto turns = Runs(n, [&](int i) { return std::abs(yaw[i]) > 0.5; });
    EXPECT_GE(turns.size(), 3u);
    for (const auto& [a, b] : turns) {
      if (b + 1 >= n) continue;
      double total = 0;
      for (int i = a; i <= b; ++i) total += yaw[i];
      EXPECT_GE(std::abs(total), 29.0);
      EXPECT_LE(std::abs(total), 91.0);
    }
    // Navcam ~1.4 m above the ground (y = +1.4), looking 17-23 deg down.
    for (const auto& T : p) {
      EXPECT_LT(std::abs(T.translation().y()), 0.1);
      const double down = std::asin(T.linear()(1, 2)) / kDeg;
      EXPECT_GT(down, 15.0);
      EXPECT_LT(down, 25.0);
    }
  }
}

TEST(HandheldTrajectory, FastSuddenRotationsAboutEveryAxis) {
  for (std::uint64_t seed : {1, 2, 3}) {
    SCOPED_TRACE(seed);
    const Poses p = HandheldTrajectory(300, seed);
    ASSERT_EQ(p.size(), 300u);
    EXPECT_LT(p[0].translation().norm(), 1e-12);
    const int n = static_cast<int>(p.size()) - 1;
    std::vector<double> rate(n);
    Eigen::Vector3d max_axis = Eigen::Vector3d::Zero();
    double mean_speed = 0, min_speed = 1e9, max_speed = 0;
    for (int i = 0; i < n; ++i) {
      const Eigen::Vector3d w = LogSO3(p[i].linear().transpose() * p[i + 1].linear()) / kDeg;
      rate[i] = w.norm();
      max_axis = max_axis.cwiseMax(w.cwiseAbs());
      const double v = Step(p, i) / 0.05;
      mean_speed += v / n;
      min_speed = std::min(min_speed, v);
      max_speed = std::max(max_speed, v);
    }
    EXPECT_LE(*std::max_element(rate.begin(), rate.end()), 4.5 + 1e-9);
    EXPECT_GE(*std::max_element(rate.begin(), rate.end()), 4.4);
    // About every camera axis (x: tilt, y: pan, z: roll) at >= 2.5 deg/frame.
    EXPECT_GE(max_axis.minCoeff(), 2.5) << max_axis.transpose();
    // Sudden: from a slow rate to the full 90 deg/s between two frames.
    int jumps = 0;
    for (int i = 0; i + 1 < n; ++i) jumps += rate[i] < 2.0 && rate[i + 1] >= 4.4;
    EXPECT_GE(jumps, 3);
    EXPECT_GE(min_speed, 0.2);
    EXPECT_LE(max_speed, 1.8);
    EXPECT_GE(mean_speed, 0.6);
    EXPECT_LE(mean_speed, 1.4);
    // Inside the lab (x in [-4.5, 4.5], z in [-2.6, 7.4], floor 1.45, ceiling
    // -2.05), >= 2 m from the walls, >= 1.1 m from floor and ceiling.
    for (const auto& T : p) {
      const Eigen::Vector3d t = T.translation();
      EXPECT_LT(std::abs(t.x()), 2.5);
      EXPECT_GT(t.z(), -0.6);
      EXPECT_LT(t.z(), 5.4);
      EXPECT_LT(t.y(), 1.45 - 1.1);
      EXPECT_GT(t.y(), -2.05 + 1.1);
    }
  }
}

TEST(Issue12Trajectories, DeterministicBySeedAndByName) {
  for (const char* name : {"town", "highway", "rover", "handheld"}) {
    SCOPED_TRACE(name);
    auto a = MakeTrajectory(name, -1, 7), b = MakeTrajectory(name, -1, 7),
         c = MakeTrajectory(name, -1, 8);
    ASSERT_TRUE(a.ok() && b.ok() && c.ok());
    ASSERT_EQ(a->size(), 300u);  // default length
    for (std::size_t i = 0; i < a->size(); ++i) {
      ASSERT_EQ((*a)[i].matrix(), (*b)[i].matrix()) << "frame " << i;
    }
    EXPECT_GT(MaxPositionDifference(*a, *c), 0.1);
    auto shorter = MakeTrajectory(name, 40, 7);
    ASSERT_TRUE(shorter.ok());
    ASSERT_EQ(shorter->size(), 40u);
    EXPECT_EQ(shorter->back().matrix(), (*a)[39].matrix());  // a prefix of the long one
    EXPECT_FALSE(MakeTrajectory(name, 1, 7).ok());
  }
}

// Fraction of the cells of a grid over `img` whose grey-level stddev exceeds
// `min_sd`.
double TexturedFraction(const cv::Mat& img, double min_sd, int cols = 8, int rows = 6) {
  int good = 0;
  for (int r = 0; r < rows; ++r) {
    for (int c = 0; c < cols; ++c) {
      const cv::Rect cell(c * img.cols / cols, r * img.rows / rows, img.cols / cols,
                          img.rows / rows);
      cv::Scalar m, sd;
      cv::meanStdDev(img(cell), m, sd);
      good += sd[0] > min_sd;
    }
  }
  return static_cast<double>(good) / (rows * cols);
}

struct SmokeCase {
  const char* name;
  double textured;            // fraction of grid cells with texture, both images
  double max_sky;             // fraction of pixels that see no geometry
  double depth_lo, depth_hi;  // metres, the median depth of the centre region (no sky)
  int width;
};

void PrintTo(const SmokeCase& c, std::ostream* os) { *os << c.name; }

class ScenarioSmoke : public ::testing::TestWithParam<SmokeCase> {};

TEST_P(ScenarioSmoke, MiddleFrameIsTexturedWithExpectedDepth) {
  const SmokeCase& tc = GetParam();
  auto sc = MakeScenario(tc.name, -1, 1);
  ASSERT_TRUE(sc.ok()) << sc.status().ToString();
  ASSERT_EQ(sc->T_world_cam.size(), 300u);
  EXPECT_EQ(sc->camera.width, tc.width);
  ASSERT_TRUE(sc->camera.Validate().ok());
  double total_ms = 0;
  const std::vector<int> frames = {150, 100, 200};
  for (int i : frames) {
    SCOPED_TRACE(i);
    StereoFrame f;
    cv::Mat depth;
    const auto t0 = std::chrono::steady_clock::now();
    ASSERT_TRUE(
        RenderStereo(*sc->world, sc->camera, sc->T_world_cam[i], RenderOptions{}, i, &f, &depth)
            .ok());
    total_ms +=
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    const double tl = TexturedFraction(f.left, 8.0), tr = TexturedFraction(f.right, 8.0);
    std::printf("%s frame %d: textured %.2f / %.2f\n", tc.name, i, tl, tr);
    EXPECT_GE(tl, tc.textured);
    EXPECT_GE(tr, tc.textured);
    const cv::Mat centre =
        depth(cv::Rect(depth.cols * 2 / 5, depth.rows * 2 / 5, depth.cols / 5, depth.rows / 5));
    EXPECT_LE(1.0 - cv::countNonZero(depth) / static_cast<double>(depth.total()), tc.max_sky);
    std::vector<float> z;
    for (auto it = centre.begin<float>(); it != centre.end<float>(); ++it) {
      if (*it > 0) z.push_back(*it);
    }
    ASSERT_GT(z.size(), centre.total() / 2) << "the centre of the view is mostly sky";
    std::nth_element(z.begin(), z.begin() + z.size() / 2, z.end());
    const double median = z[z.size() / 2];
    EXPECT_GE(median, tc.depth_lo);
    EXPECT_LE(median, tc.depth_hi);
  }
  const double ms = total_ms / frames.size();
  std::printf("%s: %.1f ms per rendered stereo pair (%dx%d)\n", tc.name, ms, sc->camera.width,
              sc->camera.height);
  RecordProperty("render_ms_per_pair", std::to_string(ms));
}

INSTANTIATE_TEST_SUITE_P(Issue12, ScenarioSmoke,
                         ::testing::Values(SmokeCase{"town", 0.75, 0.3, 4.0, 150.0, 1241},
                                           SmokeCase{"highway", 0.7, 0.45, 8.0, 200.0, 1241},
                                           SmokeCase{"rover", 0.95, 0.01, 2.5, 8.0, 640},
                                           SmokeCase{"handheld", 0.95, 0.0, 0.8, 8.0, 752}),
                         [](const auto& info) { return std::string(info.param.name); });

// Nothing but the ground within reach of the camera along the path: no facade
// across a corner, no barrier or rock in the way, no wall too close.
TEST(Issue12Worlds, PathsAreClear) {
  struct Case {
    const char* name;
    double clearance_m;
  };
  for (const Case& c :
       {Case{"town", 2.0}, Case{"highway", 3.5}, Case{"rover", 0.5}, Case{"handheld", 0.8}}) {
    SCOPED_TRACE(c.name);
    auto sc = MakeScenario(c.name, -1, 2);
    ASSERT_TRUE(sc.ok());
    double nearest = 1e9;
    for (std::size_t i = 0; i < sc->T_world_cam.size(); i += 5) {
      const Eigen::Vector3d o = sc->T_world_cam[i].translation();
      for (int k = 0; k < 36; ++k) {
        const double a = 2 * M_PI * k / 36;
        for (double dy : {0.0, 0.5, 1.0}) {  // also 0.5 and 1 m lower (boxes, barriers)
          const Eigen::Vector3d start = o + Eigen::Vector3d(0, dy, 0);
          double t;
          if (sc->world->Intersect(start, Eigen::Vector3d(std::sin(a), 0, std::cos(a)), &t, nullptr,
                                   nullptr)) {
            nearest = std::min(nearest, t);
          }
        }
      }
    }
    EXPECT_GE(nearest, c.clearance_m);
  }
}

// Highway: structure (not just ground and sky) at 5-60 m in every view.
TEST(Issue12Worlds, HighwayViewsHaveStructureNearAndFar) {
  auto sc = MakeScenario("highway", -1, 3);
  ASSERT_TRUE(sc.ok());
  for (std::size_t i = 0; i < sc->T_world_cam.size(); i += 30) {
    SCOPED_TRACE(i);
    StereoFrame f;
    cv::Mat depth;
    ASSERT_TRUE(
        RenderStereo(*sc->world, sc->camera, sc->T_world_cam[i], RenderOptions{}, 0, &f, &depth)
            .ok());
    const StereoCamera& cam = sc->camera;
    int structure = 0;
    for (int v = 0; v < depth.rows; v += 2) {
      for (int u = 0; u < depth.cols; u += 2) {
        const double Z = depth.at<float>(v, u);
        if (Z < 5 || Z > 60) continue;
        const Eigen::Vector3d p_cam(Z * (u - cam.cx) / cam.fx, Z * (v - cam.cy) / cam.fy, Z);
        const Eigen::Vector3d p_world = sc->T_world_cam[i] * p_cam;
        structure += p_world.y() < 1.65 - 0.3;  // 30 cm above the ground
      }
    }
    EXPECT_GT(structure, 0.05 * depth.total() / 4);
  }
}

TEST(GainJitter, PerFrameSeededSameForBothCameras) {
  RenderOptions o;
  EXPECT_EQ(FrameGain(o, 5), 1.0);
  o.gain = 0.8;
  o.gain_jitter = 0.15;
  double lo = 1e9, hi = 0;
  for (std::uint64_t s = 0; s < 2000; ++s) {
    const double g = FrameGain(o, s);
    lo = std::min(lo, g);
    hi = std::max(hi, g);
    ASSERT_EQ(g, FrameGain(o, s));
  }
  EXPECT_GE(lo, 0.8 * 0.85);
  EXPECT_LE(hi, 0.8 * 1.15);
  EXPECT_LT(lo, 0.8 * 0.86);
  EXPECT_GT(hi, 0.8 * 1.14);
  o.gain_jitter = 1.0;
  EXPECT_FALSE(o.Validate().ok());
  o.gain_jitter = -0.1;
  EXPECT_FALSE(o.Validate().ok());

  // Rendering: both images of a pair scale by the same gain (the room's
  // mean brightness is well inside the 8-bit range, so the means scale).
  const World world = MakeRoomWorld(1);
  const StereoCamera cam = DefaultTestCamera();
  RenderOptions plain, jitter;
  jitter.gain_jitter = 0.15;
  StereoFrame a, b;
  int differ = 0;
  for (std::uint64_t s : {11, 12, 13, 14}) {
    ASSERT_TRUE(RenderStereo(world, cam, Eigen::Isometry3d::Identity(), plain, s, &a).ok());
    ASSERT_TRUE(RenderStereo(world, cam, Eigen::Isometry3d::Identity(), jitter, s, &b).ok());
    const double g = FrameGain(jitter, s);
    const double gl = cv::mean(b.left)[0] / cv::mean(a.left)[0];
    const double gr = cv::mean(b.right)[0] / cv::mean(a.right)[0];
    EXPECT_NEAR(gl, g, 0.02);
    EXPECT_NEAR(gr, g, 0.02);
    differ += std::abs(g - 1.0) > 0.02;
  }
  EXPECT_GE(differ, 2);
}

}  // namespace
}  // namespace sim
}  // namespace vo
