// `janssen moments`: closed-form moments of S(x) at given points (docs/theory.md).
//
//   janssen moments --input points.csv [--output FILE [--force]]
//   janssen moments --lambda L --kappa K --x X [--dx D] [--h H]
//
// Input CSV: header `lambda,kappa,x,dx,h`, one point per line (lambda may be `inf`, the
// deterministic limit). Output CSV (stdout unless --output):
//   lambda,kappa,x,dx,h,mean,var,cov,ma_mean,ma_var
// mean = E S(x), var = Var S(x), cov = Cov[S(x), S(x + dx)], ma_mean and ma_var = mean and
// variance of the window average (1/h) int_x^{x+h} G S. Every value has 17 significant digits.
// The whole input is read and evaluated before anything is written: a bad row stops with an
// error naming the file, line and column, and nothing is printed.
#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <iostream>
#include <memory>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "cli_common.hpp"
#include "commands.hpp"
#include "janssen/moments.hpp"

namespace janssen::cli {

namespace {

// Defaults of the single-point form: the paper's window length h = 0.5 (section 4, Tables 2-3)
// and the same lag dx = 0.5.
constexpr double kDefaultDx = 0.5;
constexpr double kDefaultH = 0.5;

const char* const kInputHeader = "lambda,kappa,x,dx,h";
const char* const kOutputHeader = "lambda,kappa,x,dx,h,mean,var,cov,ma_mean,ma_var";
const char* const kColumns[5] = {"lambda", "kappa", "x", "dx", "h"};

struct Point {
  double lambda, kappa, x, dx, h;
};

std::string trim(const std::string& s) {
  const auto b = s.find_first_not_of(" \t\r");
  if (b == std::string::npos) return "";
  const auto e = s.find_last_not_of(" \t\r");
  return s.substr(b, e - b + 1);
}

// Parses a whole field as a double (strtod syntax, "inf"/"nan" included); throws a message
// without location (the caller adds it).
double parse_number(const std::string& text) {
  const std::string t = trim(text);
  if (t.empty()) throw std::invalid_argument("empty value");
  errno = 0;
  char* end = nullptr;
  const double v = std::strtod(t.c_str(), &end);
  if (end != t.c_str() + t.size()) throw std::invalid_argument("'" + t + "' is not a number");
  if (errno == ERANGE && std::isinf(v)) throw std::invalid_argument("'" + t + "' overflows a double");
  return v;
}

// Domain of one column; returns an empty string when valid, else the constraint violated.
std::string column_problem(int column, double v, const Point& p) {
  switch (column) {
    case 0:
      return v > 0 ? "" : "lambda must be > 0 or inf";
    case 1:
      return std::isfinite(v) && v > 0 ? "" : "kappa must be finite and > 0";
    case 2:
      return std::isfinite(v) && v > 0 ? "" : "x must be finite and > 0";
    case 3:
      if (!std::isfinite(v)) return "dx must be finite";
      return p.x + v > 0 ? "" : "dx must satisfy x + dx > 0";
    default:
      return std::isfinite(v) && v > 0 ? "" : "h must be finite and > 0";
  }
}

void set_column(Point& p, int column, double v) {
  double* fields[5] = {&p.lambda, &p.kappa, &p.x, &p.dx, &p.h};
  *fields[column] = v;
}

std::string evaluate(const Point& pt) {
  const auto p = NoiseParameters::from_kappa_lambda(pt.kappa, pt.lambda);
  const double values[10] = {pt.lambda,
                             pt.kappa,
                             pt.x,
                             pt.dx,
                             pt.h,
                             mean(p, pt.x),
                             variance(p, pt.x),
                             covariance_lag(p, pt.x, pt.dx),
                             window_mean(p, pt.x, pt.h),
                             window_variance(p, pt.x, pt.h)};
  std::string line;
  for (int i = 0; i < 10; ++i) {
    if (i) line += ',';
    line += format_double(values[i]);
  }
  return line + '\n';
}

// Reads and evaluates every row; throws std::runtime_error "<file>:<line>: column <c> (<name>): ...".
std::string evaluate_csv(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error("cannot open input file " + path);
  std::string out = std::string(kOutputHeader) + '\n';
  std::string line;
  if (!std::getline(in, line)) throw std::runtime_error(path + ":1: empty file, expected the header " + kInputHeader);
  if (trim(line) != kInputHeader) {
    // Name the first header column that differs.
    std::stringstream ss(trim(line));
    std::string name;
    int c = 0;
    while (std::getline(ss, name, ',') && c < 5 && trim(name) == kColumns[c]) ++c;
    throw std::runtime_error(path + ":1: column " + std::to_string(c + 1) + ": header must be exactly '" +
                             kInputHeader + "', got '" + trim(line) + "'");
  }
  long line_no = 1;
  while (std::getline(in, line)) {
    ++line_no;
    if (trim(line).empty()) continue;
    const std::string where = path + ":" + std::to_string(line_no) + ": ";
    std::vector<std::string> fields;
    {
      std::stringstream ss(line);
      std::string f;
      while (std::getline(ss, f, ',')) fields.push_back(f);
      if (!line.empty() && line.back() == ',') fields.emplace_back();
    }
    if (fields.size() != 5)
      throw std::runtime_error(where + "column " + std::to_string(std::min<std::size_t>(fields.size(), 5) + 1) +
                               ": expected 5 columns (" + kInputHeader + "), found " + std::to_string(fields.size()));
    Point pt{};
    for (int c = 0; c < 5; ++c) {
      const std::string col = where + "column " + std::to_string(c + 1) + " (" + kColumns[c] + "): ";
      double v;
      try {
        v = parse_number(fields[c]);
      } catch (const std::invalid_argument& e) {
        throw std::runtime_error(col + e.what());
      }
      const std::string problem = column_problem(c, v, pt);
      if (!problem.empty()) throw std::runtime_error(col + "value " + format_double(v) + " is invalid: " + problem);
      set_column(pt, c, v);
    }
    try {
      out += evaluate(pt);
    } catch (const std::exception& e) {
      throw std::runtime_error(where + e.what());
    }
  }
  if (in.bad()) throw std::runtime_error("reading " + path + " failed");
  return out;
}

double parse_option(const std::string& option, const std::string& text) {
  try {
    return parse_number(text);
  } catch (const std::invalid_argument& e) {
    throw std::runtime_error("option " + option + ": " + e.what());
  }
}

struct MomentsOptions {
  std::string input, output;
  bool force = false;
  std::string lambda, kappa, x, dx, h;
};

void run(const MomentsOptions& o, const CLI::App& cmd) {
  std::string text;
  if (!o.input.empty()) {
    text = evaluate_csv(o.input);
  } else {
    if (cmd.count("--lambda") == 0 || cmd.count("--kappa") == 0 || cmd.count("--x") == 0)
      throw std::runtime_error("give --input FILE, or all of --lambda, --kappa and --x");
    Point pt{};
    const std::string texts[5] = {o.lambda, o.kappa, o.x, o.dx.empty() ? format_double(kDefaultDx) : o.dx,
                                  o.h.empty() ? format_double(kDefaultH) : o.h};
    for (int c = 0; c < 5; ++c) {
      const std::string opt = std::string("--") + kColumns[c];
      const double v = parse_option(opt, texts[c]);
      const std::string problem = column_problem(c, v, pt);
      if (!problem.empty()) throw std::runtime_error("option " + opt + ": value " + format_double(v) + " is invalid: " + problem);
      set_column(pt, c, v);
    }
    text = std::string(kOutputHeader) + '\n' + evaluate(pt);
  }
  if (o.output.empty()) {
    std::cout << text << std::flush;
    if (!std::cout) throw std::runtime_error("writing to stdout failed");
  } else {
    write_file_atomically(o.output, o.force, [&](std::ostream& os) { os << text; });
  }
}

}  // namespace

void add_moments_command(CLI::App& app) {
  auto opts = std::make_shared<MomentsOptions>();
  CLI::App* cmd = app.add_subcommand(
      "moments",
      "Closed-form moments of S(x): mean, var, cov = Cov[S(x), S(x+dx)], window mean and variance over [x, x+h]");
  auto* input = cmd->add_option("--input", opts->input, "CSV file with header lambda,kappa,x,dx,h (lambda may be inf)");
  cmd->add_option("--output", opts->output, "write the CSV to this file (atomically) instead of stdout");
  cmd->add_flag("--force", opts->force, "replace an existing --output file");
  auto* lambda = cmd->add_option("--lambda", opts->lambda, "single point: lambda = kappa / I (> 0, or inf)");
  auto* kappa = cmd->add_option("--kappa", opts->kappa, "single point: kappa, the mean of G (> 0)");
  auto* x = cmd->add_option("--x", opts->x, "single point: depth x = depth / R (> 0)");
  auto* dx = cmd->add_option("--dx", opts->dx, "single point: covariance lag, x + dx > 0 (default 0.5)");
  auto* h = cmd->add_option("--h", opts->h, "single point: window length (> 0, default 0.5, the paper's h)");
  for (auto* o : {lambda, kappa, x, dx, h}) input->excludes(o);
  cmd->callback([opts, cmd] { run(*opts, *cmd); });
}

}  // namespace janssen::cli
