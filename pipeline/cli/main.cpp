#include <CLI/CLI.hpp>

#include <exception>
#include <iostream>

#include "cli/commands.hpp"
#include "cli/exit_codes.hpp"
#include "errors.hpp"
#include "formats/staged_output.hpp"
#include "offscreen_context.hpp"
#include "version.hpp"

int main(int argc, char** argv) {
  // Before any thread starts: an interrupted run removes its staging folders and locks.
  bullseye::pipeline::installInterruptCleanup();
  CLI::App app{
      "bullseye: robust start positions for steerable-needle lung biopsy (research use only)"};
  app.set_version_flag("--version", "bullseye " + bullseye::softwareVersion() + " (" +
                                        bullseye::softwareCommit() + ")");
  app.require_subcommand(1);
  bullseye::cli::addDoctorCommand(app);
  bullseye::cli::addPhantomCommand(app);
  bullseye::cli::addInspectCommand(app);
  bullseye::cli::addEvaluateCommand(app);
  bullseye::cli::addExperimentCommand(app);
  bullseye::cli::addRenderCommand(app);
  int exit_code = bullseye::cli::kExitOk;
  bullseye::cli::addPlanCommand(app, exit_code);
  bullseye::cli::addVerifyCommand(app, exit_code);
  bullseye::cli::addDemoCommand(app, exit_code);

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int code = app.exit(e);
    return code == 0 ? bullseye::cli::kExitOk : bullseye::cli::kExitBadInput;
  } catch (const bullseye::InputError& e) {
    std::cerr << "bullseye: error: " << e.what() << '\n';
    return bullseye::cli::kExitBadInput;
  } catch (const bullseye::OutputError& e) {
    std::cerr << "bullseye: error: " << e.what() << '\n';
    return bullseye::cli::kExitInternalError;
  } catch (const bullseye::render::RenderError& e) {
    std::cerr << "bullseye: rendering error: " << e.what() << '\n';
    return bullseye::cli::kExitInternalError;
  } catch (const std::exception& e) {
    std::cerr << "bullseye: internal error: " << e.what() << '\n';
    return bullseye::cli::kExitInternalError;
  }
  return exit_code;
}
