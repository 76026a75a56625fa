#pragma once
// Binary state files (checkpoints, the life study's epoch state): native
// endianness, values and length-prefixed arrays.  Readers work on an
// in-memory stream and check every count against the bytes left before
// allocating, so a corrupt or truncated file is an InputError naming
// `what`, never a crash.
#include <cstdint>
#include <istream>
#include <ostream>
#include <string>
#include <vector>

#include <fmt/format.h>

#include "util/error.hpp"

namespace bionicwear::dem::bin {

template <typename T>
void put(std::ostream& o, const T& v) {
  o.write(reinterpret_cast<const char*>(&v), sizeof(T));
}
template <typename T>
void putv(std::ostream& o, const std::vector<T>& v) {
  put<std::uint64_t>(o, v.size());
  o.write(reinterpret_cast<const char*>(v.data()), static_cast<std::streamsize>(v.size() * sizeof(T)));
}
inline void put_str(std::ostream& o, const std::string& s) {
  put<std::uint64_t>(o, s.size());
  o.write(s.data(), static_cast<std::streamsize>(s.size()));
}

template <typename T>
void get(std::istream& in, T& v, const char* what = "checkpoint") {
  in.read(reinterpret_cast<char*>(&v), sizeof(T));
  if (!in) throw InputError(fmt::format("{}: truncated file", what));
}
/// Bytes left in `in` (an in-memory stream).
inline std::uint64_t bytes_left(std::istream& in) {
  const auto here = in.tellg();
  if (here < 0) return 0;
  in.seekg(0, std::ios::end);
  const auto end = in.tellg();
  in.seekg(here);
  return end > here ? static_cast<std::uint64_t>(end - here) : 0;
}
/// InputError unless `n` elements of `elem` bytes fit in what is left.
inline void check_count(std::istream& in, std::uint64_t n, std::size_t elem, const char* what,
                        const char* file = "checkpoint") {
  const std::uint64_t left = bytes_left(in);
  if (n > left / elem)
    throw InputError(fmt::format("{}: corrupt {} count {} (the {} bytes left hold at most {})", file, what, n, left,
                                 left / elem));
}
template <typename T>
void getv(std::istream& in, std::vector<T>& v, const char* what = "array", const char* file = "checkpoint") {
  std::uint64_t n = 0;
  get(in, n, file);
  check_count(in, n, sizeof(T), what, file);
  v.resize(n);
  in.read(reinterpret_cast<char*>(v.data()), static_cast<std::streamsize>(n * sizeof(T)));
  if (!in) throw InputError(fmt::format("{}: truncated file", file));
}
inline std::string get_str(std::istream& in, const char* file = "checkpoint") {
  std::uint64_t n = 0;
  get(in, n, file);
  check_count(in, n, 1, "string length", file);
  std::string s(n, '\0');
  in.read(s.data(), static_cast<std::streamsize>(n));
  if (!in) throw InputError(fmt::format("{}: truncated file", file));
  return s;
}

}  // namespace bionicwear::dem::bin
