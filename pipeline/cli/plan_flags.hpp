#pragma once

#include <memory>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "formats/plan_options.hpp"

namespace bullseye::cli {

// Command-line flags for planning options (plan_options.hpp): each flag's help and
// its validation come from the option's one declaration, so a flag and the case
// file's `planner.KEY` accept the same values and say the same thing when they don't.
class PlanOptionFlags {
 public:
  // Adds --FLAG for the option `key`; `note` ends the help ("default: case, else 10").
  void add(CLI::App& command, const std::string& flag, const std::string& key,
           const std::string& note);
  // Applies the flags given over `options`; throws bullseye::InputError for a bad value.
  void apply(pipeline::PlanJobOptions& options) const;

 private:
  struct Flag {
    std::string flag;
    std::string key;
    std::string value;
  };
  std::vector<std::unique_ptr<Flag>> flags_;  // stable addresses: CLI11 writes into value
};

}  // namespace bullseye::cli
