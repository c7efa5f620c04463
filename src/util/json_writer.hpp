#pragma once
// Writing JSON by hand (config.json, status --json): strings with every character that JSON
// forbids raw escaped (a newline in a directory name must not break the file), and numbers
// that JSON can hold (NaN and inf have no JSON form: null).
#include <cmath>
#include <string>

#include <fmt/format.h>

namespace dustdem {

inline std::string json_string(const std::string& s) {
  std::string out = "\"";
  for (const char ch : s) {
    const auto c = static_cast<unsigned char>(ch);
    switch (c) {
      case '"': out += "\\\""; break;
      case '\\': out += "\\\\"; break;
      case '\n': out += "\\n"; break;
      case '\t': out += "\\t"; break;
      case '\r': out += "\\r"; break;
      case '\b': out += "\\b"; break;
      case '\f': out += "\\f"; break;
      default:
        if (c < 0x20 || c == 0x7f) out += fmt::format("\\u{:04x}", c);
        else out += ch;  // bytes >= 0x80 pass through: UTF-8 stays UTF-8
    }
  }
  return out + "\"";
}

// Full precision; null for a value JSON cannot represent.
inline std::string json_number(double x) { return std::isfinite(x) ? fmt::format("{:.17g}", x) : "null"; }

}  // namespace dustdem
