// The start-up crane (docs/design.md, start-up): the robot hangs in a harness from a rope on a
// hook; the operator lowers the hook until the feet carry the weight. In the physics step, every
// sub-step (the rope is stiff).
//
// Rope: from the hook p_WHook to the harness point p_W on one body (the chest), of rest length L0;
// tension only, T = max(0, k (d - L0) + c ddot) while d > L0 (d = |p_WHook - p_W|), zero when
// slack, along the rope. The harness, while the rope is taut: f = -c_h (pdot_x, pdot_y, 0) on the
// point and n = -c_a w_W on the body, so that the robot does not swing for ever.
// Lowering: the hook goes down at the given speed until the rope is slack by slack_margin_m, then
// stops. Deterministic and heap-free; the constructor validates (CraneConfig's fields).
#pragma once

#include "model/data.hpp"
#include "model/spatial.hpp"
#include "sim/sim_config.hpp"

namespace icub::sim {

class Crane {
 public:
  // Throws std::invalid_argument naming the field for a bad configuration (when enabled).
  explicit Crane(const CraneConfig& config);

  // Hangs body `body` by its point r_A (the body's A frame, model::Data conventions) from a hook
  // at p_WHook (world). Ignored when the crane is not enabled.
  void attach(int body, const model::Vec3& r_A, const model::Vec3& p_WHook) noexcept;
  void detach() noexcept;

  // The rope's and the harness's wrench on the body over a sub-step of dt from the state in
  // `data` (world, about the world origin: model::BodyForces), then the hook moved over dt.
  model::Force step(const model::Data& data, double dt) noexcept;

  // Lowers the hook at speed_mps (> 0, finite; else ignored: false) until the rope is slack by
  // slack_margin_m; stop() halts it where it is.
  [[nodiscard]] bool lower(double speed_mps) noexcept;
  void stop() noexcept { lowering_speed_mps_ = 0.0; }

  const CraneConfig& config() const noexcept { return config_; }
  bool attached() const noexcept { return body_ >= 0; }
  int body() const noexcept { return body_; }
  const model::Vec3& attachment_A() const noexcept { return r_A_; }
  bool lowering() const noexcept { return lowering_speed_mps_ > 0.0; }
  double hook_height_m() const noexcept { return p_WHook_.z(); }
  const model::Vec3& hook_W() const noexcept { return p_WHook_; }
  // Of the last step: the rope's tension (N), its length minus the rest length (m, < 0 slack),
  // whether it was slack (no tension), the whole force on the body (rope + harness, world, N).
  double tension_N() const noexcept { return tension_N_; }
  double stretch_m() const noexcept { return stretch_m_; }
  bool slack() const noexcept { return !(tension_N_ > 0.0); }
  const model::Vec3& force_W() const noexcept { return force_W_; }

 private:
  CraneConfig config_;
  int body_ = -1;
  model::Vec3 r_A_ = model::Vec3::Zero();
  model::Vec3 p_WHook_ = model::Vec3::Zero();
  double lowering_speed_mps_ = 0.0;
  double tension_N_ = 0.0;
  double stretch_m_ = 0.0;
  model::Vec3 force_W_ = model::Vec3::Zero();
};

}  // namespace icub::sim
