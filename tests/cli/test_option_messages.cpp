// Option checks of every subcommand (cli_common.hpp, check_option): a bad value is rejected with
// "--option: value V is invalid: expected ...", never CLI11's range with the largest double
// written out in 309 digits.
#include <catch2/catch.hpp>

#include <cctype>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "cli_common.hpp"
#include "commands.hpp"

namespace {

struct ParsedOnly {};

// The program's command tree; a parse that succeeds stops before any subcommand runs (the root's
// parse-complete callback runs after every option check and before the subcommands' callbacks).
struct Program {
  CLI::App app{"janssen"};
  Program() {
    app.require_subcommand(1);
    janssen::cli::register_commands(app);
    app.parse_complete_callback([] { throw ParsedOnly{}; });
  }
};

// The message of the parse error, "" when the line parses.
std::string parse_error(std::vector<std::string> args) {
  Program p;
  std::vector<const char*> argv = {"janssen"};
  for (const auto& a : args) argv.push_back(a.c_str());
  try {
    p.app.parse(static_cast<int>(argv.size()), argv.data());
  } catch (const CLI::ParseError& e) {
    return e.what();
  } catch (const ParsedOnly&) {
    return "";
  }
  return "";
}

std::size_t longest_digit_run(const std::string& s) {
  std::size_t best = 0, run = 0;
  for (char c : s) {
    run = std::isdigit(static_cast<unsigned char>(c)) ? run + 1 : 0;
    best = std::max(best, run);
  }
  return best;
}

}  // namespace

TEST_CASE("option checks: janssen simulate --kappa 0 says 'expected a value > 0'", "[cli]") {
  CHECK(parse_error({"simulate", "--kappa", "0", "--intensity", "0.1", "--depths", "1", "--paths", "10"}) ==
        "--kappa: value 0 is invalid: expected a value > 0");
  CHECK(parse_error({"simulate", "--kappa", "abc", "--intensity", "0.1", "--depths", "1", "--paths", "10"}) ==
        "--kappa: value abc is invalid: expected a value > 0");
  CHECK(parse_error({"simulate", "--kappa", "1", "--intensity", "-1", "--depths", "1", "--paths", "10"}) ==
        "--intensity: value -1 is invalid: expected a value >= 0");
}

TEST_CASE("option checks: ranges, integer ranges, names and files read as sentences", "[cli]") {
  CHECK(parse_error({"simulate", "--kappa", "1", "--intensity", "0", "--depths", "1", "--paths", "10", "--bias-tol", "2"}) ==
        "--bias-tol: value 2 is invalid: expected a value in [1e-15, 0.5]");
  CHECK(parse_error({"simulate", "--kappa", "1", "--intensity", "0", "--depths", "1", "--paths", "10", "--solver", "euler"}) ==
        "--solver: value euler is invalid: expected one of series, grid, mlmc, cvode");
  CHECK(parse_error({"ensemble", "--scene", "tiny", "--out", "x", "--realizations", "0"}) ==
        "--realizations: value 0 is invalid: expected an integer in 1..9999");
  CHECK(parse_error({"ensemble", "--scene", "tiny", "--out", "x", "--realizations", "2", "--jobs", "2.5"}) ==
        "--jobs: value 2.5 is invalid: expected an integer in 1..256");
  CHECK(parse_error({"fill", "--scene", "tiny", "--out", "x.h5", "--threads", "0"}) ==
        "--threads: value 0 is invalid: expected an integer >= 1");
  CHECK(parse_error({"fill", "--scene", "tiny", "--out", "x.h5", "--checkpoint-every", "-1"}) ==
        "--checkpoint-every: value -1 is invalid: expected a value >= 0");
  CHECK(parse_error({"estimate", "--wall-csv", "/nonexistent/wall.csv"}) ==
        "--wall-csv: file /nonexistent/wall.csv does not exist");
  CHECK(parse_error({"estimate", "--profiles", "/"}) == "--profiles: file / is a folder: expected a file");
  CHECK(parse_error({"estimate", "--weighting", "heavy"}) ==
        "--weighting: value heavy is invalid: expected one of uniform, model-variance");
  // Good values pass the checks.
  CHECK(parse_error({"simulate", "--kappa", "0.3", "--intensity", "0", "--depths", "1,2", "--paths", "10",
                     "--bias-tol", "1e-15", "--control-fraction", "0.999", "--threads", "2"}) == "");
}

TEST_CASE("option checks: every option of every subcommand rejects bad numbers in one short line", "[cli]") {
  Program tree;
  int checked = 0;
  for (CLI::App* sub : tree.app.get_subcommands({})) {
    for (const CLI::Option* opt : sub->get_options()) {
      if (opt->get_type_size() == 0 || opt->get_name(false, true).rfind("--", 0) != 0) continue;  // flags, positionals
      const std::string name = opt->get_name(false, true);
      for (const char* bad : {"0", "-1", "-1e300", "1e999", "nan", "abc", "2.5"}) {
        const std::string msg = parse_error({sub->get_name(), name, bad});
        if (msg.empty() || msg.find(" is required") != std::string::npos || msg.find("requires") != std::string::npos)
          continue;  // accepted (a text option), or rejected later for a missing required option
        INFO(sub->get_name() << " " << name << " " << bad << ": " << msg);
        CHECK(longest_digit_run(msg) < 20);
        CHECK(msg.find('\n') == std::string::npos);
        CHECK(msg.size() < 160);
        CHECK(msg.find("not in range") == std::string::npos);
        ++checked;
      }
    }
  }
  CHECK(checked > 40);
}
