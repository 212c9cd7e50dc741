// libFuzzer target: the HDF5 state readers (md/src/state_io.cpp: read_filling, the input of
// `janssen measure` and `fill --resume`; read_profiles, the --profiles input of `janssen estimate`).
// At start-up a valid small filling.h5 and profiles.h5 are written (6 ellipses of the tiny scene,
// filled and measured); each fuzz input is a corruption recipe applied to one of them:
//   byte 0         bit 0: 0 = filling.h5, 1 = profiles.h5
//   bytes 1..4     little-endian u32 T: the file is truncated to T bytes when T < its size
//   then 5 bytes   per edit: little-endian u32 offset (mod size) and a byte XORed into the file there
// The corrupted file is read back; a filling that reads is then measured as `janssen measure` does.
//   byte 0 bit 1  set: instead of bytes, edit values of the valid filling record (13 bytes per edit:
//                 a field selector, a little-endian u32 index, 8 raw bytes of a double or index), write
//                 it with write_filling (a well-formed, sealed file with hostile values), read it back
// Every outcome must be a result or a std::runtime_error naming the file (the HDF5 C library's
// errors included); std::invalid_argument from the engine's own state checks is a clean error too.
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <iterator>
#include <stdexcept>
#include <string>
#include <vector>

#include "fuzz_common.hpp"
#include "janssen/silo/measure.hpp"
#include "janssen/silo/silo_fill.hpp"
#include "janssen/silo/state_io.hpp"
#include "scene.hpp"

namespace {

std::vector<std::uint8_t> read_all(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::vector<std::uint8_t>(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

struct ValidFiles {
  std::vector<std::uint8_t> filling, profiles;
  janssen::silo::FillingRecord record;
};

// The tiny scene with 6 particles, filled to rest, written and measured.
ValidFiles make_valid_files() {
  using namespace janssen;
  std::string text = cli::builtin_scene_text("tiny");
  const std::string from = "count = 40", to = "count = 6 ";
  text.replace(text.find(from), from.size(), to);
  const cli::Scene scene = cli::parse_scene(text, "fuzz seed scene", "tiny6");
  silo::SiloFill fill(scene.fill, scene.material, scene.engine);
  fill.run();
  silo::FillingRecord rec;
  rec.state = fill.state();
  rec.progress = fill.progress();
  rec.fill = scene.fill;
  rec.material = scene.material;
  rec.scene_text = scene.text;
  rec.provenance.program_version = "janssen fuzz";
  const std::string fpath = fuzz::scratch_path("seed_filling.h5"), ppath = fuzz::scratch_path("seed_profiles.h5");
  silo::write_filling(fpath, rec);
  silo::ProfilesRecord prof;
  const md::System sys = silo::system_at_state(rec, scene.engine);
  prof.measurement = silo::measure(silo::make_snapshot(sys), scene.measure);
  prof.dimensionless = silo::dimensionless(prof.measurement);
  prof.scene_text = scene.text;
  prof.provenance = rec.provenance;
  prof.source_filling = fpath;
  silo::write_profiles(ppath, prof);
  ValidFiles v{read_all(fpath), read_all(ppath), rec};
  std::remove(fpath.c_str());
  std::remove(ppath.c_str());
  return v;
}

const ValidFiles& valid_files() {
  static const ValidFiles v = make_valid_files();
  return v;
}

std::uint32_t u32(const std::uint8_t* p) {
  return std::uint32_t(p[0]) | std::uint32_t(p[1]) << 8 | std::uint32_t(p[2]) << 16 | std::uint32_t(p[3]) << 24;
}

// Overwrites one value of the record: particle columns, contact fields, time, silo half width.
void edit_record(janssen::silo::FillingRecord& r, std::uint8_t selector, std::uint32_t index, const std::uint8_t* raw) {
  using janssen::md::Particles;
  double d;
  std::uint64_t u;
  std::memcpy(&d, raw, 8);
  std::memcpy(&u, raw, 8);
  static constexpr std::vector<double> Particles::*columns[] = {
      &Particles::x,  &Particles::y,    &Particles::angle, &Particles::vx,      &Particles::vy, &Particles::omega,
      &Particles::a,  &Particles::b,    &Particles::mass,  &Particles::inertia, &Particles::fx, &Particles::fy,
      &Particles::torque};
  constexpr std::uint8_t ncol = sizeof columns / sizeof columns[0];
  auto& st = r.state;
  const std::uint8_t sel = selector % (ncol + 5);
  if (sel < ncol) {
    auto& v = st.particles.*columns[sel];
    if (!v.empty()) v[index % v.size()] = d;
    return;
  }
  if (sel == ncol) r.fill.half_width = d;
  else if (sel == ncol + 1) st.time = d;
  else if (!st.contacts.empty()) {
    auto& c = st.contacts[index % st.contacts.size()];
    if (sel == ncol + 2) c.i = std::uint32_t(u);
    else if (sel == ncol + 3) c.j = std::uint32_t(u);
    else c.tangential_displacement = d;
  }
}

void check_names_file(const std::runtime_error& e, const std::string& path) {
  if (std::string(e.what()).find(path) == std::string::npos) throw;  // an error must name the file
}

// What `janssen measure` does with a filling: read, validate, refuse an incomplete one, build the System, measure.
void measure_filling(const std::string& path) {
  using namespace janssen;
  try {
    const silo::FillingRecord rec = silo::read_filling(path);
    silo::validate_filling(rec, path);
    if (rec.progress.phase != silo::FillPhase::done) return;  // `janssen measure` refuses it here
    const cli::Scene scene = cli::parse_scene(rec.scene_text, path + ":/scene", "stored");
    const md::System sys = silo::system_at_state(rec, scene.engine);
    (void)silo::measure(silo::make_snapshot(sys), scene.measure);
  } catch (const std::runtime_error& e) {
    check_names_file(e, path);
  } catch (const std::invalid_argument&) {  // the engine's or the measurement's own argument checks
  } catch (const std::domain_error&) {
  }
}

}  // namespace

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  valid_files();
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace janssen;
  static const std::string path = fuzz::scratch_path("state.h5");
  if (size > 0 && (data[0] & 2) != 0) {  // hostile values in a well-formed file
    silo::FillingRecord rec = valid_files().record;
    for (std::size_t pos = 1; pos + 13 <= size; pos += 13) edit_record(rec, data[pos], u32(data + pos + 1), data + pos + 5);
    try {
      silo::write_filling(path, rec);
    } catch (const std::runtime_error& e) {
      check_names_file(e, path);
      return 0;
    }
    measure_filling(path);
    return 0;
  }
  const bool profiles = size > 0 && (data[0] & 1) != 0;
  std::vector<std::uint8_t> file = profiles ? valid_files().profiles : valid_files().filling;
  std::size_t pos = 1;
  if (size >= 5) {
    const std::uint32_t t = u32(data + 1);
    if (t < file.size()) file.resize(t);
    pos = 5;
  }
  for (; pos + 5 <= size && !file.empty(); pos += 5) file[u32(data + pos) % file.size()] ^= data[pos + 4];
  fuzz::write_bytes(path, file.data(), file.size());
  if (!profiles) {
    measure_filling(path);
    return 0;
  }
  try {
    (void)silo::read_profiles(path);
  } catch (const std::runtime_error& e) {
    check_names_file(e, path);
  }
  return 0;
}
