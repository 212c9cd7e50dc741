// `janssen simulate`: the --json object has the specified keys and its numbers agree with the
// closed forms; bad arguments fail without leaving output files.
#include <catch2/catch.hpp>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include "commands.hpp"
#include "janssen/moments.hpp"

namespace {
int run(std::vector<std::string> args) {
  CLI::App app{"janssen"};
  app.require_subcommand(1);
  janssen::cli::register_simulate(app);
  std::vector<const char*> argv = {"janssen"};
  for (const auto& a : args) argv.push_back(a.c_str());
  try {
    app.parse(static_cast<int>(argv.size()), const_cast<char**>(argv.data()));
  } catch (const CLI::ParseError&) {
    return 2;
  } catch (const std::exception&) {
    return 1;
  }
  return 0;
}
}  // namespace

TEST_CASE("simulate: --json writes depths, each quantity with _se and _closed_form, and the run facts",
          "[montecarlo]") {
  namespace fs = std::filesystem;
  const fs::path dir = fs::path(JANSSEN_BINARY_DIR) / "tests" / "simulate_cli";
  fs::create_directories(dir);
  const fs::path json = dir / "out.json", csv = dir / "out.csv";
  fs::remove(json);
  fs::remove(csv);
  REQUIRE(run({"simulate", "--kappa", "0.297", "--intensity", "0.04516", "--depths", "1,5", "--h", "0.5",
               "--paths", "20000", "--solver", "series", "--seed", "3", "--threads", "2", "--json", json.string(),
               "--out", csv.string()}) == 0);
  std::ifstream f(json);
  const nlohmann::json j = nlohmann::json::parse(f);
  for (const char* key :
       {"depths", "mean", "var", "ma_mean", "ma_var", "paths", "solver", "seed", "threads", "ranks", "seconds"})
    CHECK(j.contains(key));
  CHECK(j["ranks"] == 1);  // not under mpirun
  CHECK(j["paths"] == 20000);
  CHECK(j["solver"] == "series");
  CHECK(j["seed"] == 3);
  CHECK(j["threads"] == 2);
  const auto p = janssen::NoiseParameters::from_kappa_intensity(0.297, 0.04516);
  for (const char* q : {"mean", "var", "ma_mean", "ma_var"}) {
    REQUIRE(j[q].size() == 2);
    REQUIRE(j[std::string(q) + "_se"].size() == 2);
    REQUIRE(j[std::string(q) + "_closed_form"].size() == 2);
    for (std::size_t i = 0; i < 2; ++i) {
      const double v = j[q][i], se = j[std::string(q) + "_se"][i], cf = j[std::string(q) + "_closed_form"][i];
      INFO(q << " at " << j["depths"][i] << ": " << v << " +- " << se << " vs " << cf);
      CHECK(std::abs(v - cf) < 5 * se);  // two-sided false-alarm 5.7e-7 per value
    }
  }
  CHECK(j["mean_closed_form"][1] == janssen::mean(p, 5.0));
  CHECK(fs::exists(csv));
  // Refuses to overwrite without --force, and bad input leaves nothing behind.
  CHECK(run({"simulate", "--kappa", "0.297", "--intensity", "0.04516", "--depths", "1", "--paths", "100", "--json",
             json.string()}) == 1);
  const fs::path none = dir / "none.json";
  fs::remove(none);
  CHECK(run({"simulate", "--kappa", "0.297", "--intensity", "0.04516", "--depths", "1,-2", "--paths", "100",
             "--json", none.string()}) == 1);
  CHECK(!fs::exists(none));
  CHECK(run({"simulate", "--kappa", "0.297", "--intensity", "0.04516", "--depths", "1", "--paths", "10",
             "--target-se", "0.1"}) == 2);
}

TEST_CASE("simulate: --estimator control and randomized agree with the closed forms and need the series solver",
          "[montecarlo]") {
  namespace fs = std::filesystem;
  const fs::path dir = fs::path(JANSSEN_BINARY_DIR) / "tests" / "simulate_cli";
  fs::create_directories(dir);
  for (const std::string kind : {"control", "randomized"}) {
    const fs::path json = dir / ("est_" + kind + ".json");
    fs::remove(json);
    REQUIRE(run({"simulate", "--kappa", "0.297", "--intensity", "0.04516", "--depths", "2,10", "--paths", "20000",
                 "--solver", "series", "--estimator", kind, "--seed", "4", "--threads", "2", "--json",
                 json.string()}) == 0);
    std::ifstream f(json);
    const nlohmann::json j = nlohmann::json::parse(f);
    CHECK(j["solver"] == "series+" + kind);
    CHECK(j["paths"] == 20000);
    for (const char* q : {"mean", "var", "ma_mean", "ma_var"})
      for (std::size_t i = 0; i < 2; ++i) {
        const double v = j[q][i], se = j[std::string(q) + "_se"][i], cf = j[std::string(q) + "_closed_form"][i];
        INFO(kind << " " << q << " at " << j["depths"][i] << ": " << v << " +- " << se << " vs " << cf);
        CHECK(se > 0);
        CHECK(std::abs(v - cf) < 5 * se);  // two-sided false-alarm 5.7e-7 per value
      }
  }
  CHECK(run({"simulate", "--kappa", "0.297", "--intensity", "0.04516", "--depths", "1", "--paths", "100",
             "--solver", "grid", "--estimator", "control"}) == 1);
}
