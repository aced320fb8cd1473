// SHA-256 (FIPS 180-4) of a byte string, as lowercase hex. Self-contained so the generator needs
// no crypto library; used only to record which URDF a model was generated from.
#pragma once

#include <string>
#include <string_view>

namespace icub::model::gen {

std::string sha256_hex(std::string_view bytes);

}  // namespace icub::model::gen
