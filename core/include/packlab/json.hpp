// Minimal JSON writing helpers for provenance and result files (no parsing here).
#pragma once
#include <string>
#include <string_view>

namespace packlab {

// A JSON string literal, quotes included, with control characters and quotes escaped.
std::string json_string(std::string_view text);
// A JSON number; NaN and infinities (which JSON cannot hold) become null.
std::string json_number(double value);

}  // namespace packlab
