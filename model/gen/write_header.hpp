// The generated C++ header: constexpr arrays of the POD types of model/model_description.hpp.
#pragma once

#include <string>

#include "model/gen/reduce_tree.hpp"
#include "model/gen/text_output.hpp"

namespace icub::model::gen {

std::string header_text(const ReducedModel& model, const Provenance& source);

}  // namespace icub::model::gen
