// `janssen moments`: runs the built executable and checks its output and its error behaviour.
#include <catch2/catch.hpp>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <sys/wait.h>
#include <unistd.h>

#include "janssen/moments.hpp"

namespace fs = std::filesystem;

namespace {

const std::string kExe = std::string(JANSSEN_BINARY_DIR) + "/bin/janssen";

struct Run {
  int status;
  std::string out, err;
};

std::string slurp(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// One directory per process: ctest runs the test cases of this file as parallel processes.
fs::path work_dir() {
  const fs::path d = fs::path(JANSSEN_BINARY_DIR) / "tests" / ("cmd_moments_work." + std::to_string(::getpid()));
  // Removed when the process exits.
  static const struct Cleanup {
    fs::path dir;
    ~Cleanup() {
      std::error_code ec;
      fs::remove_all(dir, ec);
    }
  } cleanup{d};
  fs::create_directories(d);
  return d;
}

Run run(const std::string& args) {
  const fs::path d = work_dir();
  const fs::path out = d / "stdout.txt", err = d / "stderr.txt";
  const std::string cmd = "'" + kExe + "' " + args + " >'" + out.string() + "' 2>'" + err.string() + "'";
  const int raw = std::system(cmd.c_str());
  const int status = WIFEXITED(raw) ? WEXITSTATUS(raw) : -1;
  return {status, slurp(out), slurp(err)};
}

fs::path write_input(const std::string& name, const std::string& text) {
  const fs::path p = work_dir() / name;
  std::ofstream(p) << text;
  return p;
}

std::vector<std::vector<std::string>> parse_csv(const std::string& text) {
  std::vector<std::vector<std::string>> rows;
  std::stringstream ss(text);
  std::string line;
  while (std::getline(ss, line)) {
    std::vector<std::string> f;
    std::stringstream ls(line);
    std::string v;
    while (std::getline(ls, v, ',')) f.push_back(v);
    rows.push_back(f);
  }
  return rows;
}

const char* kHeader = "lambda,kappa,x,dx,h,mean,var,cov,ma_mean,ma_var";

}  // namespace

TEST_CASE("janssen moments: the CSV form reproduces the reference table with 17 significant digits", "[validation]") {
  // Input: the five input columns of tests/data/ref_public.csv; expected: its five value columns.
  const auto ref = parse_csv(slurp(std::string(JANSSEN_TEST_DATA_DIR) + "/ref_public.csv"));
  std::string input = "lambda,kappa,x,dx,h\n";
  for (std::size_t i = 1; i < ref.size(); ++i)
    input += ref[i][0] + "," + ref[i][1] + "," + ref[i][2] + "," + ref[i][3] + "," + ref[i][4] + "\n";
  const fs::path in = write_input("ref_points.csv", input);
  const Run r = run("moments --input '" + in.string() + "'");
  REQUIRE(r.status == 0);
  CHECK(r.err.empty());
  const auto out = parse_csv(r.out);
  REQUIRE(out.size() == ref.size());
  std::string header;
  for (std::size_t c = 0; c < out[0].size(); ++c) header += (c ? "," : "") + out[0][c];
  CHECK(header == kHeader);
  for (std::size_t i = 1; i < out.size(); ++i) {
    REQUIRE(out[i].size() == 10);
    for (int c = 0; c < 5; ++c) CHECK(std::strtod(out[i][c].c_str(), nullptr) == std::strtod(ref[i][c].c_str(), nullptr));
    for (int c = 5; c < 10; ++c) {
      const double got = std::strtod(out[i][c].c_str(), nullptr), want = std::strtod(ref[i][c].c_str(), nullptr);
      INFO("row " << i << " column " << ref[0][c] << ": " << out[i][c] << " vs " << ref[i][c]);
      // The bounds of the closed forms (4e-15, covariance 4e-14): printing loses nothing.
      CHECK(std::fabs(got - want) <= (c == 7 ? 4e-14 : 4e-15) * std::fabs(want));
      // 17 significant digits: the mantissa has 17 digits unless trailing zeros were dropped by %g.
      if (out[i][c] != "0") {
        std::string digits;
        for (char ch : out[i][c].substr(0, out[i][c].find('e')))
          if (ch >= '0' && ch <= '9') digits += ch;
        digits.erase(0, digits.find_first_not_of('0'));
        CHECK(digits.size() <= 17);
        char buf[40];
        std::snprintf(buf, sizeof buf, "%.17g", got);
        CHECK(out[i][c] == buf);
      }
    }
  }
}

TEST_CASE("janssen moments: the single-point form matches the CSV form and defaults dx = h = 0.5", "[validation]") {
  const Run one = run("moments --lambda 6.577162629757786 --kappa 0.297 --x 5");
  REQUIRE(one.status == 0);
  const fs::path in = write_input("paper.csv", "lambda,kappa,x,dx,h\n6.577162629757786,0.297,5,0.5,0.5\n");
  const Run csv = run("moments --input '" + in.string() + "'");
  REQUIRE(csv.status == 0);
  CHECK(one.out == csv.out);
  const auto rows = parse_csv(one.out);
  REQUIRE(rows.size() == 2);
  const auto p = janssen::NoiseParameters::from_kappa_lambda(0.297, 6.577162629757786);
  CHECK(std::strtod(rows[1][6].c_str(), nullptr) == janssen::variance(p, 5.0));
  CHECK(std::strtod(rows[1][9].c_str(), nullptr) == janssen::window_variance(p, 5.0, 0.5));
  // lambda = inf: the deterministic limit (zero variance).
  const Run det = run("moments --lambda inf --kappa 0.297 --x 5 --dx 1 --h 2");
  REQUIRE(det.status == 0);
  const auto d = parse_csv(det.out);
  CHECK(d[1][0] == "inf");
  CHECK(d[1][6] == "0");
  CHECK(std::strtod(d[1][5].c_str(), nullptr) == janssen::janssen_classical(0.297, 5.0));
}

TEST_CASE("janssen moments: a bad row stops with its line and column named, non-zero exit and empty stdout",
          "[validation]") {
  struct Case {
    std::string text, expected;
  };
  const std::vector<Case> cases = {
      {"lambda,kappa,x,dx,h\n1,0.3,1,0.5,0.5\n1,0.3,abc,0.5,0.5\n", ":3: column 3 (x): 'abc' is not a number"},
      {"lambda,kappa,x,dx,h\n1,-0.3,1,0.5,0.5\n", ":2: column 2 (kappa): value -0.29999999999999999 is invalid"},
      {"lambda,kappa,x,dx,h\n1,0.3,1,0.5\n", ":2: column 5: expected 5 columns"},
      {"lambda,kappa,x,dx,h\n1,0.3,1,0.5,0.5,7\n", ":2: column 6: expected 5 columns"},
      {"lambda,kappa,x,dx,h\n0,0.3,1,0.5,0.5\n", ":2: column 1 (lambda)"},
      {"lambda,kappa,x,dx,h\nnan,0.3,1,0.5,0.5\n", ":2: column 1 (lambda)"},
      {"lambda,kappa,x,dx,h\n1,0.3,inf,0.5,0.5\n", ":2: column 3 (x)"},
      {"lambda,kappa,x,dx,h\n1,0.3,1,-2,0.5\n", ":2: column 4 (dx): value -2 is invalid: dx must satisfy x + dx > 0"},
      {"lambda,kappa,x,dx,h\n1,0.3,1,0.5,0\n", ":2: column 5 (h)"},
      {"lambda,kappa,x,dx,h\n1,0.3,1,0.5,\n", ":2: column 5 (h): empty value"},
      {"lambda,kappa,depth,dx,h\n1,0.3,1,0.5,0.5\n", ":1: column 3: header must be exactly"},
      {"", ":1: empty file"},
  };
  int i = 0;
  for (const auto& c : cases) {
    const fs::path in = write_input("bad" + std::to_string(i++) + ".csv", c.text);
    const Run r = run("moments --input '" + in.string() + "'");
    INFO("input:\n" << c.text << "stderr: " << r.err);
    CHECK(r.status != 0);
    CHECK(r.out.empty());
    CHECK(r.err.find(in.string() + c.expected) != std::string::npos);
  }
  const Run missing = run("moments --input '" + (work_dir() / "no_such_file.csv").string() + "'");
  CHECK(missing.status != 0);
  CHECK(missing.out.empty());
  CHECK(missing.err.find("no_such_file.csv") != std::string::npos);
  const Run bad_option = run("moments --lambda 1 --kappa 0.3 --x -1");
  CHECK(bad_option.status != 0);
  CHECK(bad_option.out.empty());
  CHECK(bad_option.err.find("option --x") != std::string::npos);
  const Run incomplete = run("moments --lambda 1 --kappa 0.3");
  CHECK(incomplete.status != 0);
  CHECK(incomplete.err.find("--x") != std::string::npos);
}

TEST_CASE("janssen moments: --output is written atomically and a failed run leaves no file", "[validation]") {
  const fs::path good = write_input("good.csv", "lambda,kappa,x,dx,h\n1,0.3,1,0.5,0.5\n");
  const fs::path bad = write_input("bad_late.csv", "lambda,kappa,x,dx,h\n1,0.3,1,0.5,0.5\n1,0.3,1,0.5,x\n");
  const fs::path target = work_dir() / "moments_out.csv";
  fs::remove(target);
  Run r = run("moments --input '" + bad.string() + "' --output '" + target.string() + "'");
  CHECK(r.status != 0);
  CHECK_FALSE(fs::exists(target));
  r = run("moments --input '" + good.string() + "' --output '" + target.string() + "'");
  REQUIRE(r.status == 0);
  CHECK(r.out.empty());
  CHECK(slurp(target).rfind(std::string(kHeader) + "\n", 0) == 0);
  r = run("moments --input '" + good.string() + "' --output '" + target.string() + "'");
  CHECK(r.status != 0);  // exists, no --force
  r = run("moments --input '" + good.string() + "' --output '" + target.string() + "' --force");
  CHECK(r.status == 0);
}

TEST_CASE("janssen moments: --help describes the command and its options", "[validation]") {
  const Run r = run("moments --help");
  CHECK(r.status == 0);
  for (const char* opt : {"--input", "--lambda", "--kappa", "--x", "--dx", "--h", "--output"})
    CHECK(r.out.find(opt) != std::string::npos);
}
