#include "sim/model_mismatch.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

namespace icub::sim {

bool ModelMismatch::is_identity() const noexcept {
  if (realistic_placeholders) return false;
  for (int b = 0; b < model::kNumBodies; ++b) {
    if (mass_scale[b] != 1.0 || inertia_scale[b] != 1.0) return false;
  }
  return true;
}

double placeholder_cube_inertia(double mass_kg) noexcept {
  const double side_m = std::cbrt(mass_kg / kPlaceholderCubeDensity_kgpm3);
  return mass_kg * side_m * side_m / 6.0;
}

model::Model perturbed_model(const model::Model& nominal, const ModelMismatch& mismatch) {
  model::Model m = nominal;

  // Placeholders first: they describe the nominal URDF's links.
  if (mismatch.realistic_placeholders) {
    for (int k = 0; k < model::generated::kNumPlaceholderLinks; ++k) {
      const model::RawPlaceholderLink& p = model::generated::kPlaceholderLinks[k];
      m.inertia[p.body].I.diagonal().array() += placeholder_cube_inertia(p.mass) - p.I_diag;
    }
  }

  // Scale mass (CoM kept) and the rotational inertia about the CoM, in the body's A frame.
  m.total_mass_kg = 0.0;
  for (int b = 0; b < model::kNumBodies; ++b) {
    const double sm = mismatch.mass_scale[b];
    const double si = mismatch.inertia_scale[b];
    if (!(std::isfinite(sm) && sm > 0.0) || !(std::isfinite(si) && si > 0.0)) {
      throw std::invalid_argument(std::string("perturbed_model: body '") +
                                  model::generated::kBodies[b].name +
                                  "': mass and inertia scales must be finite and > 0");
    }
    const model::Inertia& in = m.inertia[b];
    if (sm == 1.0 && si == 1.0) {
      // Unchanged bits for unscaled bodies.
    } else if (in.m > 0.0) {
      const model::Vec3 c = in.com();
      const model::Mat3 I_com = in.I + in.m * model::skew(c) * model::skew(c);
      m.inertia[b] = model::Inertia::from_com(sm * in.m, c, si * I_com);
    } else {
      m.inertia[b].I *= si;
    }
    m.total_mass_kg += m.inertia[b].m;
  }
  return m;
}

}  // namespace icub::sim
