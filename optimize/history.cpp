#include "optimize/history.hpp"

#include <unistd.h>

#include <cmath>
#include <fstream>
#include <sstream>

#include <fmt/format.h>

#include "util/atomic_file.hpp"
#include "util/error.hpp"

namespace bionicwear::opt {

std::string cache_key(const std::string& evaluator_key, const Task& t) {
  std::uint64_t h = 1469598103934665603ULL;
  for (unsigned char ch : evaluator_key) h = (h ^ ch) * 1099511628211ULL;
  std::string k = fmt::format("{:016x}", h);
  if (t.baseline) {
    k += "|baseline";
  } else {
    for (const auto& [n, v] : t.c.x) k += fmt::format("|{}={:.12g}", n, v);
  }
  k += fmt::format("|s={}|r={}", t.seed, t.replicate);
  return k;
}

Task make_task(const std::string& evaluator_key, DesignPoint c, std::uint64_t seed, int replicate, bool baseline) {
  Task t;
  t.c = std::move(c);
  t.seed = seed;
  t.replicate = replicate;
  t.baseline = baseline;
  t.key = cache_key(evaluator_key, t);
  return t;
}

nlohmann::json to_json(const Record& r) {
  nlohmann::json j;
  j["v"] = 1;
  j["key"] = r.task.key;
  j["index"] = r.index;
  j["kind"] = r.task.baseline ? "baseline" : "candidate";
  j["x"] = r.task.c.x;
  j["seed"] = r.task.seed;
  j["replicate"] = r.task.replicate;
  j["rank"] = r.rank;
  j["attempts"] = r.attempts;
  j["eval"] = to_json(r.eval);
  return j;
}

Record record_from_json(const nlohmann::json& j) {
  Record r;
  r.task.key = j.at("key").get<std::string>();
  r.index = j.value("index", std::int64_t{0});
  r.task.baseline = j.value("kind", std::string()) == "baseline";
  r.task.c.x = j.at("x").get<std::map<std::string, double>>();
  r.task.seed = j.value("seed", std::uint64_t{0});
  r.task.replicate = j.value("replicate", 0);
  r.rank = j.value("rank", 0);
  r.attempts = j.value("attempts", 1);
  r.eval = evaluation_from_json(j.at("eval"));
  return r;
}

namespace {
/// A record read back from `file`:`line`; InputError naming both when the
/// record lacks a field, has one of the wrong type, or says ok without a
/// finite objective (it would pass for a feasible point).
Record checked_record(const nlohmann::json& j, const std::filesystem::path& file, int line) {
  Record r;
  try {
    r = record_from_json(j);
  } catch (const nlohmann::json::exception& e) {
    throw InputError(fmt::format("{}:{}: history record with missing or mistyped fields ({}); remove the line to "
                                 "resume",
                                 file.string(), line, e.what()));
  }
  if (r.eval.ok && !std::isfinite(r.eval.objective))
    throw InputError(fmt::format("{}:{}: history record says ok but its objective is {} (rule: an ok evaluation has a "
                                 "finite objective); remove the line to resume",
                                 file.string(), line, j.at("eval").contains("objective") ? j["eval"]["objective"].dump()
                                                                                          : "missing"));
  return r;
}
}  // namespace

History::History(std::filesystem::path file) : file_(std::move(file)) {
  if (file_.empty() || !std::filesystem::exists(file_)) return;
  std::ifstream in(file_, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  const std::string all = ss.str();
  std::size_t pos = 0, good_end = 0;
  int line_no = 0;
  while (pos < all.size()) {
    const std::size_t nl = all.find('\n', pos);
    ++line_no;
    const bool torn = (nl == std::string::npos);
    const std::string line = all.substr(pos, torn ? std::string::npos : nl - pos);
    if (!line.empty()) {
      nlohmann::json j = nlohmann::json::parse(line, nullptr, false);
      if (j.is_discarded() || !j.is_object() || !j.contains("key")) {
        if (torn) {
          ++repaired_;
          break;
        }
        throw InputError(fmt::format("{}:{}: corrupt history line (not one JSON record); remove it to resume",
                                             file_.string(), line_no));
      }
      if (torn) {
        // A complete record without its newline: keep it and end the line.
        Record r = checked_record(j, file_, line_no);
        by_key_[r.task.key] = records_.size();
        records_.push_back(std::move(r));
        std::ofstream(file_, std::ios::app) << '\n';
        good_end = all.size() + 1;
        break;
      }
      Record r = checked_record(j, file_, line_no);
      by_key_[r.task.key] = records_.size();
      records_.push_back(std::move(r));
    }
    good_end = nl + 1;
    pos = nl + 1;
  }
  if (repaired_ > 0) {
    if (::truncate(file_.c_str(), static_cast<off_t>(good_end)) != 0)
      throw std::runtime_error("cannot repair torn history " + file_.string());
  }
  loaded_ = records_.size();
}

const Record* History::find(const std::string& key) const {
  auto it = by_key_.find(key);
  return it == by_key_.end() ? nullptr : &records_[it->second];
}

void History::append(Record r) {
  r.index = static_cast<std::int64_t>(records_.size());
  if (!file_.empty()) {
    std::string line = to_json(r).dump();
    std::lock_guard lock(m_);
    if (write_error_) std::rethrow_exception(write_error_);
    if (!writer_.joinable()) writer_ = std::thread([this] { writer_loop(); });
    pending_.push_back(std::move(line));
    cv_.notify_all();
  }
  by_key_[r.task.key] = records_.size();
  records_.push_back(std::move(r));
}

void History::writer_loop() {
  std::unique_lock lock(m_);
  for (;;) {
    cv_.wait(lock, [&] { return quit_ || !pending_.empty(); });
    if (pending_.empty() && quit_) return;
    std::string line = std::move(pending_.front());
    pending_.pop_front();
    writing_ = true;
    lock.unlock();
    try {
      append_line_durable(file_, line);
    } catch (...) {
      lock.lock();
      write_error_ = std::current_exception();
      writing_ = false;
      cv_.notify_all();
      continue;
    }
    lock.lock();
    writing_ = false;
    cv_.notify_all();
  }
}

void History::flush() {
  std::unique_lock lock(m_);
  cv_.wait(lock, [&] { return pending_.empty() && !writing_; });
  if (write_error_) std::rethrow_exception(write_error_);
}

History::~History() {
  {
    std::unique_lock lock(m_);
    cv_.wait(lock, [&] { return pending_.empty() && !writing_; });
    quit_ = true;
    cv_.notify_all();
  }
  if (writer_.joinable()) writer_.join();
}

}  // namespace bionicwear::opt
