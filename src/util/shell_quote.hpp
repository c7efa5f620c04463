#pragma once
// Quoting a path for a command line that the user copies into a shell (the resume hints):
// left alone when it holds only characters no shell treats specially, otherwise in single
// quotes, with each ' written as '\''.
#include <string>

namespace dustdem {

inline std::string shell_quote(const std::string& s) {
  const auto plain = [](char c) {
    return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || std::string("_-./:=,+@%").find(c) != std::string::npos;
  };
  bool all_plain = !s.empty();
  for (const char c : s) all_plain = all_plain && plain(c);
  if (all_plain) return s;
  std::string out = "'";
  for (const char c : s) out += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return out + "'";
}

}  // namespace dustdem
