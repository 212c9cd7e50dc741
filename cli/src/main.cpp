// The `janssen` command line: one subcommand per stage of the project's data flow.
#include <exception>
#include <iostream>

#include <CLI/CLI.hpp>

#include "commands.hpp"
#include "janssen_version.hpp"

int main(int argc, char** argv) {
  CLI::App app{"janssen: stochastic Janssen silo-pressure model, DEM silo filling and estimation"};
  app.set_version_flag("--version", std::string("janssen ") + JANSSEN_VERSION);
  app.require_subcommand(1);
  janssen::cli::register_commands(app);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  } catch (const std::exception& e) {
    std::cerr << "janssen: error: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
