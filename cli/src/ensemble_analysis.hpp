#pragma once
// `janssen ensemble`'s analysis files: reads the realizations of DIR, hands them to
// janssen::estimation::analyse_ensemble (estimation/ensemble.hpp: pooling, Cochran's Q, the spread
// test; docs/ensemble.md) and writes the tables, the JSON and the markdown report.
#include <cstdint>
#include <filesystem>
#include <string>
#include <utility>
#include <vector>

#include "janssen/estimation/ensemble.hpp"
#include "scene.hpp"

namespace janssen::cli {

using estimation::DepthTest;
using estimation::PooledEstimate;
using EnsembleAnalysisOptions = estimation::EnsembleOptions;

struct EnsembleSummary {
  int realizations = 0;  // analysed (complete) realizations
  int estimated = 0;     // of those, with estimates
  std::vector<int> missing;  // indices < count without a complete realization
  std::vector<std::pair<int, std::string>> unestimated;  // complete, estimation failed: index, message
  std::vector<PooledEstimate> pooled;
  std::vector<DepthTest> tests;
  std::vector<DepthTest> top_tests;  // in the top layer, outside the verdict
  int flagged = 0;                   // estimated but flagged (Janssen fit rejected or runaway), not pooled
  std::vector<std::pair<int, std::string>> flagged_list;  // index, why
  double x_lo = 0, x_hi = 0;  // common depth range of the sections
  bool tested = false;        // false: fewer than 2 realizations or no model (see note)
  bool consistent = false;    // every test p >= alpha / (2K)
  double min_p = 1;
  std::string note;
};

// Reads the complete realizations 0 ... count-1 of DIR (realization_dir), writes in DIR
//   realizations.csv  one row per realization: seed, filling scalars, estimates and their SEs
//   pooled.csv        one row per parameter (PooledEstimate)
//   functions_S.csv   x, n, mean, sd of S(x) over the realizations, model mean and sd
//   functions_windows.csv  window start and centre, K S and K: ensemble mean, sd, model mean, sd
//   profiles_S.csv, profiles_windows.csv  the same functions per realization (long format)
//   consistency.csv   the depth tests
//   ensemble.json     all of the above but the profiles (no timings: identical for any jobs/ranks)
// Throws std::runtime_error when no realization is complete.
EnsembleSummary analyse_ensemble(const std::filesystem::path& out, const Scene& base, int count,
                                 const EnsembleAnalysisOptions& options);

// DIR/ensemble.md from the summary; `figures` lists the PNG files present (empty: `figures_note`
// says why there are none).
void write_ensemble_markdown(const std::filesystem::path& out, const Scene& base, int count,
                             const EnsembleSummary& summary, const EnsembleAnalysisOptions& options,
                             const std::string& command, const std::vector<std::string>& figures,
                             const std::string& figures_note);

}  // namespace janssen::cli
