// `janssen estimate`: CSV input errors name file, line and column; the JSON carries the named keys.
#include <catch2/catch.hpp>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include "commands.hpp"
#include "estimate_csv.hpp"
#include "janssen/estimation/synthetic.hpp"

namespace fs = std::filesystem;

namespace {

fs::path scratch(const std::string& name) {
  const fs::path dir = fs::path(JANSSEN_BINARY_DIR) / "tests" / "cmd_estimate" / name;
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

void write(const fs::path& p, const std::string& text) { std::ofstream(p) << text; }

// Runs `janssen estimate <args>` through CLI11 as main() does; returns the exception text ("" if none).
std::string run(std::vector<std::string> args) {
  CLI::App app;
  janssen::cli::register_estimate(app);
  args.insert(args.begin(), "estimate");
  std::reverse(args.begin(), args.end());  // CLI11 takes the arguments in reverse order
  try {
    app.parse(args);
  } catch (const std::exception& e) {
    return e.what();
  }
  return "";
}

void write_silo(const fs::path& dir) {
  janssen::estimation::SyntheticSiloOptions o;
  o.depth = 20;
  const auto silo = janssen::estimation::synthetic_silo(o);
  std::ofstream w(dir / "wall.csv"), s(dir / "section.csv");
  w << "x,side,normal,shear\n";
  w.precision(17);
  for (std::size_t i = 0; i < silo.wall.size(); ++i)
    w << silo.wall.x[i] << "," << (silo.wall.side[i] == janssen::estimation::Side::left ? "left" : "right") << ","
      << silo.wall.normal[i] << "," << silo.wall.shear[i] << "\n";
  s << "x,S\n";
  s.precision(17);
  for (std::size_t j = 0; j < silo.sections.size(); ++j) s << silo.sections.x[j] << "," << silo.sections.S[j] << "\n";
}

}  // namespace

TEST_CASE("janssen estimate: writes a JSON summary with every named key and its _se companion", "[estimation]") {
  const fs::path dir = scratch("valid");
  write_silo(dir);
  const fs::path out = dir / "out.json";
  REQUIRE(run({"--wall-csv", (dir / "wall.csv").string(), "--section-csv", (dir / "section.csv").string(), "--h-grid",
               "0.2:0.8:0.2", "--plateau", "0.4,0.6", "--bootstrap-samples", "19", "--json", out.string()}) == "");
  REQUIRE(fs::exists(out));
  const nlohmann::json j = nlohmann::json::parse(std::ifstream(out));
  for (const char* k : {"kappa_K", "I_K", "mu_m", "mu_I", "alpha", "kappa", "intensity", "lambda"}) {
    INFO(k);
    CHECK(j.at(k).is_number());
    CHECK(j.at(std::string(k) + "_se").get<double>() > 0);
    CHECK(j.at(std::string(k) + "_interval").size() == 2);
  }
  CHECK(j.at("interval_method") == "bootstrap_t");  // the default, B = 199
  CHECK(j.at("interval_bootstrap_samples") == 199);
  CHECK(j.at("termination") == "success");
  CHECK(j.at("window_scan").size() == 4);
  CHECK(j.at("plateau").at("h_used").size() == 2);
  CHECK(j.at("goodness_of_fit").size() == 3);
  const fs::path jk = dir / "jackknife.json";
  REQUIRE(run({"--wall-csv", (dir / "wall.csv").string(), "--section-csv", (dir / "section.csv").string(),
               "--interval-method", "jackknife", "--bootstrap-samples", "19", "--json", jk.string()}) == "");
  const nlohmann::json k = nlohmann::json::parse(std::ifstream(jk));
  CHECK(k.at("interval_method") == "jackknife");
  CHECK(k.at("interval_bootstrap_samples") == 0);
  CHECK(k.at("alpha_interval").size() == 2);
  // Refuses to overwrite without --force.
  CHECK_THAT(run({"--wall-csv", (dir / "wall.csv").string(), "--section-csv", (dir / "section.csv").string(),
                  "--bootstrap-samples", "19", "--json", out.string()}),
             Catch::Contains("exists"));
}

TEST_CASE("janssen estimate: malformed files give file:line:column errors and no output file", "[estimation]") {
  const fs::path dir = scratch("malformed");
  write(dir / "section.csv", "x,S\n0,0\n1,0.9\n2,1.6\n3,2.0\n");
  const fs::path out = dir / "out.json";
  struct Case {
    std::string wall, expect;
  };
  const std::vector<Case> cases = {
      {"x,side,shear\n0.5,left,0.1\n", "wall.csv:1:1: header lacks the column 'normal'"},
      {"x,side,normal,shear\n0.5,left,1.0,0.1\n0.7,right,abc,0.1\n", "wall.csv:3:3 (normal): 'abc' is not a number"},
      {"x,side,normal,shear\n0.5,middle,1.0,0.1\n", "wall.csv:2:2 (side): unknown side 'middle'"},
      {"x,side,normal,shear\n0.5,left,1.0,0.1\n0.6,right,-2,0.1\n", "wall.csv:3:3 (normal): -2 is negative"},
      {"x,side,normal,shear\n0.5,left,1.0\n", "wall.csv:2:4: row has 3 fields"},
      {"x,side,normal,shear\n0.5,left,1.0,\n", "wall.csv:2:4 (shear): empty cell"},
  };
  for (const Case& c : cases) {
    INFO(c.wall);
    write(dir / "wall.csv", c.wall);
    CHECK_THAT(run({"--wall-csv", (dir / "wall.csv").string(), "--section-csv", (dir / "section.csv").string(),
                    "--json", out.string()}),
               Catch::Contains(c.expect));
    CHECK_FALSE(fs::exists(out));
  }
  write(dir / "wall.csv", "x,side,normal,shear\n0.5,left,1.0,0.1\n0.5,right,1.0,0.1\n");
  write(dir / "bad_section.csv", "x,S\n0,0\n1,0.9\n1,1.0\n");
  CHECK_THAT(run({"--wall-csv", (dir / "wall.csv").string(), "--section-csv", (dir / "bad_section.csv").string(),
                  "--json", out.string()}),
             Catch::Contains("bad_section.csv:4:1 (x): 1 does not increase"));
  CHECK_FALSE(fs::exists(out));
}

TEST_CASE("janssen estimate: h-grid and plateau options are parsed or rejected by name", "[estimation]") {
  const auto g = janssen::cli::parse_h_grid("0.1:1.0:0.1");
  REQUIRE(g.size() == 10);
  CHECK(g.back() == Approx(1.0));
  CHECK(janssen::cli::parse_h_grid("0.2,0.5,0.8").size() == 3);
  CHECK_THROWS_WITH(janssen::cli::parse_h_grid("0.1:x:0.1"), Catch::Contains("--h-grid"));
  CHECK_THROWS_WITH(janssen::cli::parse_pair("0.3", "--plateau"), Catch::Contains("--plateau"));
}
