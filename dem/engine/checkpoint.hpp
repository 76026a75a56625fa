#pragma once
// The checkpoint file of a DEM run: a fixed 40-byte header, then the
// payload (what the driver saved, then System::save):
//   [0, 8)   magic "BWSIMCKP"
//   [8, 12)  format version (kCheckpointVersion)
//   [12, 16) 0 (reserved)
//   [16, 24) hash of the run's input (what a checkpoint is tied to)
//   [24, 32) payload size in bytes
//   [32, 36) CRC-32 (zlib) of the payload
//   [36, 40) CRC-32 of bytes [0, 36)
// Native endianness.  Any mismatch is an InputError naming the reason.
#include <cstdint>
#include <filesystem>
#include <string>

namespace bionicwear::dem {

constexpr uint32_t kCheckpointVersion = 3;

/// Writes header + payload to `file` atomically.
void write_checkpoint_file(const std::filesystem::path& file, const std::string& payload, uint64_t input_hash);

/// Reads `file`, checks header, CRCs and `input_hash` (the hash of the input
/// named `input_name` now), returns the payload.  Errors name "--restart".
std::string read_checkpoint_file(const std::filesystem::path& file, uint64_t input_hash,
                                 const std::string& input_name);

}  // namespace bionicwear::dem
