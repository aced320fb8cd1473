// Model mismatch: the simulator's plant built from perturbed masses and inertias, so that the
// controller (which keeps the nominal model) is not only ever tested against a perfect model.
// Configure time only: perturbed_model() returns a new model::Model by value.
#pragma once

#include <array>

#include "model/model.hpp"

namespace icub::sim {

// Density of the solid cube that stands in for a placeholder inertia (realistic_placeholders).
inline constexpr double kPlaceholderCubeDensity_kgpm3 = 1000.0;

struct ModelMismatch {
  static constexpr std::array<double, model::kNumBodies> ones() noexcept {
    std::array<double, model::kNumBodies> a{};
    for (double& x : a) x = 1.0;
    return a;
  }

  // Per body (model::generated::kBodies order, kNumBodies), dimensionless, > 0.
  // mass_scale multiplies the body's mass and keeps its centre of mass where it is (the
  // rotational inertia about the CoM is left alone); inertia_scale multiplies the rotational
  // inertia about the CoM (the principal axes stay). Scale both by the same factor for a body
  // whose density changes uniformly.
  std::array<double, model::kNumBodies> mass_scale = ones();
  std::array<double, model::kNumBodies> inertia_scale = ones();

  // Replace each of the 18 Gazebo placeholder inertias diag(0.01, 0.01, 0.01) kg m^2
  // (model::generated::kPlaceholderLinks) by that of a solid cube of density
  // kPlaceholderCubeDensity_kgpm3 with the link's own mass: side s = cbrt(m / 1000), I = m s^2 / 6
  // (isotropic, about the link's CoM). That is about 5e-6 to 3e-4 kg m^2, 30 to 1500 times smaller
  // than the placeholder, and close to what the CAD links' sizes suggest. Since both are isotropic,
  // the swap adds (I_cube - I_diag) E to the body's rotational inertia about any point. Applied
  // before the scale factors.
  bool realistic_placeholders = false;

  // True when every scale is 1 and realistic_placeholders is off (the plant is the nominal model).
  bool is_identity() const noexcept;
};

// Rotational inertia (kg m^2, isotropic) of the cube that replaces a placeholder link of mass m.
double placeholder_cube_inertia(double mass_kg) noexcept;

// The nominal model with the mismatch applied; total_mass_kg is the sum of the new masses.
// Kinematics, limits and frames are unchanged. Scales must be finite and > 0 (the scenario loader
// checks them; here a violation throws std::invalid_argument naming the body).
model::Model perturbed_model(const model::Model& nominal, const ModelMismatch& mismatch);

}  // namespace icub::sim
