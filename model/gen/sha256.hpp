// SHA-256 of a byte string, as lowercase hex, through libcrypto (OpenSSL); used only to record
// which URDF a model was generated from.
#pragma once

#include <string>
#include <string_view>

namespace icub::model::gen {

std::string sha256_hex(std::string_view bytes);

}  // namespace icub::model::gen
