// Seeded random configurations, velocities and accelerations for property and oracle tests.
#pragma once

#include <cstdint>
#include <random>

#include "model/model.hpp"

namespace icub::testing {

class RandomState {
 public:
  explicit RandomState(std::uint64_t seed) : rng_(seed) {}

  // Base anywhere within 1 m, random unit quaternion, joints uniform within their limits
  // (upper-body placeholder limits clamped to +-pi).
  model::ConfigVector configuration();
  // Components uniform in [-scale, scale].
  model::VelocityVector velocity(double scale = 1.0);
  double uniform(double lo, double hi) {
    return std::uniform_real_distribution<double>(lo, hi)(rng_);
  }
  std::mt19937_64& engine() { return rng_; }

 private:
  std::mt19937_64 rng_;
};

// q + dt * v on the configuration manifold (mixed v: world linear velocity of the root
// origin, world angular velocity), exact for constant v over dt.
model::ConfigVector integrate(const model::ConfigVector& q, const model::VelocityVector& v,
                              double dt);

}  // namespace icub::testing
