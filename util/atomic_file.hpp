#pragma once
// Write-to-temp-then-rename, so a result file is either complete or absent.
#include <filesystem>
#include <fstream>
#include <string>
#include <string_view>

namespace bionicwear {

/// Writes `contents` to `path` atomically: `path.tmp.<pid>` is written,
/// flushed, fsync'ed and renamed over `path`.  Creates parent folders.
/// Throws std::runtime_error naming the path on failure.
void write_file_atomic(const std::filesystem::path& path, std::string_view contents);

/// Streaming variant: write to stream(), then commit().  If the object is
/// destroyed without commit() the temporary file is removed.
class AtomicFile {
 public:
  explicit AtomicFile(std::filesystem::path path, bool binary = false);
  AtomicFile(const AtomicFile&) = delete;
  AtomicFile& operator=(const AtomicFile&) = delete;
  ~AtomicFile();
  std::ofstream& stream() { return out_; }
  void commit();

 private:
  std::filesystem::path path_, tmp_;
  std::ofstream out_;
  bool committed_ = false;
};

/// Appends one line (a '\n' is added) to `path` and fsyncs it.  For
/// append-only logs such as optimisation histories.
void append_line_durable(const std::filesystem::path& path, std::string_view line);

}  // namespace bionicwear
