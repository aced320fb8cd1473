// A push (docs/design.md, simulator): a rectangular force profile of magnitude F over [start, start
// + duration) on a point of a body, along a world direction. Impulse = F * duration.
#pragma once

#include "model/spatial.hpp"

namespace icub::sim {

struct Push {
  int body = -1;                                   // body index; -1: the chest frame's body
  model::Vec3 p_BPoint = model::Vec3::Zero();      // application point, URDF body frame, m
  model::Vec3 direction_W = model::Vec3::UnitY();  // unit, world
  double force_N = 0.0;
  double start_s = 0.0;
  double duration_s = 0.1;

  double impulse_Ns() const noexcept { return force_N * duration_s; }
  // Force at time t (world), zero outside the window.
  model::Vec3 force_at(double t) const noexcept {
    return (t >= start_s && t < start_s + duration_s) ? model::Vec3(force_N * direction_W)
                                                      : model::Vec3::Zero();
  }
};

}  // namespace icub::sim
