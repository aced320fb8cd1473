// The reduced URDF: one link per body with its lumped inertial, the controlled joints, and the
// frames of interest as massless links on fixed joints. No geometry.
#pragma once

#include <string>

#include "model/gen/reduce_tree.hpp"
#include "model/gen/text_output.hpp"

namespace icub::model::gen {

// Name of the fixed joint that attaches a frame link in the reduced URDF.
std::string frame_joint_name(const std::string& frame);

std::string reduced_urdf_text(const ReducedModel& model, const Provenance& source);

}  // namespace icub::model::gen
