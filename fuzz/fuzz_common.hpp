#pragma once
// Shared by the libFuzzer targets of fuzz/: the readers under test take file paths, so each input
// is written to one scratch file per process and read back from there: in $JANSSEN_FUZZ_TMPDIR if
// set, else /dev/shm if present (memory: ~17x the executions per second of a disk-backed /tmp here),
// else /tmp.
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>

#include <unistd.h>

namespace janssen::fuzz {

// Path of this process's scratch file with the given suffix ("wall.csv", "state.h5", ...).
inline std::string scratch_path(const std::string& suffix) {
  const char* env = std::getenv("JANSSEN_FUZZ_TMPDIR");
  std::string dir = env && *env ? env : ::access("/dev/shm", W_OK) == 0 ? "/dev/shm" : "/tmp";
  return dir + "/janssen_fuzz_" + std::to_string(::getpid()) + "_" + suffix;
}

// Writes `size` bytes to `path` (replacing it); aborts if the scratch file cannot be written, since
// the fuzz run would otherwise test nothing.
inline void write_bytes(const std::string& path, const std::uint8_t* data, std::size_t size) {
  std::FILE* f = std::fopen(path.c_str(), "wb");
  if (!f || (size > 0 && std::fwrite(data, 1, size, f) != size) || std::fclose(f) != 0) {
    std::perror(path.c_str());
    std::abort();
  }
}

}  // namespace janssen::fuzz
