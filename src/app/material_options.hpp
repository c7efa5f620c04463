#pragma once
// The material options shared by every subcommand that needs a material.
#include <CLI/CLI.hpp>
#include <optional>
#include <string>

#include "model/material.hpp"

namespace dustdem::app {

struct MaterialOptions {
  std::string name = "ice";
  std::optional<double> gamma, young, poisson, density, radius, xi_crit;
  std::string twist = "half-shear";
  bool exact_tc = false;

  void add_to(CLI::App& cmd, bool name_positional);
  // Preset (or "custom") with the overrides applied; throws std::invalid_argument.
  Material resolve() const;
};

}  // namespace dustdem::app
