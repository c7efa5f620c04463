#pragma once
// Checkpoints (HDF5), schema "dustdem-checkpoint" version 3: every field of the engine state
// (src/state/engine_state.hpp) as its own dataset, written and read by name from the records'
// field tables — particles/<field>, contacts/<field>, slot_outputs/<field>, scalars/<name>,
// counters/<name>, sums/<name>, dissipation/<name>, block_sums/<name>, progress/<name>, plus
// particles/id, contacts/{index_a,index_b} (storage indices) and candidates [M,2] — with the resolved
// configuration (JSON) and an FNV-1a checksum over every dataset and the configuration.
// A missing or unexpected dataset is an error naming it.
#include <cstdint>
#include <stdexcept>
#include <string>

#include "state/block_sums.hpp"
#include "state/engine_state.hpp"

namespace dustdem {

// 2: the peculiar kinetic energy joined the scalars, kinetic_pressure.csv the progress (MODEL §7).
// 3: one dataset per field, read by name (was: column blocks read by position).
// 4: the contact pointers in the lab frame, contacts/pointer_* (were body-frame, body_*), and
//    no orientation per particle (particles/qw…qz are gone); a schema-3 file is still read,
//    its pointers turned into the lab frame with its orientations (MODEL §4.1).
inline constexpr std::int64_t kCheckpointSchemaVersion = 4;
inline constexpr std::int64_t kBodyPointerSchemaVersion = 3;

struct CheckpointData {
  EngineState engine;
  BlockSums block;
  std::int64_t next_snapshot = 0;     // index into the snapshot φ list
  std::int64_t timeseries_bytes = 0;  // length of timeseries.csv when the checkpoint was taken
  std::int64_t kinetic_bytes = 0;     // length of kinetic_pressure.csv
  std::string config_json;
  std::string program_version;
};

inline constexpr Field<CheckpointData, std::int64_t> kCheckpointProgressFields[] = {
    {"next_snapshot", "1", &CheckpointData::next_snapshot},
    {"timeseries_bytes", "B", &CheckpointData::timeseries_bytes},
    {"kinetic_bytes", "B", &CheckpointData::kinetic_bytes},
};

// A well-formed checkpoint of another schema version: not corrupt, just not ours to read.
struct CheckpointSchemaError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

// Written atomically (temporary name, fsync, rename).
void write_checkpoint(const std::string& path, const CheckpointData& data);
// Throws std::runtime_error naming the file (and the dataset) for a foreign, truncated or
// corrupt file, and CheckpointSchemaError for another schema version.
CheckpointData read_checkpoint(const std::string& path);

}  // namespace dustdem
