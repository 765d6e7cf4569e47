#pragma once

#include <CLI/CLI.hpp>

namespace bullseye::cli {

// Each command adds its subcommand to the app; its callback does the work and
// throws on failure. Exceptions are caught once, in main().
void addDoctorCommand(CLI::App& app);

}  // namespace bullseye::cli
