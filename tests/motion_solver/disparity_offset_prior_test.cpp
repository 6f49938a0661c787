// vo-test-libs: vo_core
// Copyright (c) 2026 The vo authors. BSD-3-Clause.
//
// The running disparity-offset prior (src/motion_solver/disparity_offset_prior.h)
// with and without its deadband, on scalar Gaussian evidence where the
// recursive least-squares answer is known in closed form.
#include "motion_solver/disparity_offset_prior.h"

#include <gtest/gtest.h>

namespace vo {
namespace internal {
namespace {

// The posterior of a fit with prior N(mean, 1 / info) and a frame whose own
// estimate is `d` with information `fi` (what ml's 7th parameter converges to).
double Posterior(double mean, double info, double d, double fi) {
  return (info * mean + fi * d) / (info + fi);
}

TEST(DisparityOffsetPrior, WithoutDeadbandThePriorIsTheRunningEstimate) {
  DisparityOffsetPrior p;
  p.Reset(0.0, 0.5);
  double mean = 1.0, info = 0.0;
  p.Begin(1, &mean, &info);
  EXPECT_EQ(mean, 0.0);
  EXPECT_DOUBLE_EQ(info, 4.0);
  p.Record(1, Posterior(mean, info, 0.04, 100.0), 100.0, 0.01);
  p.Begin(2, &mean, &info);
  EXPECT_DOUBLE_EQ(mean, Posterior(0.0, 4.0, 0.04, 100.0));
  EXPECT_DOUBLE_EQ(info, 104.0);
}

// A small running estimate (|0.038| < 0.1) is not handed to the fit: the fit
// gets N(0, sigma^2). The frame's evidence still moves the running estimate
// exactly as it would have without the band.
TEST(DisparityOffsetPrior, InsideTheDeadbandTheFitGetsTheNoOffsetPrior) {
  DisparityOffsetPrior banded, plain;
  banded.Reset(0.0, 0.5, 0.1);
  plain.Reset(0.0, 0.5);
  double mb = 0, ib = 0, mp = 0, ip = 0;
  for (int f = 1; f <= 5; ++f) {
    banded.Begin(f, &mb, &ib);
    plain.Begin(f, &mp, &ip);
    EXPECT_EQ(mb, 0.0) << "frame " << f;
    EXPECT_DOUBLE_EQ(ib, ip);
    banded.Record(f, Posterior(mb, ib, 0.04, 100.0), 100.0, 0.01);
    plain.Record(f, Posterior(mp, ip, 0.04, 100.0), 100.0, 0.01);
    EXPECT_NEAR(banded.mean(), plain.mean(), 1e-12) << "frame " << f;
  }
  EXPECT_NEAR(plain.mean(), 0.04, 0.002);  // the evidence is not lost
  EXPECT_GT(plain.mean(), 0.0);
}

// A real offset (0.3 px) leaves the band after the first frame and is then
// applied: the prior the fit gets is the running estimate again.
TEST(DisparityOffsetPrior, ARealOffsetLeavesTheDeadband) {
  DisparityOffsetPrior p;
  p.Reset(0.0, 0.5, 0.1);
  double mean = 0, info = 0;
  p.Begin(1, &mean, &info);
  EXPECT_EQ(mean, 0.0);
  p.Record(1, Posterior(mean, info, 0.3, 100.0), 100.0, 0.01);
  p.Begin(2, &mean, &info);
  EXPECT_GT(mean, 0.1);
  EXPECT_DOUBLE_EQ(mean, p.mean());
}

// A refit of the same frame (same key) starts from the same prior and its
// Record replaces the first one: the frame counts once.
TEST(DisparityOffsetPrior, ARefitDoesNotCountTheFrameTwice) {
  DisparityOffsetPrior p;
  p.Reset(0.02, 0.05, 0.1);
  double m1 = 0, i1 = 0, m2 = 0, i2 = 0;
  p.Begin(7, &m1, &i1);
  p.Record(7, Posterior(m1, i1, 0.05, 400.0), 400.0, 0.01);
  p.Begin(7, &m2, &i2);
  EXPECT_EQ(m1, m2);
  EXPECT_EQ(i1, i2);
  p.Record(7, Posterior(m2, i2, 0.05, 400.0), 400.0, 0.01);
  EXPECT_DOUBLE_EQ(p.sigma(), 1.0 / std::sqrt(400.0 + 400.0));
}

}  // namespace
}  // namespace internal
}  // namespace vo
