// The design rules a chute study enforces: the base design states the
// SPEC §2 texture rules (design::texture_rules), the study file only adds
// or tightens rules.  Every shipped optimisation study enforces the rules
// its file listed when it restated the design's, in the same order.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <toml++/toml.h>

#include "optimize/study.hpp"
#include "studies/chute_objective.hpp"
#include "util/error.hpp"
#include "helpers.hpp"

using namespace bionicwear;
using namespace bionicwear::opt;

namespace {

/// The shipped study `name` with `from` replaced by `to` (when given), parsed.
Study shipped(const std::string& name, const std::string& from = {}, const std::string& to = {}) {
  studies::register_chute_objectives();
  return test::shipped_study(name, from, to);
}

/// The rules as "coefficients | constant" lines, comparable across texts.
std::vector<std::string> canonical(const std::vector<LinearRule>& rules) {
  std::vector<std::string> out;
  for (const auto& r : rules) {
    std::string s;
    for (const auto& [n, c] : r.coef)
      if (c != 0) s += n + ":" + std::to_string(c) + " ";
    out.push_back(s + "| " + std::to_string(r.constant));
  }
  return out;
}

std::vector<LinearRule> parsed(const Study& s, const std::vector<std::string>& texts) {
  std::vector<LinearRule> out;
  for (const auto& t : texts) out.push_back(parse_linear_rule(t, s.variable_names(), "expected"));
  return out;
}

}  // namespace

// The rules each shipped study enforced when its file restated the design's
// rules: the design's rules and the file's own give the same list.
TEST(StudyRules, ShippedStudiesEnforceTheRulesTheyListedBefore) {
  const std::vector<std::string> abrasive{"a0 >= b0", "b0 <= 3", "c0 >= 2*a0 + 1", "d0 >= 2*b0 + 1"};
  for (const char* name : {"opt_abrasive.toml", "opt_abrasive_mo.toml", "opt_abrasive_nsga2.toml",
                           "opt_abrasive_wide.toml"}) {
    const Study s = shipped(name);
    EXPECT_EQ(canonical(s.rules), canonical(parsed(s, abrasive))) << name;
    EXPECT_EQ(s.rules[0].text, "a0 >= b0") << name;
    EXPECT_NE(s.rules[0].name.find("particles can pass"), std::string::npos) << name;
    EXPECT_EQ(s.rules[1].text, "b0 <= 3") << name;  // convex height b0 <= d50 = 3 mm
  }
  const Study e = shipped("opt_erosive.toml");
  EXPECT_EQ(canonical(e.rules), canonical(parsed(e, {"j0 >= 2", "h0 >= i0 + 8"})));
}

// A study that lists no rules of its own still enforces the design's: the
// life study listed only a0 >= b0 and gets the other SPEC §2 rules over a0
// and b0 too (with c0 = 40 mm and d0 = 30 mm of the base design fixed).
TEST(StudyRules, DesignRulesApplyWithoutTheStudyListingThem) {
  const Study s = shipped("opt_abrasive_life.toml");
  EXPECT_EQ(canonical(s.rules), canonical(parsed(s, {"a0 >= b0", "b0 <= 3", "40 > 2*a0", "30 > 2*b0"})));
  const Study bare = shipped("opt_abrasive.toml", "design_rules = [\"c0 >= 2*a0 + 1\", \"d0 >= 2*b0 + 1\"]", "");
  EXPECT_EQ(canonical(bare.rules), canonical(parsed(bare, {"a0 >= b0", "b0 <= 3", "c0 > 2*a0", "d0 > 2*b0"})));
  for (const auto& r : bare.rules) EXPECT_NE(r.name, r.text) << r.text;  // each named by the design
}

// A study rule looser than the design's is refused naming both; a rule the
// design does not state is added after the design's.
TEST(StudyRules, LooserRulesAreRefusedOthersAdded) {
  try {
    (void)shipped("opt_abrasive.toml", "\"c0 >= 2*a0 + 1\"", "\"c0 >= 2*a0 - 1\"");
    FAIL() << "a looser rule was accepted";
  } catch (const InputError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("constraints.design_rules[0]"), std::string::npos) << m;
    EXPECT_NE(m.find("c0 >= 2*a0 - 1"), std::string::npos) << m;
    EXPECT_NE(m.find("looser than the design rule \"c0 > 2*a0\""), std::string::npos) << m;
  }
  const Study s = shipped("opt_abrasive.toml", "\"d0 >= 2*b0 + 1\"", "\"d0 >= 2*b0 + 1\", \"c0 + d0 <= 90\"");
  ASSERT_EQ(s.rules.size(), 5u);
  EXPECT_EQ(s.rules[4].text, "c0 + d0 <= 90");
}
