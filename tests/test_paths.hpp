#pragma once
// Scratch folders for tests (under the build tree, fresh per call), the dustdem binary, and
// reading a whole file.
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

inline std::string test_dir(const std::string& name) {
  const auto dir = std::filesystem::current_path() / "test_scratch" / name;
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir.string();
}

inline std::string dustdem_binary() { return DUSTDEM_BINARY; }

inline std::string slurp(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}
