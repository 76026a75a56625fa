#pragma once
// One strict reader for every TOML input of the project (design, scenario,
// study and optimiser files).  A TomlReader wraps one table of one file:
// it reads typed values with range rules, hands out readers of nested
// tables and arrays of tables with their key path (walls[1].motion), and
// remembers which keys were read so that finish() rejects the rest.
//
// Every error it raises has one format, naming the file, the key path, the
// value and the rule:
//
//   FILE: KEY.PATH = VALUE: RULE
//   s.toml: walls[1].motion.omega = "fast": must be a number
//   d.toml: texture.a1 = 2.5: unknown key (known here: a0, b0, c0, ...)
//
// in_file() gives the same "FILE: " prefix to the errors a loader raises
// itself after reading (cross-key rules, limits).
#include <cstdint>
#include <filesystem>
#include <initializer_list>
#include <limits>
#include <optional>
#include <set>
#include <string>
#include <string_view>
#include <vector>

#include <fmt/format.h>
#include <toml++/toml.h>

#include "util/error.hpp"

namespace bionicwear {

/// "FILE: PATH = VALUE: RULE" ("PATH = VALUE: RULE" when file is empty).
InputError input_error(const std::string& file, const std::string& path, const std::string& value,
                       const std::string& rule);

/// A TOML node as short text for messages: strings quoted, arrays shown up
/// to about 60 characters, tables as {...}; "(missing)" for none.
std::string toml_text(const toml::node* n);

/// Parses TOML text; a syntax error is InputError "SOURCE:LINE:COLUMN: TOML
/// error: WHAT".
toml::table parse_toml_text(std::string_view text, const std::string& source);
/// Reads and parses a file (same error format; an unreadable file names it).
toml::table parse_toml_file(const std::filesystem::path& file);

/// Runs fn(); an InputError whose message does not start with "FILE:" is
/// raised again as "FILE: MESSAGE", so every error of one input names it.
template <class F>
auto in_file(const std::string& file, F&& fn) -> decltype(fn()) {
  try {
    return fn();
  } catch (const InputError& e) {
    const std::string_view m = e.what();
    if (file.empty() || m.substr(0, file.size() + 1) == file + ":") throw;
    throw InputError(file + ": " + std::string(m));
  }
}

/// A range rule for a number: lower and upper bounds, each open or closed
/// (infinite when absent), and the unit named in the message.
struct NumberRange {
  static constexpr double kInf = std::numeric_limits<double>::infinity();
  double lo = -kInf;
  double hi = kInf;
  bool lo_open = false, hi_open = false;
  std::string unit;  ///< e.g. "m", "s"; empty: none

  static NumberRange positive(std::string unit = "") { return {0.0, kInf, true, false, std::move(unit)}; }
  static NumberRange non_negative(std::string unit = "") { return {0.0, kInf, false, false, std::move(unit)}; }
  static NumberRange closed(double lo, double hi, std::string unit = "") { return {lo, hi, false, false, std::move(unit)}; }
  static NumberRange open(double lo, double hi, std::string unit = "") { return {lo, hi, true, true, std::move(unit)}; }
  static NumberRange half_open(double lo, double hi, std::string unit = "") { return {lo, hi, false, true, std::move(unit)}; }

  bool contains(double v) const;
  /// "must be > 0 (m)", "must lie in [0, 1)", ...
  std::string text() const;
};

class TomlReader {
 public:
  /// A reader over `table` (may be null: an absent optional table, every
  /// read gives its fallback) of `file`, at key path `path` ("" at the root).
  TomlReader(const toml::table* table, std::string file, std::string path = "");

  const std::string& file() const { return file_; }
  /// The full key path of `key` in this table: "walls[1].motion.omega".
  std::string path(const std::string& key) const;
  /// The key path of the table itself ("" at the root).
  const std::string& table_path() const { return path_; }
  const toml::table* table() const { return table_; }
  bool present() const { return table_ != nullptr; }
  /// True when the key is given (does not count as read).
  bool has(const std::string& key) const;
  /// The raw node of a key (null when absent); counts as read.
  const toml::node* get(const std::string& key);
  /// Counts a key as read without reading it (a key another part reads).
  void mark(const std::string& key) { seen_.insert(key); }
  /// Rejects at once every key not in `keys` (for a table whose keys are known
  /// up front: a typo is reported before any other rule); the keys count
  /// as read.
  void expect_keys(std::initializer_list<const char*> keys);

  /// A finite, non-subnormal number (integers accepted); nullopt if absent.
  std::optional<double> number(const std::string& key);
  double number(const std::string& key, double fallback);
  double number(const std::string& key, double fallback, const NumberRange& rule);
  double required_number(const std::string& key);
  double required_number(const std::string& key, const NumberRange& rule);
  std::optional<std::int64_t> integer(const std::string& key);
  std::int64_t integer(const std::string& key, std::int64_t fallback);
  std::string string(const std::string& key, const std::string& fallback);
  std::string required_string(const std::string& key);
  bool boolean(const std::string& key, bool fallback);
  /// An array of finite, non-subnormal numbers.
  std::vector<double> numbers(const std::string& key, const std::vector<double>& fallback);
  std::vector<double> required_numbers(const std::string& key);
  /// An array of strings.
  std::vector<std::string> strings(const std::string& key, const std::vector<std::string>& fallback);

  /// The sub-table `key` (a reader over no table when absent).
  TomlReader table(const std::string& key);
  TomlReader required_table(const std::string& key);
  /// The array of tables [[key]], each with its path "key[i]" (empty when absent).
  std::vector<TomlReader> tables(const std::string& key);

  /// Throws for the first key never read, listing the keys read here.
  void finish() const;

  /// The error for `key` in this table: "FILE: PATH = VALUE: RULE".
  InputError error(const std::string& key, const std::string& value, const std::string& rule) const;
  /// The error for this table itself (its path as the key).
  InputError table_error(const std::string& value, const std::string& rule) const;
  template <typename V>
  InputError error_of(const std::string& key, const V& value, const std::string& rule) const {
    return error(key, fmt::format("{}", value), rule);
  }
  /// Throws error_of(key, value, rule) unless ok.
  template <typename V>
  void require(bool ok, const std::string& key, const V& value, const std::string& rule) const {
    if (!ok) throw error_of(key, value, rule);
  }

 private:
  double checked_number(const std::string& key, const toml::node& n) const;

  const toml::table* table_;
  std::string file_, path_;
  std::set<std::string> seen_;
};

}  // namespace bionicwear
