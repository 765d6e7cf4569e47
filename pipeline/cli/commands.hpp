#pragma once

#include <CLI/CLI.hpp>

namespace bullseye::cli {

// Each command adds its subcommand to the app; its callback does the work and
// throws on failure. Exceptions are caught once, in main().
void addDoctorCommand(CLI::App& app);
void addPhantomCommand(CLI::App& app);
void addInspectCommand(CLI::App& app);
void addEvaluateCommand(CLI::App& app);
void addExperimentCommand(CLI::App& app);
void addRenderCommand(CLI::App& app);
// Commands whose exit status depends on the outcome set exit_code.
void addPlanCommand(CLI::App& app, int& exit_code);
void addVerifyCommand(CLI::App& app, int& exit_code);
// Phantom -> plan -> report and exports, in one folder; prints the report's path.
void addDemoCommand(CLI::App& app, int& exit_code);

}  // namespace bullseye::cli
