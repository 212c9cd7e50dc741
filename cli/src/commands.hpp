#pragma once
// Each subcommand of the `janssen` program lives in its own cmd_<name>.cpp and registers itself
// here. A command's callback throws on error; main() turns the exception into a message on stderr
// and exit code 1 (2 for command-line usage errors).
#include <CLI/CLI.hpp>

namespace janssen::cli {

void add_moments_command(CLI::App& app);   // janssen moments (cmd_moments.cpp)
void register_simulate(CLI::App& app);     // janssen simulate (cmd_simulate.cpp)
void register_fill(CLI::App& app);         // janssen fill (cmd_fill.cpp)
void register_measure(CLI::App& app);      // janssen measure (cmd_measure.cpp)
void register_estimate(CLI::App& app);     // janssen estimate (cmd_estimate.cpp)
void add_pipeline_command(CLI::App& app);  // janssen pipeline (cmd_pipeline.cpp)
void register_ensemble(CLI::App& app);     // janssen ensemble (cmd_ensemble.cpp)
void register_import_lammps(CLI::App& app); // janssen import-lammps (cmd_import_lammps.cpp)
void register_export(CLI::App& app);       // janssen export (cmd_export.cpp)
void register_structure(CLI::App& app);    // janssen structure (cmd_structure.cpp)
void register_study(CLI::App& app);        // janssen study (cmd_study.cpp)

// All of the above on `app`, in the order of `janssen --help` (commands.cpp).
void register_commands(CLI::App& app);

}  // namespace janssen::cli
