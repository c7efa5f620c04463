#pragma once
// What a snapshot holds, read off the engine (the io/ writer gets plain data).
#include <string>

#include "engine/simulation.hpp"
#include "io/snapshot_file.hpp"

namespace dustdem {

SnapshotData snapshot_of(const Simulation& sim, const std::string& program_version);

}  // namespace dustdem
