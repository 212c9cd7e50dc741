// janssen::silo with sleeping particles: the drip filling with sleeping on, its checkpoint and
// resume, and the sleeping fill options' checks.
#include <catch2/catch.hpp>

#include <algorithm>
#include <filesystem>
#include <string>

#include "janssen/md/system.hpp"
#include "janssen/silo/silo_fill.hpp"
#include "janssen/silo/state_io.hpp"
#include "md_test_util.hpp"

using namespace janssen::md;
using namespace janssen::silo;
namespace fs = std::filesystem;
using md_test::identical;

TEST_CASE("silo fill: a negative sleep depth is rejected naming the field", "[md]") {
  SiloFillOptions f;
  f.sleep_depth = -1;
  CHECK_THROWS_WITH(f.validate(), Catch::Contains("sleep_depth"));
}

TEST_CASE("silo fill: with sleeping on, particles sleep while dropping and the relaxed filling has none asleep",
          "[md][slow]") {
  SiloFillOptions o;
  o.half_width = 0.04;
  o.aspect = 2.25;
  o.particles = 40;
  o.seed = 7;
  o.min_drop_interval = 0.1;
  o.ke_per_particle = 1e-6;
  o.fill_time_step = 4e-5;  // below the e = 2.25 limit 4.92e-5 s
  o.sleep = true;
  o.sleep_depth = 3.0;
  o.relax_max_time = 5.0;
  SiloFill fill(o, Material{}, Options{});
  std::uint64_t most_asleep = 0;
  const bool done = fill.run([&](const FillProgress& p) {
    most_asleep = std::max(most_asleep, p.sleeping);
    return true;
  });
  REQUIRE(done);
  const FillProgress& p = fill.progress();
  INFO("most asleep " << most_asleep << " slept " << p.slept << " wakes " << fill.system().engine_wakes());
  CHECK(most_asleep > 5);
  CHECK(fill.system().sleeping_count() == 0);
  CHECK(p.sleeping == 0);
  CHECK(p.relaxed);

  // Interrupted while particles sleep, written to a checkpoint file and resumed: bit-identical end.
  const fs::path dir = fs::path(JANSSEN_BINARY_DIR) / "tests" / "scratch_md_sleep";
  fs::create_directories(dir);
  SiloFill first(o, Material{}, Options{});
  bool asleep_at_stop = false;
  REQUIRE(!first.run([&](const FillProgress& q) {
    asleep_at_stop = q.sleeping > 0;
    return !(asleep_at_stop && q.dropped >= 25);
  }));
  REQUIRE(asleep_at_stop);
  FillingRecord rec;
  rec.state = first.state();
  rec.progress = first.progress();
  rec.fill = o;
  const std::string path = (dir / "checkpoint.h5").string();
  write_filling(path, rec);
  const FillingRecord back = read_filling(path);
  CHECK(back.state.sleeping == rec.state.sleeping);
  CHECK(back.fill.sleep);
  CHECK(back.progress.slept == rec.progress.slept);
  SiloFill resumed(back.fill, back.material, Options{}, back.state, back.progress);
  REQUIRE(resumed.run());
  const State end = resumed.state(), want = fill.state();
  CHECK(identical(end.particles, want.particles));
  CHECK(end.steps == want.steps);
  CHECK(end.contacts.size() == want.contacts.size());
}
