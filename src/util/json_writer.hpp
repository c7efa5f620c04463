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

// s with every byte that is not part of a well-formed UTF-8 sequence replaced by U+FFFD: for
// text shown to others (dustdem status --json reads run.log, host and CPU names), which must be
// valid JSON for any reader. Not for config.json, whose paths must come back byte for byte.
inline std::string valid_utf8(const std::string& s) {
  std::string out;
  const auto byte = [&](std::size_t i) { return i < s.size() ? static_cast<unsigned char>(s[i]) : 0u; };
  for (std::size_t i = 0; i < s.size();) {
    const unsigned c = byte(i);
    std::size_t n = 0;
    unsigned lo = 0x80, hi = 0xbf;  // the range of the second byte
    if (c < 0x80) n = 1;
    else if (c >= 0xc2 && c <= 0xdf) n = 2;
    else if (c >= 0xe0 && c <= 0xef) { n = 3; if (c == 0xe0) lo = 0xa0; if (c == 0xed) hi = 0x9f; }
    else if (c >= 0xf0 && c <= 0xf4) { n = 4; if (c == 0xf0) lo = 0x90; if (c == 0xf4) hi = 0x8f; }
    bool ok = n > 0 && i + n <= s.size();
    for (std::size_t k = 1; ok && k < n; ++k) {
      const unsigned b = byte(i + k);
      ok = k == 1 ? (b >= lo && b <= hi) : (b >= 0x80 && b <= 0xbf);
    }
    if (ok) {
      out.append(s, i, n);
      i += n;
    } else {
      out += "\xef\xbf\xbd";
      ++i;
    }
  }
  return out;
}

// json_string of valid_utf8(s): a JSON string any reader takes.
inline std::string json_text(const std::string& s) { return json_string(valid_utf8(s)); }

// Full precision; null for a value JSON cannot represent.
inline std::string json_number(double x) { return std::isfinite(x) ? fmt::format("{:.17g}", x) : "null"; }

}  // namespace dustdem
