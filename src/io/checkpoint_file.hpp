#pragma once
// Checkpoints (HDF5), schema "dustdem-checkpoint" version 2: the whole EngineState in storage
// order (particles with their ids, contact slots with every spring state and the pair ids,
// per-slot force outputs, Verlet candidates, box time and step), the block averager's
// partial sums, the output schedule, the resolved configuration (JSON) and an FNV-1a
// checksum over every dataset and the configuration.
#include <cstdint>
#include <stdexcept>
#include <string>

#include "run/block_averager.hpp"
#include "run/simulation.hpp"

namespace dustdem {

// 2: the peculiar kinetic energy joined the scalars, kinetic_pressure.csv the progress (PHYSICS §7).
inline constexpr std::int64_t kCheckpointSchemaVersion = 2;

struct CheckpointData {
  EngineState engine;
  BlockSums block;
  std::int64_t next_snapshot = 0;     // index into the snapshot φ list
  std::int64_t timeseries_bytes = 0;  // length of timeseries.csv when the checkpoint was taken
  std::int64_t kinetic_bytes = 0;     // length of kinetic_pressure.csv
  std::string config_json;
  std::string program_version;
};

// A well-formed checkpoint of another schema version: not corrupt, just not ours to read.
struct CheckpointSchemaError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

// Written atomically (temporary name, fsync, rename).
void write_checkpoint(const std::string& path, const CheckpointData& data);
// Throws std::runtime_error naming the file for a foreign, truncated or corrupt file, and
// CheckpointSchemaError for another schema version.
CheckpointData read_checkpoint(const std::string& path);

}  // namespace dustdem
