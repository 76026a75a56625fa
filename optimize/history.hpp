#pragma once
// Evaluation cache and append-only history (DIR/history.jsonl).
//
// One JSON line per finished evaluation, appended with fsync
// (append_line_durable), so a killed run started again with the same DIR
// reads every finished evaluation back and repeats none of them.  The
// cache key is (evaluator key = objective + fidelity + options + version,
// snapped design point, seed, replicate); the baseline has its own keys.
#include <condition_variable>
#include <cstdint>
#include <deque>
#include <exception>
#include <filesystem>
#include <mutex>
#include <thread>
#include <string>
#include <unordered_map>
#include <vector>

#include "optimize/evaluator.hpp"

namespace bionicwear::opt {

/// One unit of work for the farm: a candidate (or the baseline) under one
/// seed/replicate.
struct Task {
  DesignPoint c;
  std::uint64_t seed = 0;
  int replicate = 0;
  bool baseline = false;
  std::string key;  ///< cache_key(); filled in by make_task()
};

/// "HASH|a0=3|b0=2|s=SEED|r=REP" (HASH: 64-bit FNV-1a of the evaluator key,
/// hex); values printed with 12 significant digits.
std::string cache_key(const std::string& evaluator_key, const Task& t);
Task make_task(const std::string& evaluator_key, DesignPoint c, std::uint64_t seed, int replicate, bool baseline = false);

struct Record {
  Task task;
  Evaluation eval;
  int rank = 0;             ///< MPI rank that evaluated it
  std::int64_t index = 0;   ///< order of completion in this history
  int attempts = 1;         ///< > 1 when a failure was re-queued
};

nlohmann::json to_json(const Record& r);
Record record_from_json(const nlohmann::json& j);

class History {
 public:
  /// Loads `file` if it exists (empty path: memory only).  A torn last
  /// line (run killed mid-write) is cut off the file and counted in
  /// repaired_lines(); a corrupt line elsewhere is an error.
  explicit History(std::filesystem::path file = {});
  ~History();  ///< flush()es
  History(const History&) = delete;
  History& operator=(const History&) = delete;
  /// Finished evaluation for `key`, or nullptr.
  const Record* find(const std::string& key) const;
  /// Caches at once and appends the line durably (append_line_durable,
  /// fsync) on a writer thread, so the fsync overlaps the next evaluation.
  void append(Record r);
  /// Waits until every appended line is on disk; rethrows a write error.
  void flush();
  const std::vector<Record>& records() const { return records_; }
  int repaired_lines() const { return repaired_; }
  std::size_t loaded() const { return loaded_; }
  const std::filesystem::path& file() const { return file_; }

 private:
  std::filesystem::path file_;
  std::vector<Record> records_;
  std::unordered_map<std::string, std::size_t> by_key_;
  int repaired_ = 0;
  std::size_t loaded_ = 0;
  // writer thread
  std::mutex m_;
  std::condition_variable cv_;
  std::deque<std::string> pending_;
  bool writing_ = false, quit_ = false;
  std::exception_ptr write_error_;
  std::thread writer_;
  void writer_loop();
};

}  // namespace bionicwear::opt
