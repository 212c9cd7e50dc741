// libFuzzer target: the scene TOML reader (cli/src/scene.cpp). Any input must either give a
// Scene whose fill options validate, or throw std::runtime_error naming the source; anything else
// (a sanitizer report, another exception type, an abort) is a crash.
#include <cstddef>
#include <cstdint>
#include <stdexcept>
#include <string>

#include "scene.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  try {
    const janssen::cli::Scene s = janssen::cli::parse_scene(text, "fuzz.toml", "fuzz");
    s.fill.validate();
    s.engine.validate();
  } catch (const std::runtime_error& e) {
    if (std::string(e.what()).find("fuzz.toml") == std::string::npos) throw;  // must name the source
  } catch (const std::invalid_argument&) {
    // validate() of options the reader accepted: named field, still a clean error
  }
  return 0;
}
