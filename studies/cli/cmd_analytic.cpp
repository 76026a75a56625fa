// `bionicwear analytic` — the closed-form wear models of
// analytic/registry.hpp:
//   bionicwear analytic list [--json]
//   bionicwear analytic MODEL key=value ...   -> one JSON object on stdout
#include <cstdio>
#include <string>
#include <vector>

#include <fmt/format.h>

#include "analytic/registry.hpp"
#include "util/error.hpp"
#include "util/params.hpp"
#include "studies/cli/commands.hpp"

namespace bionicwear::cli {

namespace {

std::string wrap(const std::string& text, std::size_t width, const std::string& indent) {
  std::string out, line;
  std::size_t pos = 0;
  while (pos < text.size()) {
    std::size_t next = text.find(' ', pos);
    if (next == std::string::npos) next = text.size();
    const std::string word = text.substr(pos, next - pos);
    if (!line.empty() && line.size() + 1 + word.size() > width) {
      out += indent + line + "\n";
      line.clear();
    }
    line += (line.empty() ? "" : " ") + word;
    pos = next + 1;
  }
  if (!line.empty()) out += indent + line + "\n";
  return out;
}

void print_list(bool json) {
  if (json) {
    fmt::print("{}\n", analytic::models_json().dump(2));
    return;
  }
  for (const auto& m : analytic::models()) {
    fmt::print("{}  (Eq. {})\n", m.name, m.equations);
    fmt::print("{}", wrap(m.description, 90, "    "));
    for (const auto& p : m.parameters) {
      const std::string def = p.default_value ? fmt::format("{}", *p.default_value) : "(required)";
      fmt::print("    {:<16} [{}] default {}  domain {}\n", p.name, p.unit, def, p.domain.describe());
      fmt::print("{}", wrap(p.description, 80, "        "));
    }
    fmt::print("\n");
  }
}

}  // namespace

void add_analytic_command(CLI::App& app) {
  auto* sub = app.add_subcommand(
      "analytic",
      "Closed-form wear models of thesis ch. 2/4/5/6/7: `analytic list [--json]` or "
      "`analytic MODEL key=value ...` (prints one JSON object)");
  sub->allow_extras();
  sub->callback([sub] {
    const std::vector<std::string> args = sub->remaining();
    if (args.empty())
      throw InputError("model = (missing): give a model name or `list` (see `bionicwear analytic list`)");
    if (args[0] == "list") {
      bool json = false;
      for (std::size_t i = 1; i < args.size(); ++i) {
        if (args[i] == "--json")
          json = true;
        else
          throw bad_value("list option", args[i], "only --json is accepted");
      }
      print_list(json);
      return;
    }
    const std::vector<std::string> tokens(args.begin() + 1, args.end());
    const auto given = parse_key_values(tokens);
    fmt::print("{}\n", analytic::run_model(args[0], given).dump(2));
  });
}

}  // namespace bionicwear::cli
