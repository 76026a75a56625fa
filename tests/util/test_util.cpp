#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>

#include "util/atomic_file.hpp"
#include "util/error.hpp"
#include "util/metadata.hpp"
#include "util/params.hpp"

using namespace bionicwear;
namespace fs = std::filesystem;

TEST(Params, ParsesStrictNumbers) {
  EXPECT_DOUBLE_EQ(parse_number("x", "1.5e-3"), 1.5e-3);
  EXPECT_THROW(parse_number("x", "1.5mm"), InputError);
  EXPECT_THROW(parse_number("x", ""), InputError);
  EXPECT_THROW(parse_number("x", "nan"), InputError);
  try {
    parse_number("radius", "abc");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("radius"), std::string::npos);
    EXPECT_NE(std::string(e.what()).find("abc"), std::string::npos);
  }
}

TEST(Params, KeyValues) {
  auto kv = parse_key_values({"a=1", "b=x=y"});
  EXPECT_EQ(kv.at("a"), "1");
  EXPECT_EQ(kv.at("b"), "x=y");
  EXPECT_THROW(parse_key_values({"a"}), InputError);
  EXPECT_THROW(parse_key_values({"=1"}), InputError);
  EXPECT_THROW(parse_key_values({"a=1", "a=2"}), InputError);
}

TEST(AtomicFile, WritesWholeFileOrNothing) {
  const fs::path dir = fs::temp_directory_path() / "bw_atomic_test";
  fs::remove_all(dir);
  const fs::path p = dir / "sub" / "out.txt";
  write_file_atomic(p, "hello");
  std::ifstream in(p);
  std::stringstream ss;
  ss << in.rdbuf();
  EXPECT_EQ(ss.str(), "hello");
  {
    AtomicFile f(dir / "never.txt");
    f.stream() << "partial";
  }  // destroyed without commit
  EXPECT_FALSE(fs::exists(dir / "never.txt"));
  for (auto& e : fs::directory_iterator(dir)) EXPECT_EQ(e.path().string().find(".tmp."), std::string::npos);
  append_line_durable(dir / "log.jsonl", "{\"a\":1}");
  append_line_durable(dir / "log.jsonl", "{\"a\":2}");
  std::ifstream log(dir / "log.jsonl");
  std::string l1, l2;
  std::getline(log, l1);
  std::getline(log, l2);
  EXPECT_EQ(l1, "{\"a\":1}");
  EXPECT_EQ(l2, "{\"a\":2}");
  fs::remove_all(dir);
}

TEST(Provenance, ModelHashIsStampedIntoMetadataAndCacheVersion) {
  const nlohmann::json m = run_metadata();
  const std::string model = m.at("model").get<std::string>();
  ASSERT_EQ(model.size(), 12u);
  EXPECT_EQ(model.find_first_not_of("0123456789abcdef"), std::string::npos) << model;
  EXPECT_EQ(model_version(), m.at("version").get<std::string>() + "+" + model);
  EXPECT_NE(version_string().find("model " + model), std::string::npos) << version_string();
  EXPECT_FALSE(m.at("git").get<std::string>().empty());
}
