#pragma once
// `janssen study` (docs/studies.md): one ensemble per level of a design over scene keys, every
// level on the same realization seeds (common random numbers), and per quantity the paired
// difference of each level to the baseline with its SE, a paired t test and Holm-adjusted p-values.
//
// Levels: factorial = every combination of the --vary values (the first value of each key varies
// slowest); oat (one factor at a time) = the baseline (the first value of every key) and, for each
// key, each further value with the other keys at their first. The baseline is the first level.
// Level L of scene S is S with the --set overrides and then L's settings applied (scene.hpp);
// realization i has the same seed at every level (ensemble.hpp), unless `seed` itself is varied.
#include <filesystem>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "ensemble.hpp"
#include "scene.hpp"

namespace janssen::cli {

struct StudyFactor {
  std::string key;
  std::vector<std::string> values;
};
// "KEY=v1,v2,...": std::runtime_error naming `arg` without '=', with an empty or repeated value.
StudyFactor parse_vary(const std::string& arg);

enum class StudyDesign { factorial, oat };

struct StudyLevel {
  std::string name;                    // "k1=v1,k2=v2" (oat: the one key changed; the baseline: every key)
  std::string folder;                  // DIR/levels/<folder>
  std::string factor;                  // oat: the key this level changes ("" for the baseline and factorial levels)
  std::vector<SceneOverride> settings; // one per factor, in --vary order
};

// The levels of the design, baseline first. Throws std::runtime_error for no factor or a key given twice.
std::vector<StudyLevel> study_levels(const std::vector<StudyFactor>& factors, StudyDesign design);

// A folder name for a level: [A-Za-z0-9._=,+-] kept, anything else '_'; long names shortened
// with a hash so they stay unique.
std::string level_folder_name(const std::string& name);

struct StudyInput {
  std::filesystem::path out;           // DIR
  std::string scene_name;
  std::string command;
  StudyDesign design = StudyDesign::factorial;
  int realizations = 0;
  std::vector<StudyFactor> factors;
  std::vector<StudyLevel> levels;
  std::vector<Scene> scenes;           // effective scene of each level
  std::vector<RealizationOutcome> outcomes;  // of every task (any order)
  std::vector<std::string> outcome_levels;   // level name of each outcome
};

// Analyses every level (analyse_ensemble in its folder, plus the per-realization filling
// quantities) and writes DIR/study.json, study_levels.csv, study_comparisons.csv and
// study_realizations.csv. Returns the content of study.json.
nlohmann::json analyse_study(const StudyInput& input);

// DIR/study.md from study.json's content; `figures` are the PNG files present (else `figures_note` says why).
void write_study_markdown(const StudyInput& input, const nlohmann::json& study, const std::vector<std::string>& figures,
                          const std::string& figures_note);

// The quantities compared per level (estimates and filling quantities), in report order.
const std::vector<std::string>& study_quantities();

}  // namespace janssen::cli
