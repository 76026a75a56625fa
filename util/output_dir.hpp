#pragma once
// The rules of an output folder: it holds the results of one run.
//
//   * While a run is live the folder is locked (flock on `.bionicwear.lock`,
//     released by the kernel even when the process is killed): a second run
//     on the same folder is refused with exit 2.
//   * `.bionicwear.owner` names what the folder holds (the command and an
//     identity: the study's or scenario's name and hash).  A folder that
//     holds anything else — another study, another scenario, files not
//     written by bionicwear — is refused unless `force`, which clears it
//     first.  The same identity is resumed (`resume`) or, where the command
//     does not resume, refused unless `force`.
//   * The path must be a folder or a new path: a file, a device or a FIFO
//     is refused naming the path.
#include <filesystem>
#include <string>

namespace bionicwear {

struct OutputClaim {
  std::string command;   ///< "study", "optimize", "sweep", "simulate", ...
  std::string identity;  ///< what the folder holds, e.g. "s3_base fast 1a2b3c4d"
  bool force = false;    ///< clear a folder that holds something else
  bool resume = false;   ///< a folder with the same identity is continued
  std::string option = "-o";  ///< the option that named the folder (for messages)
};

/// Holds the lock of an output folder for its lifetime.
class OutputDir {
 public:
  /// Creates (or checks, clears or resumes) `dir` by the rules above and
  /// locks it.  Throws InputError naming the option, the path and the rule.
  OutputDir(std::filesystem::path dir, const OutputClaim& claim);
  OutputDir(const OutputDir&) = delete;
  OutputDir& operator=(const OutputDir&) = delete;
  OutputDir(OutputDir&& o) noexcept;
  ~OutputDir();
  const std::filesystem::path& path() const { return dir_; }
  /// True when the folder already held this identity's results.
  bool resumed() const { return resumed_; }

 private:
  void release() noexcept;
  std::filesystem::path dir_, lock_;
  int lock_fd_ = -1;
  bool created_lock_ = false;
  bool resumed_ = false;
};

/// Refuses to write onto anything but a regular file or a new path (a
/// device, a FIFO, a folder, a socket): throws InputError naming `key` and
/// the path.  Called by every writer before it opens its temporary file.
void require_writable_target(const std::filesystem::path& path, const std::string& key = "output");

/// A short stable hash (FNV-1a 64, hex) of `text`, for identities.
std::string short_hash(const std::string& text);

}  // namespace bionicwear
