// The step trigger (paper III-A): edge-point geometry along axes, diagonals and on rotated feet;
// margin, hysteresis and debounce on clean and seeded noisy input; invalid inputs; no heap.
#include "control/step_trigger.hpp"

#include <cmath>
#include <cstdint>
#include <limits>
#include <numbers>
#include <random>
#include <stdexcept>
#include <string>

#include <Eigen/Geometry>
#include <gtest/gtest.h>

#include "tests/tools/alloc_counter.hpp"

namespace icub::control {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();
// The control rectangle: centre (0.025, 0) in the sole frame, half extents 0.075 x 0.02.
constexpr model::FootRectangle kRect{-0.05, 0.10, -0.02, 0.02};
constexpr double kIcpNoise_m = 0.0006;  // the estimator's ICP error in motion, RMS

void expect_near(const Eigen::Vector2d& a, const Eigen::Vector2d& b, double tol = 1e-12) {
  EXPECT_NEAR(a.x(), b.x(), tol) << a.transpose() << " vs " << b.transpose();
  EXPECT_NEAR(a.y(), b.y(), tol) << a.transpose() << " vs " << b.transpose();
}

TEST(SupportGeometry, AlongTheAxes) {
  const PlanarPose X;  // sole at the world origin, yaw 0
  struct Case {
    Eigen::Vector2d icp, edge;
    double edge_distance;
  };
  const Case cases[] = {
      {{0.225, 0.0}, {0.10, 0.0}, 0.075},    // toe
      {{-0.075, 0.0}, {-0.05, 0.0}, 0.075},  // heel
      {{0.025, 0.05}, {0.025, 0.02}, 0.02},  // left
      {{0.025, -0.05}, {0.025, -0.02}, 0.02},
      {{0.05, 0.0}, {0.10, 0.0}, 0.075},  // inside, toward the toe
  };
  for (const Case& c : cases) {
    const SupportGeometry g = support_geometry(kRect, X, c.icp);
    ASSERT_TRUE(g.valid);
    expect_near(g.foot_centre_W, {0.025, 0.0});
    expect_near(g.edge_W, c.edge);
    EXPECT_NEAR(g.edge_distance_m, c.edge_distance, 1e-12);
    const double d = (c.icp - Eigen::Vector2d(0.025, 0.0)).norm();
    EXPECT_NEAR(g.icp_distance_m, d, 1e-12);
    EXPECT_NEAR(g.distance_ratio, d / c.edge_distance, 1e-12);
    EXPECT_NEAR(g.excess_m, d - c.edge_distance, 1e-12);
  }
  // 0.2 m ahead of the centre: ratio 0.2 / 0.075.
  EXPECT_NEAR(support_geometry(kRect, X, {0.225, 0.0}).distance_ratio, 0.2 / 0.075, 1e-12);
}

TEST(SupportGeometry, Diagonals) {
  const PlanarPose X;
  // 45 deg: the side y = 0.02 is hit first, at (0.025 + 0.02, 0.02), 0.02 sqrt(2) from the centre.
  SupportGeometry g = support_geometry(kRect, X, {0.025 + 0.1, 0.1});
  expect_near(g.edge_W, {0.045, 0.02});
  EXPECT_NEAR(g.edge_distance_m, 0.02 * std::sqrt(2.0), 1e-12);
  EXPECT_NEAR(g.distance_ratio, 0.1 / 0.02, 1e-12);
  // -135 deg: (0.005, -0.02).
  g = support_geometry(kRect, X, {0.025 - 0.05, -0.05});
  expect_near(g.edge_W, {0.005, -0.02});
  // Toward the corner (0.10, -0.02): the ray ends on the corner.
  g = support_geometry(kRect, X, {0.025 + 0.15, -0.04});
  expect_near(g.edge_W, {0.10, -0.02});
  EXPECT_NEAR(g.edge_distance_m, std::hypot(0.075, 0.02), 1e-12);
  EXPECT_NEAR(g.distance_ratio, 2.0, 1e-12);
  // Direction (3, 1) inside the foot: the edge at (0.025 + 0.06, 0.02), ratio 0.5.
  g = support_geometry(kRect, X, {0.025 + 0.03, 0.01});
  expect_near(g.edge_W, {0.085, 0.02});
  EXPECT_NEAR(g.distance_ratio, 0.5, 1e-12);
  EXPECT_LT(g.excess_m, 0.0);
  // Steep (1, -10): the side y = -0.02, 2 mm ahead of the centre.
  g = support_geometry(kRect, X, {0.025 + 0.01, -0.1});
  expect_near(g.edge_W, {0.027, -0.02});
}

TEST(SupportGeometry, RotatedFoot) {
  // Yaw 90 deg at (0.1, 0.2): the sole's x axis is world +y, the centre at (0.1, 0.225).
  const PlanarPose X{{0.1, 0.2}, std::numbers::pi / 2};
  SupportGeometry g = support_geometry(kRect, X, {0.1, 0.5});
  expect_near(g.foot_centre_W, {0.1, 0.225});
  expect_near(g.edge_W, {0.1, 0.3});  // the toe
  EXPECT_NEAR(g.distance_ratio, 0.275 / 0.075, 1e-12);
  // World -x is the sole's +y: the left side, 2 cm from the centre.
  g = support_geometry(kRect, X, {0.0, 0.225});
  expect_near(g.edge_W, {0.08, 0.225});
  EXPECT_NEAR(g.distance_ratio, 0.1 / 0.02, 1e-12);

  // Any yaw: the geometry turns with the foot; the edge lies on the contour, on the ray.
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int n = 0; n < 2000; ++n) {
    const PlanarPose Xr{{u(rng), u(rng)}, 3.2 * u(rng)};
    const Eigen::Vector2d d_sole(0.3 * u(rng), 0.3 * u(rng));
    const Eigen::Vector2d icp = Xr.to_world(Eigen::Vector2d(0.025, 0.0) + d_sole);
    const SupportGeometry gr = support_geometry(kRect, Xr, icp);
    const SupportGeometry g0 =
        support_geometry(kRect, PlanarPose{}, {0.025 + d_sole.x(), d_sole.y()});
    ASSERT_TRUE(gr.valid);
    expect_near(gr.edge_W, Xr.to_world(g0.edge_W), 1e-12);
    EXPECT_NEAR(gr.distance_ratio, g0.distance_ratio, 1e-9);
    const Eigen::Vector2d e = Xr.to_sole(gr.edge_W) - Eigen::Vector2d(0.025, 0.0);
    EXPECT_NEAR(std::max(std::abs(e.x()) / 0.075, std::abs(e.y()) / 0.02), 1.0, 1e-9);
    const Eigen::Vector2d ray = icp - gr.foot_centre_W, to_edge = gr.edge_W - gr.foot_centre_W;
    EXPECT_NEAR(ray.x() * to_edge.y() - ray.y() * to_edge.x(), 0.0, 1e-12);  // colinear
    EXPECT_GT(ray.dot(to_edge), 0.0);                                        // same side
  }
}

TEST(SupportGeometry, IcpOnTheCentreAndInvalidInputs) {
  const PlanarPose X{{0.1, -0.1}, 0.3};
  const Eigen::Vector2d centre = foot_centre_W(kRect, X);
  SupportGeometry g = support_geometry(kRect, X, centre);
  ASSERT_TRUE(g.valid);
  EXPECT_NEAR(g.distance_ratio, 0.0, 1e-12);
  EXPECT_NEAR(g.icp_distance_m, 0.0, 1e-15);
  EXPECT_NEAR(g.edge_distance_m, 0.075, 1e-12);  // along the sole's +x
  expect_near(g.edge_W, X.to_world({0.10, 0.0}), 1e-12);
  EXPECT_TRUE(std::isfinite(g.excess_m));

  EXPECT_FALSE(support_geometry(kRect, X, {kNaN, 0.0}).valid);
  EXPECT_FALSE(support_geometry(kRect, X, {0.0, kInf}).valid);
  EXPECT_FALSE(support_geometry(kRect, X, {1e300, 1e300}).valid);  // overflows the distance
  EXPECT_FALSE(support_geometry(kRect, PlanarPose{{kNaN, 0.0}, 0.0}, {0.0, 0.0}).valid);
  EXPECT_FALSE(support_geometry(kRect, PlanarPose{{0.0, 0.0}, kInf}, {0.0, 0.0}).valid);
  EXPECT_FALSE(support_geometry({0.1, 0.1, -0.02, 0.02}, X, {0.0, 0.0}).valid);  // degenerate
  EXPECT_FALSE(support_geometry({0.1, -0.05, -0.02, 0.02}, X, {0.0, 0.0}).valid);
  EXPECT_FALSE(support_geometry({-0.05, 0.1, kNaN, 0.02}, X, {0.0, 0.0}).valid);
}

// The ICP at a given excess beyond the right edge (sole y = -0.02) of a foot at X.
Eigen::Vector2d icp_at_excess(const PlanarPose& X, double excess) {
  return X.to_world({0.025, -0.02 - excess});
}

TEST(StepTrigger, MarginAndDebounce) {
  const PlanarPose X{{0.05, 0.07}, -0.4};
  StepTrigger trigger;  // margin 5 mm, hysteresis 4 mm, 3 ticks
  // 4 mm beyond the edge: inside the margin, never fires.
  for (int k = 0; k < 1000; ++k) EXPECT_FALSE(trigger.update(kRect, X, icp_at_excess(X, 0.004)));
  EXPECT_TRUE(trigger.valid());
  EXPECT_EQ(trigger.ticks_above(), 0);
  EXPECT_NEAR(trigger.distance_ratio(), 0.024 / 0.02, 1e-9);
  expect_near(trigger.edge_W(), X.to_world({0.025, -0.02}), 1e-12);
  expect_near(trigger.foot_centre_W(), X.to_world({0.025, 0.0}), 1e-12);
  // 6 mm: fires on the third consecutive tick, once.
  EXPECT_FALSE(trigger.update(kRect, X, icp_at_excess(X, 0.006)));
  EXPECT_FALSE(trigger.update(kRect, X, icp_at_excess(X, 0.006)));
  EXPECT_EQ(trigger.ticks_above(), 2);
  EXPECT_TRUE(trigger.update(kRect, X, icp_at_excess(X, 0.006)));
  EXPECT_TRUE(trigger.fired());
  EXPECT_TRUE(trigger.update(kRect, X, icp_at_excess(X, 0.006)));
  EXPECT_FALSE(trigger.fired());
  EXPECT_TRUE(trigger.stepping());

  // Two ticks above, one below: the count restarts, no fire.
  trigger.reset();
  EXPECT_FALSE(trigger.stepping());
  for (int k = 0; k < 300; ++k) {
    const double excess = (k % 3 == 2) ? 0.0 : 0.01;
    EXPECT_FALSE(trigger.update(kRect, X, icp_at_excess(X, excess))) << k;
  }
  // min_ticks = 1 fires at once.
  StepTrigger eager({0.005, 0.004, 1});
  EXPECT_TRUE(eager.update(kRect, X, icp_at_excess(X, 0.0051)));
  // Margin 0: the contour itself.
  StepTrigger bare({0.0, 0.0, 1});
  EXPECT_FALSE(bare.update(kRect, X, icp_at_excess(X, -1e-6)));
  EXPECT_TRUE(bare.update(kRect, X, icp_at_excess(X, 1e-6)));
}

TEST(StepTrigger, Hysteresis) {
  const PlanarPose X{{0.0, 0.0}, 1.1};
  StepTrigger trigger;
  for (int k = 0; k < 3; ++k) trigger.update(kRect, X, icp_at_excess(X, 0.01));
  ASSERT_TRUE(trigger.stepping());
  // Held down to margin - hysteresis = 1 mm.
  EXPECT_TRUE(trigger.update(kRect, X, icp_at_excess(X, 0.0045)));
  EXPECT_TRUE(trigger.update(kRect, X, icp_at_excess(X, 0.0011)));
  EXPECT_FALSE(trigger.update(kRect, X, icp_at_excess(X, 0.0009)));
  EXPECT_FALSE(trigger.update(kRect, X, icp_at_excess(X, 0.0045)));  // rises again: debounced
  EXPECT_FALSE(trigger.update(kRect, X, icp_at_excess(X, 0.0055)));
  EXPECT_FALSE(trigger.update(kRect, X, icp_at_excess(X, 0.0055)));
  EXPECT_TRUE(trigger.update(kRect, X, icp_at_excess(X, 0.0055)));
}

struct Edges {
  int rising = 0, falling = 0;
};

// n ticks of the ICP at excess(k) + seeded Gaussian noise (each axis) beyond a rotated foot.
template <class Excess>
Edges run_noisy(StepTrigger& trigger, std::uint64_t seed, int n, double sigma, Excess excess,
                int* first_fire_tick = nullptr, int* first_release_tick = nullptr) {
  const PlanarPose X{{0.2, -0.1}, 0.6};
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> noise(0.0, sigma);
  Edges e;
  bool last = false;
  for (int k = 0; k < n; ++k) {
    const Eigen::Vector2d icp =
        icp_at_excess(X, excess(k)) + Eigen::Vector2d(noise(rng), noise(rng));
    const bool now = trigger.update(kRect, X, icp);
    if (now && !last) {
      ++e.rising;
      EXPECT_TRUE(trigger.fired());
      if (first_fire_tick && e.rising == 1) *first_fire_tick = k;
    }
    if (!now && last) {
      ++e.falling;
      if (first_release_tick && e.falling == 1) *first_release_tick = k;
    }
    last = now;
  }
  return e;
}

TEST(StepTrigger, NoChatterOnNoisyInput) {
  constexpr int kTicks = 20000;  // 20 s at 1 kHz
  for (std::uint64_t seed = 1; seed <= 10; ++seed) {
    // Hovering on the firing threshold: fires once and stays.
    StepTrigger trigger;
    const double margin = trigger.config().margin_m;
    EXPECT_EQ(run_noisy(trigger, seed, kTicks, kIcpNoise_m, [&](int) { return margin; }).rising, 1)
        << seed;
    // On the foot's contour, with twice the estimator's noise: the margin keeps it from firing.
    trigger.reset();
    EXPECT_EQ(run_noisy(trigger, seed, kTicks, 2 * kIcpNoise_m, [](int) { return 0.0; }).rising, 0)
        << seed;
    // 1.5 mm (2.5 sigma) inside the margin: the debounce keeps single samples from firing it.
    trigger.reset();
    EXPECT_EQ(
        run_noisy(trigger, seed, kTicks, kIcpNoise_m, [&](int) { return margin - 0.0015; }).rising,
        0)
        << seed;
  }
  // The same threshold without hysteresis and debounce chatters.
  StepTrigger plain({0.005, 0.0, 1});
  const Edges chatter = run_noisy(plain, 1, kTicks, kIcpNoise_m, [](int) { return 0.005; });
  EXPECT_GT(chatter.rising, 1000);
}

TEST(StepTrigger, NoisyRampOutAndBack) {
  // The ICP leaves the foot at 0.1 m/s (0.1 mm per tick) to 2 cm beyond the edge, and comes back.
  const auto excess = [](int k) {
    const double out = -0.01 + 1e-4 * k;
    return k < 300 ? out : -0.01 + 1e-4 * (600 - k);
  };
  for (std::uint64_t seed = 1; seed <= 50; ++seed) {
    StepTrigger trigger;
    int fire = -1, release = -1;
    const Edges e = run_noisy(trigger, seed, 600, kIcpNoise_m, excess, &fire, &release);
    EXPECT_EQ(e.rising, 1) << seed;
    EXPECT_EQ(e.falling, 1) << seed;
    // Fires near the margin (5 mm: tick 150), releases near margin - hysteresis (1 mm: tick 490).
    EXPECT_GE(excess(fire), 0.0025) << seed;
    EXPECT_LE(excess(fire), 0.0065) << seed;
    EXPECT_GE(excess(release), -0.0015) << seed;
    EXPECT_LE(excess(release), 0.0035) << seed;
  }
}

TEST(StepTrigger, InvalidInputsNeverFire) {
  const PlanarPose X{{0.0, 0.0}, 0.0};
  StepTrigger trigger;
  for (int k = 0; k < 5; ++k) trigger.update(kRect, X, icp_at_excess(X, 0.02));
  ASSERT_TRUE(trigger.stepping());
  // A NaN ICP: no step this tick, request withdrawn, reported invalid.
  EXPECT_FALSE(trigger.update(kRect, X, {kNaN, 0.0}));
  EXPECT_FALSE(trigger.valid());
  EXPECT_FALSE(trigger.stepping());
  EXPECT_EQ(trigger.ticks_above(), 0);
  // Valid again: debounced from scratch.
  EXPECT_FALSE(trigger.update(kRect, X, icp_at_excess(X, 0.02)));
  EXPECT_TRUE(trigger.valid());
  EXPECT_FALSE(trigger.update(kRect, X, icp_at_excess(X, 0.02)));
  EXPECT_TRUE(trigger.update(kRect, X, icp_at_excess(X, 0.02)));
  // Alternating invalid inputs never let it fire.
  trigger.reset();
  for (int k = 0; k < 1000; ++k) {
    const Eigen::Vector2d icp = (k % 2) ? Eigen::Vector2d(kInf, 0.0) : icp_at_excess(X, 0.5);
    EXPECT_FALSE(trigger.update(kRect, X, icp));
  }
  // Bad pose or rectangle.
  trigger.reset();
  for (int k = 0; k < 10; ++k) {
    EXPECT_FALSE(trigger.update(kRect, PlanarPose{{0.0, 0.0}, kNaN}, {1.0, 1.0}));
    EXPECT_FALSE(trigger.update({0.0, 0.0, 0.0, 0.0}, X, {1.0, 1.0}));
  }
  EXPECT_FALSE(trigger.valid());
  // The ICP on the centre: valid, ratio 0, no step.
  EXPECT_FALSE(trigger.update(kRect, X, {0.025, 0.0}));
  EXPECT_TRUE(trigger.valid());
  EXPECT_NEAR(trigger.distance_ratio(), 0.0, 1e-12);
}

TEST(StepTrigger, ConfigIsValidated) {
  EXPECT_THROW(StepTrigger({-0.001, 0.003, 3}), std::invalid_argument);
  EXPECT_THROW(StepTrigger({kNaN, 0.003, 3}), std::invalid_argument);
  EXPECT_THROW(StepTrigger({0.005, -0.001, 3}), std::invalid_argument);
  EXPECT_THROW(StepTrigger({0.005, kInf, 3}), std::invalid_argument);
  EXPECT_THROW(StepTrigger({0.005, 0.003, 0}), std::invalid_argument);
  try {
    StepTrigger({0.005, 0.003, 0});
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("min_ticks"), std::string::npos) << e.what();
  }
  EXPECT_NO_THROW(StepTrigger({0.0, 0.0, 1}));
}

TEST(StepTrigger, NoHeap) {
  if (!icub::testing::kAllocationCountingAvailable) GTEST_SKIP() << "no malloc counting here";
  StepTrigger trigger;
  const PlanarPose X{{0.1, 0.2}, 0.5};
  int steps = 0;
  const icub::testing::AllocationGuard guard;
  for (int k = 0; k < 100000; ++k) {
    const double excess = 0.02 * std::sin(1e-3 * k);
    steps += trigger.update(kRect, X, icp_at_excess(X, excess)) ? 1 : 0;
    if (k % 1000 == 0) trigger.update(kRect, X, {kNaN, 0.0});
  }
  EXPECT_EQ(guard.count(), 0u);
  EXPECT_GT(steps, 0);
}

}  // namespace
}  // namespace icub::control
