#include "dem/engine/checkpoint.hpp"

#include <cstring>
#include <fstream>

#include <fmt/format.h>
#include <zlib.h>

#include "util/atomic_file.hpp"
#include "util/error.hpp"

namespace bionicwear::dem {
namespace {

constexpr char kCheckpointMagic[8] = {'B', 'W', 'S', 'I', 'M', 'C', 'K', 'P'};
constexpr size_t kCheckpointHeader = 40;
/// Limit: a checkpoint file is read whole into memory; at most 8 GiB
/// (about 1.5e7 particles at ~560 bytes each).
constexpr uint64_t kMaxCheckpointBytes = uint64_t(8) << 30;

uint32_t crc32_of(const char* data, size_t n) {
  return static_cast<uint32_t>(crc32_z(crc32_z(0L, Z_NULL, 0), reinterpret_cast<const Bytef*>(data), n));
}
std::string checkpoint_bytes(const std::string& payload, uint64_t input_hash) {
  std::string h(kCheckpointHeader, '\0');
  auto at = [&](size_t off, const auto& v) { std::memcpy(h.data() + off, &v, sizeof(v)); };
  std::memcpy(h.data(), kCheckpointMagic, 8);
  at(8, kCheckpointVersion);
  at(16, input_hash);
  at(24, static_cast<uint64_t>(payload.size()));
  at(32, crc32_of(payload.data(), payload.size()));
  at(36, crc32_of(h.data(), 36));
  return h + payload;
}

}  // namespace

void write_checkpoint_file(const std::filesystem::path& file, const std::string& payload, uint64_t input_hash) {
  const std::string bytes = checkpoint_bytes(payload, input_hash);
  AtomicFile f(file, true);
  f.stream().write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  f.commit();
}

std::string read_checkpoint_file(const std::filesystem::path& ck, uint64_t input_hash,
                                 const std::string& input_name) {
  const std::string key = "--restart";
  auto bad = [&](const std::string& why) {
    return bad_value(key, ck.string(), why + " (rule: a checkpoint is restarted only intact, by the scenario that "
                                             "wrote it, with this format version)");
  };
  std::error_code ec;
  const auto st = std::filesystem::status(ck, ec);
  if (ec || !std::filesystem::exists(st))
    throw bad_value(key, ck.parent_path().string(), "no checkpoint.bin in this folder (nothing to restart)");
  if (!std::filesystem::is_regular_file(st)) throw bad_value(key, ck.string(), "checkpoint.bin is not a regular file");
  const uint64_t size = std::filesystem::file_size(ck, ec);
  if (ec) throw bad_value(key, ck.string(), "cannot read the checkpoint: " + ec.message());
  if (size > kMaxCheckpointBytes)
    throw bad_value(key, ck.string(), fmt::format("checkpoint of {} bytes is above the limit of {} bytes (8 GiB)",
                                                  size, kMaxCheckpointBytes));
  if (size < kCheckpointHeader)
    throw bad(fmt::format("truncated checkpoint: {} bytes, shorter than its {}-byte header", size, kCheckpointHeader));
  std::ifstream in(ck, std::ios::binary);
  std::string bytes(static_cast<size_t>(size), '\0');
  in.read(bytes.data(), static_cast<std::streamsize>(size));
  if (!in) throw bad_value(key, ck.string(), "cannot read the checkpoint");
  auto field = [&](size_t off, auto v) {
    std::memcpy(&v, bytes.data() + off, sizeof(v));
    return v;
  };
  if (std::memcmp(bytes.data(), kCheckpointMagic, 8) != 0)
    throw bad("not a bionicwear simulate checkpoint (bad magic; written by another program or an older version?)");
  const uint32_t header_crc = field(36, uint32_t{});
  if (header_crc != crc32_of(bytes.data(), 36))
    throw bad(fmt::format("corrupt checkpoint header (CRC-32 {:08x} stored, {:08x} computed)", header_crc,
                          crc32_of(bytes.data(), 36)));
  const uint32_t version = field(8, uint32_t{});
  if (version != kCheckpointVersion)
    throw bad(fmt::format("checkpoint format version {}, this build reads version {}", version, kCheckpointVersion));
  const uint64_t psize = field(24, uint64_t{});
  if (psize != size - kCheckpointHeader)
    throw bad(fmt::format("{} checkpoint: the header announces {} payload bytes, the file holds {}",
                          psize > size - kCheckpointHeader ? "truncated" : "corrupt", psize, size - kCheckpointHeader));
  const uint32_t pcrc = field(32, uint32_t{});
  const uint32_t got = crc32_of(bytes.data() + kCheckpointHeader, bytes.size() - kCheckpointHeader);
  if (pcrc != got) throw bad(fmt::format("corrupt checkpoint payload (CRC-32 {:08x} stored, {:08x} computed)", pcrc, got));
  const uint64_t hs = field(16, uint64_t{});
  if (hs != input_hash)
    throw bad_value(key, ck.string(),
                    fmt::format("the checkpoint was written by another scenario (hash {:016x}; {} now hashes to "
                                "{:016x}): the scenario changed since the checkpoint (rule: restart with the scenario "
                                "that wrote it, or run from the start into a new folder)",
                                hs, input_name, input_hash));
  return bytes.substr(kCheckpointHeader);
}

}  // namespace bionicwear::dem
