#include <gtest/gtest.h>

#include <filesystem>
#include <functional>
#include <fstream>
#include <sstream>

#include "util/atomic_file.hpp"
#include "util/error.hpp"
#include "util/metadata.hpp"
#include "util/params.hpp"
#include "util/toml_reader.hpp"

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

// ------------------------------------------------------------ TomlReader --
namespace {
std::string reader_error(const std::string& text, const std::function<void(TomlReader&)>& read) {
  const toml::table t = parse_toml_text(text, "in.toml");
  TomlReader r(&t, "in.toml");
  try {
    read(r);
    r.finish();
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}
}  // namespace

TEST(TomlReader, ReadsTypedValuesAndTracksKeys) {
  const toml::table t = parse_toml_text("a = 1.5\nn = 3\ns = \"x\"\nb = true\nv = [1, 2.5]\n[sub]\nk = 2\n"
                                        "[[list]]\nq = 1\n[[list]]\nq = 2\n",
                                        "in.toml");
  TomlReader r(&t, "in.toml");
  EXPECT_EQ(r.number("a", 0), 1.5);
  EXPECT_EQ(r.integer("n", 0), 3);
  EXPECT_EQ(r.string("s", ""), "x");
  EXPECT_TRUE(r.boolean("b", false));
  EXPECT_EQ(r.numbers("v", {}), (std::vector<double>{1, 2.5}));
  EXPECT_EQ(r.number("absent", 7.0), 7.0);
  TomlReader sub = r.table("sub");
  EXPECT_EQ(sub.path("k"), "sub.k");
  EXPECT_EQ(sub.number("k", 0), 2);
  sub.finish();
  auto list = r.tables("list");
  ASSERT_EQ(list.size(), 2u);
  EXPECT_EQ(list[1].path("q"), "list[1].q");
  EXPECT_NO_THROW(r.finish());
  EXPECT_FALSE(r.table("none").present());
}

TEST(TomlReader, OneErrorFormatNamesFileKeyValueRule) {
  EXPECT_EQ(reader_error("a = 1\nb = 2\n", [](TomlReader& r) { (void)r.number("a", 0); }),
            "in.toml: b = 2: unknown key (known here: a)");
  EXPECT_EQ(reader_error("a = \"x\"\n", [](TomlReader& r) { (void)r.number("a", 0); }),
            "in.toml: a = 'x': must be a number");
  EXPECT_EQ(reader_error("[w]\nomega = -1\n", [](TomlReader& r) { (void)r.table("w").number("omega", 0, NumberRange::positive("rad/s")); }),
            "in.toml: w.omega = -1: must be > 0 (rad/s)");
  EXPECT_EQ(reader_error("[[walls]]\n[[walls]]\n[walls.motion]\nomega = \"fast\"\n",
                         [](TomlReader& r) {
                           auto w = r.tables("walls");
                           (void)w[1].table("motion").number("omega", 0);
                         }),
            "in.toml: walls[1].motion.omega = 'fast': must be a number");
  EXPECT_EQ(reader_error("x = 1e-320\n", [](TomlReader& r) { (void)r.number("x", 0); }).rfind("in.toml: x = ", 0), 0u);
  EXPECT_NE(reader_error("x = 1e-320\n", [](TomlReader& r) { (void)r.number("x", 0); }).find("subnormal"),
            std::string::npos);
  EXPECT_EQ(reader_error("v = [1, \"a\"]\n", [](TomlReader& r) { (void)r.numbers("v", {}); }),
            "in.toml: v[1] = 'a': must be a number (an array of finite numbers)");
  EXPECT_EQ(reader_error("", [](TomlReader& r) { (void)r.required_number("d"); }), "in.toml: d = (missing): required number");
  EXPECT_EQ(reader_error("t = 1\n", [](TomlReader& r) { (void)r.table("t"); }), "in.toml: t = 1: must be a table ([t])");
  EXPECT_EQ(reader_error("k = 1\n", [](TomlReader& r) { r.expect_keys({"a"}); }),
            "in.toml: k = 1: unknown key (known here: a)");
}

TEST(TomlReader, SyntaxErrorsAndInFile) {
  try {
    (void)parse_toml_text("a = [\n", "bad.toml");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_EQ(std::string(e.what()).rfind("bad.toml:", 0), 0u) << e.what();
    EXPECT_NE(std::string(e.what()).find("TOML error"), std::string::npos) << e.what();
  }
  try {
    in_file("f.toml", [] { throw bad_value("k", 1, "must be 2"); });
    FAIL();
  } catch (const InputError& e) {
    EXPECT_STREQ(e.what(), "f.toml: k = 1: must be 2");
  }
  try {
    in_file("f.toml", [] { throw InputError("f.toml: k = 1: must be 2"); });
    FAIL();
  } catch (const InputError& e) {
    EXPECT_STREQ(e.what(), "f.toml: k = 1: must be 2");  // named once
  }
}

TEST(TomlReader, TypeAndRangeRulesOfEveryKind) {
  EXPECT_EQ(reader_error("n = 2.5\n", [](TomlReader& r) { (void)r.integer("n", 0); }),
            "in.toml: n = 2.5: must be an integer");
  EXPECT_EQ(reader_error("b = 1\n", [](TomlReader& r) { (void)r.boolean("b", false); }),
            "in.toml: b = 1: must be true or false");
  EXPECT_EQ(reader_error("s = 3\n", [](TomlReader& r) { (void)r.string("s", ""); }), "in.toml: s = 3: must be a string");
  EXPECT_EQ(reader_error("", [](TomlReader& r) { (void)r.required_table("sim"); }),
            "in.toml: sim = (missing): required table ([sim])");
  EXPECT_EQ(reader_error("f = 1\n", [](TomlReader& r) { (void)r.number("f", 0.5, NumberRange::half_open(0, 1)); }),
            "in.toml: f = 1: must lie in [0, 1)");
  EXPECT_EQ(reader_error("a = 90.5\n", [](TomlReader& r) { (void)r.number("a", 0, NumberRange::closed(0, 90, "deg")); }),
            "in.toml: a = 90.5: must lie in [0, 90] (deg)");
  EXPECT_EQ(reader_error("k = -1\n", [](TomlReader& r) { (void)r.number("k", 0, NumberRange::non_negative()); }),
            "in.toml: k = -1: must be >= 0");
  // A fallback outside the rule is the caller's own value: it is checked too.
  EXPECT_EQ(reader_error("", [](TomlReader& r) { (void)r.number("p", 0, NumberRange::open(0, 1)); }),
            "in.toml: p = 0: must lie in (0, 1)");
  // The keys read so far, lazily or up front, are the allowed list.
  EXPECT_EQ(reader_error("[t]\nx = 1\nzz = 2\n",
                         [](TomlReader& r) {
                           TomlReader t = r.table("t");
                           (void)t.number("x", 0);
                           (void)t.string("name", "");
                           t.finish();
                         }),
            "in.toml: t.zz = 2: unknown key (known here: name, x)");
}
