#include <chrono>
#include <iostream>
#include <memory>
#include <string>

#include "cli/commands.hpp"
#include "phantom.hpp"

namespace bullseye::cli {

namespace {

struct PhantomCommandOptions {
  std::string out;
  std::uint64_t seed = 1;
  std::string size = "small";
  bool no_dicom = false;
};

void runPhantom(const PhantomCommandOptions& o) {
  const auto start = std::chrono::steady_clock::now();
  pipeline::PhantomOptions options;
  options.seed = o.seed;
  options.size = pipeline::parsePhantomSize(o.size);
  options.write_dicom = !o.no_dicom;
  const pipeline::Phantom phantom = pipeline::generatePhantom(options);
  pipeline::writePhantom(phantom, o.out, options);
  const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  std::cout << "Wrote a " << o.size << " phantom (seed " << o.seed << ", "
            << phantom.ct.grid.describe() << ", " << phantom.airway_branches.size()
            << " airway branches, " << phantom.vessel_branches.size() << " vessel branches, "
            << phantom.nodule_list.size() << " nodules) to " << o.out << " in "
            << static_cast<int>(s * 1000) << " ms; case file " << o.out << "/case.yaml\n";
}

}  // namespace

void addPhantomCommand(CLI::App& app) {
  auto options = std::make_shared<PhantomCommandOptions>();
  CLI::App* cmd = app.add_subcommand(
      "phantom", "Generate a synthetic chest CT with label maps and a ready case.yaml");
  cmd->add_option("--out", options->out, "Output folder (replaced if it holds an earlier phantom)")
      ->required();
  cmd->add_option("--seed", options->seed, "Random seed (deterministic output per seed)")
      ->capture_default_str();
  cmd->add_option("--size", options->size, "small (1.6 mm voxels, fast) or full (0.7 mm voxels)")
      ->check(CLI::IsMember({"small", "full"}))
      ->capture_default_str();
  cmd->add_flag("--no-dicom", options->no_dicom, "Skip the DICOM series");
  cmd->callback([options] { runPhantom(*options); });
}

}  // namespace bullseye::cli
