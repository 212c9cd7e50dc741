// `janssen fill` and `janssen measure` end to end on the tiny scene.
#include <catch2/catch.hpp>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include <CLI/CLI.hpp>

#include "commands.hpp"
#include "janssen/silo/state_io.hpp"

#include <nlohmann/json.hpp>
#include <cmath>
#include <vector>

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

namespace {

std::vector<std::vector<double>> read_numeric_csv(const fs::path& p, std::string& header) {
  std::ifstream in(p);
  std::getline(in, header);
  std::vector<std::vector<double>> rows;
  std::string line;
  while (std::getline(in, line)) {
    std::vector<double> row;
    std::stringstream ss(line);
    std::string cell;
    while (std::getline(ss, cell, ',')) row.push_back(std::stod(cell));
    rows.push_back(row);
  }
  return rows;
}

}  // namespace

TEST_CASE("fill/measure: the stress field of the tiny filling has K = sxx/syy in every row and is stored in profiles.h5", "[md][slow]") {
  const fs::path dir = scratch("stress_field");
  const std::string filling = (dir / "filling.h5").string(), profiles = (dir / "profiles.h5").string();
  run("fill --scene tiny --out " + filling);
  run("measure " + filling + " --out " + profiles + " --csv-dir " + dir.string() + " --stress-field --kernel lucy --cg-width 0.8");
  std::string header;
  const auto rows = read_numeric_csv(dir / "stress_field.csv", header);
  CHECK(header == "X,x,sxx,syy,sxy,K");
  REQUIRE(rows.size() > 100);
  for (const auto& r : rows) {
    REQUIRE(r.size() == 6);
    CHECK(r[3] > 0);
    CHECK(std::abs(r[5] - r[2] / r[3]) <= 1e-14 * std::abs(r[2] / r[3]));
    CHECK(std::abs(r[0]) <= 1 + 1e-12);
  }
  const janssen::silo::ProfilesRecord p = janssen::silo::read_profiles(profiles);
  REQUIRE(p.stress_field.has_value());
  CHECK(p.stress_field->options.kernel == janssen::silo::CgKernel::lucy);
  CHECK(p.stress_field->options.width == Approx(0.8 * 2 * std::sqrt(1e-4)).epsilon(1e-15));
  CHECK(p.stress_field->grid.samples.size() == p.stress_field->grid.nx * p.stress_field->grid.ny);
  std::ifstream js(dir / "stress_field_stats.json");
  const nlohmann::json stats = nlohmann::json::parse(js);
  CHECK(stats.at("K_mean").get<double>() > 0);
  CHECK(stats.at("columns").size() == (p.stress_field->grid.nx + 1) / 2);
  CHECK_THROWS_WITH(run("measure " + filling + " --out " + profiles + " --force --kernel cubic"),
                    Catch::Contains("--kernel cubic") && Catch::Contains("gaussian or lucy"));
}

TEST_CASE("fill/measure: on the heap-quick heap the floor's normal forces sum to the weight", "[md][slow]") {
  const fs::path dir = scratch("heap");
  const std::string filling = (dir / "filling.h5").string(), profiles = (dir / "profiles.h5").string();
  run("fill --scene heap-quick --out " + filling);
  run("measure " + filling + " --out " + profiles + " --csv-dir " + dir.string());
  std::string header;
  const auto rows = read_numeric_csv(dir / "floor.csv", header);
  CHECK(header == "X,normal,shear");
  std::ifstream js(dir / "heap.json");
  const nlohmann::json heap = nlohmann::json::parse(js);
  double sum = 0;
  for (const auto& r : rows) sum += r.at(1);
  const double W = heap.at("total_weight_N").get<double>();
  // 1e-3: the relaxation's mean residual force is below 5e-4 m g per particle (a particle that rolled
  // to a far wall rests there on the floor).
  CHECK(std::abs(sum - W) < 1e-3 * W);
  CHECK(heap.at("angle_of_repose_deg").get<double>() > 5);
  CHECK(heap.at("angle_of_repose_deg").get<double>() < 60);
  CHECK(fs::exists(dir / "stress_field.csv"));
  CHECK(fs::exists(dir / "base_pressure.csv"));
}

TEST_CASE("fill/measure: an unknown scene is an error listing the built-in scenes", "[md]") {
  const fs::path dir = scratch("unknown_scene");
  CHECK_THROWS_WITH(run("fill --scene nonesuch --out " + (dir / "f.h5").string()),
                    Catch::Contains("nonesuch") && Catch::Contains("paper-e2.25"));
  CHECK(!fs::exists(dir / "f.h5"));
}

TEST_CASE("fill/measure: --set particles.target_height=4 stops the tiny drip when the top surface reaches 4 R",
          "[md][slow]") {
  // The drip stops at the first release after the top surface H (measure.hpp) reaches 4 R; the
  // relaxed pile's H is then within one particle size d = 2 sqrt(ab) of 4 R, below the bound of
  // particles.count = 40 particles, and the file says why the drip stopped.
  const fs::path dir = scratch("target_height");
  const std::string filling = (dir / "filling.h5").string(), profiles = (dir / "profiles.h5").string();
  run("fill --scene tiny --out " + filling + " --set particles.target_height=4");
  const janssen::silo::FillingRecord rec = janssen::silo::read_filling(filling);
  CHECK(rec.fill.target_height == 4.0);
  CHECK(rec.progress.drip_stop == janssen::silo::DripStop::target_height);
  CHECK(rec.progress.dropped < rec.fill.particles);
  const double R = rec.fill.half_width, d = 2 * std::sqrt(rec.fill.ab_product);
  CHECK(rec.progress.stop_surface_height >= 4 * R);
  run("measure " + filling + " --out " + profiles);
  const double H = janssen::silo::read_profiles(profiles).measurement.top_height;
  INFO("H = " << H / R << " R after " << rec.progress.dropped << " particles");
  CHECK(std::fabs(H - 4 * R) < d);
}

TEST_CASE("fill/measure: an unknown engine.normal_law is refused naming it and listing the laws", "[md]") {
  const fs::path dir = scratch("bad_law");
  const std::string filling = (dir / "filling.h5").string();
  CHECK_THROWS_WITH(run("fill --scene tiny --out " + filling + " --set engine.normal_law=hooke"),
                    Catch::Contains("engine.normal_law = \"hooke\"") && Catch::Contains("\"hertz\"") &&
                        Catch::Contains("\"linear\"") && Catch::Contains("\"walton_braun\""));
  CHECK(!fs::exists(filling));
}
