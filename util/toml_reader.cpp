#include "util/toml_reader.hpp"

#include <cmath>
#include <fstream>
#include <iterator>
#include <sstream>

namespace bionicwear {

InputError input_error(const std::string& file, const std::string& path, const std::string& value,
                       const std::string& rule) {
  const std::string what = fmt::format("{} = {}: {}", path, value, rule);
  return InputError(file.empty() ? what : file + ": " + what);
}

std::string toml_text(const toml::node* n) {
  if (!n) return "(missing)";
  if (n->is_table()) return "{...}";
  std::ostringstream o;
  o << toml::node_view<const toml::node>(n);
  std::string s = o.str();
  if (s.size() > 60) s = s.substr(0, 56) + " ...";
  return s;
}

toml::table parse_toml_text(std::string_view text, const std::string& source) {
  try {
    return toml::parse(text, source);
  } catch (const toml::parse_error& e) {
    const auto& b = e.source().begin;
    throw InputError(fmt::format("{}:{}:{}: TOML error: {}", source, b.line, b.column, e.description()));
  }
}

toml::table parse_toml_file(const std::filesystem::path& file) {
  std::ifstream f(file, std::ios::binary);
  if (!f) throw InputError(fmt::format("{}: cannot open the file", file.string()));
  const std::string text((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
  return parse_toml_text(text, file.string());
}

// --------------------------------------------------------------- NumberRange ----
bool NumberRange::contains(double v) const {
  const bool above = lo_open ? v > lo : v >= lo;
  const bool below = hi_open ? v < hi : v <= hi;
  return above && below;
}

std::string NumberRange::text() const {
  const std::string u = unit.empty() ? "" : " (" + unit + ")";
  if (std::isinf(hi)) return fmt::format("must be {} {}{}", lo_open ? ">" : ">=", lo, u);
  if (std::isinf(lo)) return fmt::format("must be {} {}{}", hi_open ? "<" : "<=", hi, u);
  return fmt::format("must lie in {}{}, {}{}{}", lo_open ? "(" : "[", lo, hi, hi_open ? ")" : "]", u);
}

// ---------------------------------------------------------- TomlReader ----
TomlReader::TomlReader(const toml::table* table, std::string file, std::string path)
    : table_(table), file_(std::move(file)), path_(std::move(path)) {}

std::string TomlReader::path(const std::string& key) const { return path_.empty() ? key : path_ + "." + key; }

bool TomlReader::has(const std::string& key) const { return table_ && table_->contains(key); }

const toml::node* TomlReader::get(const std::string& key) {
  seen_.insert(key);
  return table_ ? table_->get(key) : nullptr;
}

InputError TomlReader::error(const std::string& key, const std::string& value, const std::string& rule) const {
  return input_error(file_, path(key), value, rule);
}

InputError TomlReader::table_error(const std::string& value, const std::string& rule) const {
  return input_error(file_, path_, value, rule);
}

void TomlReader::expect_keys(std::initializer_list<const char*> keys) {
  seen_.insert(keys.begin(), keys.end());
  finish();
}

void TomlReader::finish() const {
  if (!table_) return;
  for (auto&& [k, v] : *table_) {
    const std::string key(k.str());
    if (seen_.count(key)) continue;
    std::string known;
    for (const auto& s : seen_) known += (known.empty() ? "" : ", ") + s;
    throw error(key, toml_text(&v), known.empty() ? "unknown key (this table takes no keys)"
                                                   : "unknown key (known here: " + known + ")");
  }
}

double TomlReader::checked_number(const std::string& key, const toml::node& n) const {
  const auto v = n.value<double>();
  if (!v || !(n.is_floating_point() || n.is_integer())) throw error(key, toml_text(&n), "must be a number");
  if (!std::isfinite(*v)) throw error_of(key, *v, "must be finite");
  // 1e-320 is finite but subnormal: no physical input is that small, and
  // its reciprocal overflows.
  if (*v != 0 && std::fabs(*v) < std::numeric_limits<double>::min())
    throw error_of(key, *v, "is subnormal (0 < |x| < 2.2e-308, below the smallest normal double): use 0 or a value of "
                            "magnitude >= 2.2e-308");
  return *v;
}

std::optional<double> TomlReader::number(const std::string& key) {
  const toml::node* n = get(key);
  if (!n) return std::nullopt;
  return checked_number(key, *n);
}

double TomlReader::number(const std::string& key, double fallback) { return number(key).value_or(fallback); }

double TomlReader::number(const std::string& key, double fallback, const NumberRange& rule) {
  const double v = number(key, fallback);
  require(rule.contains(v), key, v, rule.text());
  return v;
}

double TomlReader::required_number(const std::string& key) {
  const auto v = number(key);
  if (!v) throw error(key, "(missing)", "required number");
  return *v;
}

double TomlReader::required_number(const std::string& key, const NumberRange& rule) {
  const double v = required_number(key);
  require(rule.contains(v), key, v, rule.text());
  return v;
}

std::optional<std::int64_t> TomlReader::integer(const std::string& key) {
  const toml::node* n = get(key);
  if (!n) return std::nullopt;
  if (n->is_integer()) return *n->value<std::int64_t>();
  throw error(key, toml_text(n), "must be an integer");
}

std::int64_t TomlReader::integer(const std::string& key, std::int64_t fallback) {
  return integer(key).value_or(fallback);
}

std::string TomlReader::string(const std::string& key, const std::string& fallback) {
  const toml::node* n = get(key);
  if (!n) return fallback;
  if (n->is_string()) return *n->value<std::string>();
  throw error(key, toml_text(n), "must be a string");
}

std::string TomlReader::required_string(const std::string& key) {
  if (!has(key)) {
    mark(key);
    throw error(key, "(missing)", "required string");
  }
  return string(key, "");
}

bool TomlReader::boolean(const std::string& key, bool fallback) {
  const toml::node* n = get(key);
  if (!n) return fallback;
  if (n->is_boolean()) return *n->value<bool>();
  throw error(key, toml_text(n), "must be true or false");
}

std::vector<double> TomlReader::numbers(const std::string& key, const std::vector<double>& fallback) {
  const toml::node* n = get(key);
  if (!n) return fallback;
  const toml::array* a = n->as_array();
  if (!a) throw error(key, toml_text(n), "must be an array of numbers");
  std::vector<double> out;
  for (std::size_t i = 0; i < a->size(); ++i) {
    const toml::node& e = *a->get(i);
    if (!(e.is_floating_point() || e.is_integer()))
      throw error(fmt::format("{}[{}]", key, i), toml_text(&e), "must be a number (an array of finite numbers)");
    out.push_back(checked_number(fmt::format("{}[{}]", key, i), e));
  }
  return out;
}

std::vector<double> TomlReader::required_numbers(const std::string& key) {
  if (!has(key)) {
    mark(key);
    throw error(key, "(missing)", "required array of numbers");
  }
  return numbers(key, {});
}

std::vector<std::string> TomlReader::strings(const std::string& key, const std::vector<std::string>& fallback) {
  const toml::node* n = get(key);
  if (!n) return fallback;
  const toml::array* a = n->as_array();
  if (!a) throw error(key, toml_text(n), "must be an array of strings");
  std::vector<std::string> out;
  for (std::size_t i = 0; i < a->size(); ++i) {
    const toml::node& e = *a->get(i);
    if (!e.is_string()) throw error(fmt::format("{}[{}]", key, i), toml_text(&e), "must be a string");
    out.push_back(*e.value<std::string>());
  }
  return out;
}

TomlReader TomlReader::table(const std::string& key) {
  const toml::node* n = get(key);
  if (n && !n->is_table()) throw error(key, toml_text(n), "must be a table ([" + path(key) + "])");
  return TomlReader(n ? n->as_table() : nullptr, file_, path(key));
}

TomlReader TomlReader::required_table(const std::string& key) {
  if (!has(key)) {
    mark(key);
    throw error(key, "(missing)", "required table ([" + path(key) + "])");
  }
  return table(key);
}

std::vector<TomlReader> TomlReader::tables(const std::string& key) {
  std::vector<TomlReader> out;
  const toml::node* n = get(key);
  if (!n) return out;
  const toml::array* a = n->as_array();
  if (!a) throw error(key, toml_text(n), "must be an array of tables ([[" + path(key) + "]])");
  for (std::size_t i = 0; i < a->size(); ++i) {
    const std::string p = fmt::format("{}[{}]", path(key), i);
    const toml::node& e = *a->get(i);
    if (!e.is_table()) throw input_error(file_, p, toml_text(&e), "must be a table ([[" + path(key) + "]])");
    out.emplace_back(e.as_table(), file_, p);
  }
  return out;
}

}  // namespace bionicwear
