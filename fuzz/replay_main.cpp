// Replays inputs through a fuzz target without libFuzzer (any compiler): `replay_<name> FILE...`
// calls LLVMFuzzerInitialize once, then LLVMFuzzerTestOneInput on each file. The target aborts,
// or lets an exception escape, on any outcome other than a result or a clean error naming the file,
// so a zero exit status means every input was handled cleanly. Used by tests/reliability for the
// seed corpora and the committed crash regressions in the default (gcc, Release) test run.
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <fstream>
#include <iterator>
#include <vector>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size);
extern "C" int LLVMFuzzerInitialize(int* argc, char*** argv) __attribute__((weak));

int main(int argc, char** argv) {
  if (LLVMFuzzerInitialize) LLVMFuzzerInitialize(&argc, &argv);
  for (int k = 1; k < argc; ++k) {
    std::ifstream in(argv[k], std::ios::binary);
    if (!in) {
      std::fprintf(stderr, "replay: cannot read %s\n", argv[k]);
      return 2;
    }
    const std::vector<std::uint8_t> data((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    LLVMFuzzerTestOneInput(data.data(), data.size());
    std::printf("replay: %s handled cleanly (%zu bytes)\n", argv[k], data.size());
  }
  return 0;
}
