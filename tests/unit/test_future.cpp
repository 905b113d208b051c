#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "dgkit/core/future.hpp"
#include "synthetic.hpp"

using namespace dgkit;

TEST(Future, DefaultQueryTimes) {
  const auto t = query_times(FutureOptions{});
  ASSERT_EQ(t.size(), 16u);
  EXPECT_DOUBLE_EQ(t.front(), 0.1875);
  EXPECT_DOUBLE_EQ(t.back(), 3.0);
  EXPECT_NE((FutureOptions{0, 3.0, 0.3}.check()), "");
  EXPECT_EQ(FutureOptions{}.check(), "");
}

TEST(Future, StraightLineIsForwardOnly) {
  const Sequence s = test::make_sequence("s", "e", 80, 0.1, test::straight(5.0, 0.7, 10.0, -3.0));
  const auto fut = future_of(s, 10, query_times({}), 0.3);
  for (const auto& p : fut) {
    ASSERT_TRUE(p.valid);
    EXPECT_NEAR(p.x, 5.0 * p.t, 1e-9);
    EXPECT_NEAR(p.y, 0.0, 1e-9);
    EXPECT_NEAR(p.yaw, 0.0, 1e-12);
  }
}

TEST(Future, CircleMatchesClosedFormInTheEgoFrame) {
  const double v = 10.0, r = 20.0, w = v / r;
  const Sequence s = test::make_sequence("c", "e", 200, 0.05, test::circle(v, r));
  for (std::size_t i : {0u, 37u, 120u}) {
    const auto fut = future_of(s, i, query_times({}), 0.3);
    for (const auto& p : fut) {
      ASSERT_TRUE(p.valid);
      // Linear interpolation between frames 0.05 s apart is a chord: at most r(1-cos(w dt/2)).
      EXPECT_NEAR(p.x, r * std::sin(w * p.t), 2e-3) << "t " << p.t;
      EXPECT_NEAR(p.y, r * (1 - std::cos(w * p.t)), 2e-3) << "t " << p.t;
      EXPECT_NEAR(p.yaw, w * p.t, 1e-9);  // slerp is exact at constant yaw rate
    }
  }
  // At frame times there is no interpolation error at all.
  const auto exact = future_of(s, 5, {0.5, 1.0, 2.0}, 0.3);
  for (const auto& p : exact) {
    EXPECT_NEAR(p.x, r * std::sin(w * p.t), 1e-9);
    EXPECT_NEAR(p.y, r * (1 - std::cos(w * p.t)), 1e-9);
  }
}

TEST(Future, InvalidPastTheSequenceEnd) {
  const Sequence s = test::make_sequence("s", "e", 50, 0.1, test::straight(3.0, 0.0));
  const auto fut = future_of(s, 45, {0.1, 0.4, 0.40000001, 1.0}, 0.3);
  EXPECT_TRUE(fut[0].valid);
  EXPECT_TRUE(fut[1].valid);  // exactly the last frame
  EXPECT_NEAR(fut[1].x, 1.2, 1e-9);
  EXPECT_FALSE(fut[2].valid);
  EXPECT_FALSE(fut[3].valid);
}

TEST(Future, InvalidInsideAGapOnly) {
  Sequence s = test::make_sequence("s", "e", 60, 0.1, test::straight(3.0, 0.0));
  s.frames.erase(s.frames.begin() + 21, s.frames.begin() + 26);  // 0.6 s gap after frame 20
  for (std::size_t i = 0; i < s.frames.size(); ++i) s.frames[i].index = static_cast<std::int64_t>(i);
  const auto fut = future_of(s, 18, {0.1, 0.2, 0.3, 0.5, 0.8, 1.0}, 0.3);
  EXPECT_TRUE(fut[0].valid);
  EXPECT_TRUE(fut[1].valid);   // frame 20 itself
  EXPECT_FALSE(fut[2].valid);  // inside the gap
  EXPECT_FALSE(fut[3].valid);
  EXPECT_TRUE(fut[4].valid);  // frame 26 (t = 2.6 s), after the gap
  EXPECT_NEAR(fut[4].x, 2.4, 1e-9);
  EXPECT_TRUE(fut[5].valid);
  // A larger tolerance interpolates across it.
  EXPECT_TRUE(future_of(s, 18, {0.3}, 0.7)[0].valid);
}

TEST(Future, LongitudinalLateralSplitUsesTheGivenHeading) {
  const LonLat a = split_along_heading(1.0, 0.0, 0.0);
  EXPECT_DOUBLE_EQ(a.lon, 1.0);
  EXPECT_DOUBLE_EQ(a.lat, 0.0);
  const LonLat b = split_along_heading(1.0, 0.0, std::numbers::pi / 2);
  EXPECT_NEAR(b.lon, 0.0, 1e-15);
  EXPECT_NEAR(b.lat, -1.0, 1e-15);  // an error towards the old forward is to the right
}

TEST(Future, SamplerGivesExactlyFutureOf) {
  Sequence s = test::make_sequence("c", "e", 120, 0.05, test::circle(9.0, 15.0));
  for (auto& f : s.frames) {
    f.roll = 0.01 * static_cast<double>(f.index % 5);
    f.pitch = -0.02;
  }
  const FutureSampler sampler(s, 0.3);
  std::vector<FuturePoint> got;
  for (std::size_t i : {0u, 50u, 110u, 119u}) {
    sampler.sample(i, query_times({}), got);
    const auto want = future_of(s, i, query_times({}), 0.3);
    ASSERT_EQ(got.size(), want.size());
    for (std::size_t k = 0; k < got.size(); ++k) {
      EXPECT_EQ(got[k].valid, want[k].valid);
      EXPECT_EQ(got[k].x, want[k].x);
      EXPECT_EQ(got[k].yaw, want[k].yaw);
    }
  }
}

namespace {
// Straight east from rest... at v0 with constant acceleration a (m/s²), x = v0 t + a t²/2.
std::function<test::State(double)> accelerating(double v0, double a) {
  return [=](double t) { return test::State{v0 * t + 0.5 * a * t * t, 0, 0, v0 + a * t, 0}; };
}
}  // namespace

TEST(Future, PastAccelerationIsTheSpeedChangeOverThePastWindow) {
  const Sequence s = test::make_sequence("a", "e", 40, 0.1, accelerating(2.0, 1.5));
  EXPECT_EQ(past_acceleration(s, 0, 0.5, 0.3), 0.0);          // no past at the first frame
  EXPECT_NEAR(past_acceleration(s, 2, 0.5, 0.3), 1.5, 1e-9);  // the window shrinks to frame 0
  EXPECT_NEAR(past_acceleration(s, 20, 0.5, 0.3), 1.5, 1e-9);
  EXPECT_NEAR(past_acceleration(s, 20, 0.25, 0.3), 1.5, 1e-9);  // between frames: interpolated
  // Only the past counts: a speed that is constant up to frame 20 and then rises gives 0 there.
  Sequence step = test::make_sequence("b", "e", 40, 0.1, test::straight(5.0, 0.0));
  for (std::size_t i = 21; i < step.frames.size(); ++i) step.frames[i].speed = 9.0;
  EXPECT_EQ(past_acceleration(step, 20, 0.5, 0.3), 0.0);
  EXPECT_NEAR(past_acceleration(step, 23, 0.5, 0.3), (9.0 - 5.0) / 0.5, 1e-9);
  // Across a gap longer than max_gap_s the window ends at the gap: frames 10.. are 2 s later.
  Sequence gap = test::make_sequence("c", "e", 30, 0.1, accelerating(2.0, 1.5));
  for (std::size_t i = 10; i < gap.frames.size(); ++i) gap.frames[i].t_ns += 2'000'000'000;
  EXPECT_NEAR(past_acceleration(gap, 12, 0.5, 0.3), (gap.frames[12].speed - gap.frames[10].speed) / 0.2, 1e-9);
  EXPECT_EQ(past_acceleration(gap, 10, 0.5, 0.3), 0.0);
}

// past_motion: the speeds and heading changes at t - window * k / P, interpolated between
// frames, clamped at the sequence start and at a gap; heading changes wrap across ±pi.
TEST(Future, PastMotionGivesPastSpeedsAndHeadingChanges) {
  // Speed 2 + 1.5 t along a counter-clockwise circle of radius 20 (yaw rate v / r): the heading
  // change over a lag is the arc length driven in it over r.
  const auto spiral = [](double t) {
    const double v = 2.0 + 1.5 * t, s = 2.0 * t + 0.75 * t * t, a = s / 20.0;
    return test::State{20.0 * std::sin(a), 20.0 * (1 - std::cos(a)), a, v * std::cos(a), v * std::sin(a)};
  };
  const Sequence s = test::make_sequence("a", "e", 60, 0.1, spiral);
  float v[4], turn[4];
  past_motion(s, 40, 1.0, 4, 0.3, v, turn);  // t = 4 s; lags 0.25, 0.5, 0.75, 1 s (0.25 s: between frames)
  for (int k = 1; k <= 4; ++k) {
    const double then = 4.0 - 0.25 * k;
    EXPECT_NEAR(v[k - 1], 2.0 + 1.5 * then, 1e-5) << k;
    const double arc = (2.0 * 4.0 + 0.75 * 16.0) - (2.0 * then + 0.75 * then * then);
    EXPECT_NEAR(turn[k - 1], arc / 20.0, 2e-3) << k;  // the yaw is interpolated linearly
  }
  // Near the start the first frame stands in for earlier times.
  past_motion(s, 3, 1.0, 4, 0.3, v, turn);
  EXPECT_NEAR(v[0], 2.0 + 1.5 * 0.05, 1e-5);
  EXPECT_FLOAT_EQ(v[2], 2.0f);
  EXPECT_FLOAT_EQ(v[3], 2.0f);
  EXPECT_NEAR(turn[3], (2.0 * 0.3 + 0.75 * 0.09) / 20.0, 1e-6);
  // Across a gap longer than max_gap_s: the frame after the gap stands in.
  Sequence gap = test::make_sequence("c", "e", 30, 0.1, test::straight(5.0, 0.0));
  for (std::size_t i = 10; i < gap.frames.size(); ++i) {
    gap.frames[i].t_ns += 2'000'000'000;
    gap.frames[i].speed = 7.0;
  }
  gap.frames[10].speed = 3.0;
  past_motion(gap, 12, 0.4, 4, 0.3, v, turn);  // lags 0.1 .. 0.4 s: frames 11, 10, then before the gap
  EXPECT_FLOAT_EQ(v[0], 7.0f);
  EXPECT_FLOAT_EQ(v[1], 3.0f);
  EXPECT_FLOAT_EQ(v[2], 3.0f);
  EXPECT_FLOAT_EQ(v[3], 3.0f);
  // Driving through yaw = ±pi: the change is small, not 2 pi.
  Sequence west = test::make_sequence("d", "e", 20, 0.1, test::circle(5.0, 10.0));
  for (auto& f : west.frames) f.yaw = wrap_angle(f.yaw + std::numbers::pi - 0.3);
  past_motion(west, 15, 1.0, 2, 0.3, v, turn);
  EXPECT_NEAR(turn[1], 5.0 * 1.0 / 10.0, 1e-6);
}
