// libFuzzer target: the CSV input of `janssen moments --input` (cli/src/cmd_moments.cpp),
// driven through the command as main() runs it. Every input must either write the output CSV
// (all values finite, variances >= 0) or throw std::runtime_error naming the input file, leaving
// no output file.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "commands.hpp"
#include "fuzz_common.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const std::string input = janssen::fuzz::scratch_path("points.csv");
  static const std::string output = janssen::fuzz::scratch_path("moments.csv");
  janssen::fuzz::write_bytes(input, data, size);
  std::filesystem::remove(output);
  CLI::App app;
  janssen::cli::add_moments_command(app);
  std::vector<std::string> args = {"moments", "--input", input, "--output", output};
  std::vector<std::string> reversed(args.rbegin(), args.rend());  // CLI11 takes them in reverse order
  try {
    app.parse(reversed);
  } catch (const std::runtime_error& e) {
    if (std::string(e.what()).find(input) == std::string::npos) throw;
    if (std::filesystem::exists(output)) std::abort();  // an error must leave no output
    return 0;
  }
  // Success: every value of the output is a finite number, var and ma_var >= 0.
  std::ifstream in(output);
  std::string line;
  std::getline(in, line);  // header lambda,kappa,x,dx,h,mean,var,cov,ma_mean,ma_var
  while (std::getline(in, line)) {
    std::stringstream ss(line);
    std::string field;
    for (int c = 0; std::getline(ss, field, ','); ++c) {
      const double v = std::strtod(field.c_str(), nullptr);
      if (c == 0 && field == "inf") continue;  // lambda = inf, the deterministic limit
      if (!std::isfinite(v)) std::abort();
      if ((c == 6 || c == 9) && v < 0) std::abort();
    }
  }
  return 0;
}
