#include "commands.hpp"

namespace janssen::cli {

void register_commands(CLI::App& app) {
  add_moments_command(app);
  register_fill(app);
  register_measure(app);
  register_simulate(app);
  add_pipeline_command(app);
  register_estimate(app);
  register_ensemble(app);
  register_import_lammps(app);
  register_export(app);
  register_structure(app);
  register_study(app);
}

}  // namespace janssen::cli
