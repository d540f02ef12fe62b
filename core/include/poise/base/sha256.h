#pragma once
// SHA-256 (FIPS 180-4) of bytes in memory, as 64 lower-case hex digits: the reports' fingerprint of the
// model files they used, without a dependency for one hash.
#include <string>
#include <string_view>

namespace poise {

std::string sha256Hex(std::string_view bytes);

}  // namespace poise
