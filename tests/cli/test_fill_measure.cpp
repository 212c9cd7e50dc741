// `janssen fill` and `janssen measure` end to end on the tiny scene.
#include <catch2/catch.hpp>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include <CLI/CLI.hpp>

#include "commands.hpp"
#include "janssen/silo/state_io.hpp"

namespace fs = std::filesystem;

namespace {

void run(const std::string& line) {
  CLI::App app;
  janssen::cli::register_fill(app);
  janssen::cli::register_measure(app);
  app.require_subcommand(1);
  app.parse(line, false);
}

// One folder per test case: ctest runs the cases as separate processes, possibly at the same time.
fs::path scratch(const std::string& name) {
  const fs::path dir = fs::path(JANSSEN_BINARY_DIR) / "tests" / ("scratch_fill_measure_" + name);
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

std::string slurp(const fs::path& p) {
  std::ifstream in(p);
  std::ostringstream os;
  os << in.rdbuf();
  return os.str();
}

}  // namespace

TEST_CASE("fill/measure: the tiny scene fills, measures and exports the estimation's CSV files", "[md][slow]") {
  const fs::path dir = scratch("tiny");
  const std::string filling = (dir / "filling.h5").string(), profiles = (dir / "profiles.h5").string();
  run("fill --scene tiny --out " + filling);
  REQUIRE(fs::exists(filling));
  CHECK(!fs::exists(filling + ".checkpoint"));
  const janssen::silo::FillingRecord rec = janssen::silo::read_filling(filling);
  CHECK(rec.progress.phase == janssen::silo::FillPhase::done);
  CHECK(rec.scene_text.find("name = \"tiny\"") != std::string::npos);
  CHECK(rec.provenance.threads == 1);

  run("measure " + filling + " --out " + profiles + " --csv-dir " + (dir / "csv").string());
  const std::string wall = slurp(dir / "csv" / "wall.csv"), section = slurp(dir / "csv" / "section.csv");
  CHECK(wall.rfind("x,side,normal,shear\n", 0) == 0);
  CHECK(section.rfind("x,S\n", 0) == 0);
  CHECK(std::count(wall.begin(), wall.end(), '\n') > 1);
  CHECK(std::count(section.begin(), section.end(), '\n') > 1);
  const janssen::silo::ProfilesRecord p = janssen::silo::read_profiles(profiles);
  CHECK(std::abs(p.measurement.balance_relative) < 1e-3);

  SECTION("existing outputs are not replaced without --force") {
    const auto before = fs::last_write_time(profiles);
    CHECK_THROWS_WITH(run("measure " + filling + " --out " + profiles), Catch::Contains("--force"));
    CHECK(fs::last_write_time(profiles) == before);
    CHECK_THROWS_WITH(run("fill --scene tiny --out " + filling), Catch::Contains("--force"));
    run("measure " + filling + " --out " + profiles + " --force");
  }
  SECTION("a missing input names the file") {
    CHECK_THROWS_WITH(run("measure " + (dir / "none.h5").string() + " --out " + (dir / "p2.h5").string()),
                      Catch::Contains("none.h5"));
    CHECK(!fs::exists(dir / "p2.h5"));
  }
}

TEST_CASE("fill/measure: an unknown scene is an error listing the built-in scenes", "[md]") {
  const fs::path dir = scratch("unknown_scene");
  CHECK_THROWS_WITH(run("fill --scene nonesuch --out " + (dir / "f.h5").string()),
                    Catch::Contains("nonesuch") && Catch::Contains("paper-e2.25"));
  CHECK(!fs::exists(dir / "f.h5"));
}
