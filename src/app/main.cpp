// The armplan command: each subcommand is added by a function of its own
// (app/cli.hpp); this parses the command line and runs the one given.
#include <CLI/CLI.hpp>

#include <iostream>
#include <vector>

#include "app/cli.hpp"
#include "armplan/core/input_error.hpp"
#include "armplan/runner/runner.hpp"

int main(int argc, char** argv) {
  using namespace armplan;
  using namespace armplan::cli;
  CLI::App app{"armplan: point-to-point trajectories for planar robot arms, many optimizers"};
  app.require_subcommand(1);
  app.set_help_all_flag("--help-all");
  std::vector<Command> commands;
  add_solve_commands(app, commands);
  add_paper_command(app, commands);
  add_bench_commands(app, commands);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    if (e.get_exit_code() == 0) return app.exit(e);  // --help
    report_error(e.what());
    return 2;
  }
  try {
    for (const Command& c : commands) {
      if (!*c.app) continue;
      if (bench::mpi_launched() && !c.under_mpi)
        throw InputError("under mpirun only `armplan bench` and `armplan references` run (every "
                         "rank would do the whole command)");
      return c.run();
    }
  } catch (const InputError& e) {
    report_error(e.what());
    return 2;
  } catch (const std::exception& e) {
    // Not an error of the input: every rank says its own.
    std::cerr << "armplan: error: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
