#include "util/output_dir.hpp"

#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include <cerrno>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <sstream>

#include <fmt/format.h>

#include "util/atomic_file.hpp"
#include "util/error.hpp"

namespace bionicwear {
namespace fs = std::filesystem;

namespace {
constexpr const char* kLock = ".bionicwear.lock";
constexpr const char* kOwner = ".bionicwear.owner";

std::string kind_of(const fs::file_status& s) {
  switch (s.type()) {
    case fs::file_type::regular: return "a file";
    case fs::file_type::directory: return "a folder";
    case fs::file_type::block: return "a block device";
    case fs::file_type::character: return "a character device";
    case fs::file_type::fifo: return "a FIFO";
    case fs::file_type::socket: return "a socket";
    default: return "not a regular file";
  }
}

std::string read_small(const fs::path& p) {
  std::ifstream in(p);
  std::ostringstream s;
  s << in.rdbuf();
  std::string t = s.str();
  while (!t.empty() && (t.back() == '\n' || t.back() == '\r')) t.pop_back();
  return t;
}

bool holds_results(const fs::path& dir) {
  for (const auto& e : fs::directory_iterator(dir)) {
    const std::string n = e.path().filename().string();
    if (n != kLock) return true;
  }
  return false;
}
}  // namespace

void require_writable_target(const fs::path& path, const std::string& key) {
  std::error_code ec;
  const auto st = fs::status(path, ec);
  if (ec || !fs::exists(st)) return;  // a new path
  if (!fs::is_regular_file(st))
    throw InputError(fmt::format("{} = {}: is {}; refusing to write over it (rule: an output must be a regular file "
                                 "or a new path)",
                                 key, path.string(), kind_of(st)));
}

std::string short_hash(const std::string& text) {
  std::uint64_t h = 1469598103934665603ull;
  for (unsigned char c : text) {
    h ^= c;
    h *= 1099511628211ull;
  }
  return fmt::format("{:016x}", h);
}

OutputDir::OutputDir(fs::path dir, const OutputClaim& claim) : dir_(std::move(dir)) {
  const std::string& opt = claim.option;
  std::error_code ec;
  const auto st = fs::status(dir_, ec);
  if (fs::exists(st) && !fs::is_directory(st))
    throw InputError(fmt::format("{} = {}: is {}, not a folder (rule: the output of `{}` is a folder)", opt,
                                 dir_.string(), kind_of(st), claim.command));
  fs::create_directories(dir_, ec);
  if (ec)
    throw InputError(fmt::format("{} = {}: cannot create the output folder: {}", opt, dir_.string(), ec.message()));
  lock_ = dir_ / kLock;
  created_lock_ = !fs::exists(lock_);
  lock_fd_ = ::open(lock_.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
  if (lock_fd_ < 0)
    throw InputError(fmt::format("{} = {}: cannot write in the output folder: {}", opt, dir_.string(),
                                 std::strerror(errno)));
  if (::flock(lock_fd_, LOCK_EX | LOCK_NB) != 0) {
    ::close(lock_fd_);
    lock_fd_ = -1;
    created_lock_ = false;
    throw InputError(fmt::format("{} = {}: another run is writing to this folder (rule: an output folder holds one "
                                 "run at a time)",
                                 opt, dir_.string()));
  }
  const std::string mine = claim.command + " " + claim.identity;
  const fs::path owner = dir_ / kOwner;
  const bool has_owner = fs::exists(owner);
  const std::string theirs = has_owner ? read_small(owner) : std::string();
  if (holds_results(dir_)) {
    const bool same = has_owner && theirs == mine;
    if (same && claim.resume) {
      resumed_ = true;
    } else if (!claim.force) {
      release();
      const std::string what = !has_owner ? "files that no bionicwear run of this version wrote"
                               : same     ? "the results of this same run (`" + claim.command + "` does not resume)"
                                          : "the results of `" + theirs + "`";
      throw InputError(fmt::format("{} = {}: the folder holds {} (rule: an output folder holds one run; pass --force "
                                   "to clear it, or choose another folder)",
                                   opt, dir_.string(), what));
    } else {
      for (const auto& e : fs::directory_iterator(dir_))
        if (e.path().filename() != kLock) fs::remove_all(e.path());
    }
  }
  if (!resumed_) write_file_atomic(owner, mine + "\n");
}

OutputDir::OutputDir(OutputDir&& o) noexcept
    : dir_(std::move(o.dir_)), lock_(std::move(o.lock_)), lock_fd_(o.lock_fd_), created_lock_(o.created_lock_),
      resumed_(o.resumed_) {
  o.lock_fd_ = -1;
  o.created_lock_ = false;
}

void OutputDir::release() noexcept {
  if (lock_fd_ < 0) return;
  // A lock file this run created goes while it is still held, so a folder
  // is left as the run found it or with its results only.
  if (created_lock_) ::unlink(lock_.c_str());
  ::close(lock_fd_);
  lock_fd_ = -1;
}

OutputDir::~OutputDir() { release(); }

}  // namespace bionicwear
