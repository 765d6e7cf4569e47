#include <chrono>
#include <iostream>
#include <memory>
#include <string>

#include "cli/commands.hpp"
#include "formats/staged_output.hpp"
#include "ingest/phantom.hpp"

namespace bullseye::cli {

namespace {

struct PhantomCommandOptions {
  std::string out;
  std::uint64_t seed = 1;
  std::string size = "small";
  bool no_dicom = false;
  bool force = false;
};

void runPhantom(const PhantomCommandOptions& o) {
  const auto start = std::chrono::steady_clock::now();
  pipeline::PhantomOptions options;
  options.seed = o.seed;
  options.size = pipeline::parsePhantomSize(o.size);
  options.write_dicom = !o.no_dicom;
  pipeline::StagedOutput output(o.out, "phantom", o.force);
  const pipeline::Phantom phantom = pipeline::generatePhantom(options);
  pipeline::writePhantom(phantom, output.dir(), options);
  output.commit();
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
  cmd->add_option("--out", options->out, "Output folder (replaced only if bullseye wrote it)")
      ->required();
  cmd->add_option("--seed", options->seed, "Random seed (deterministic output per seed)")
      ->capture_default_str();
  cmd->add_option("--size", options->size, "small (1.6 mm voxels, fast) or full (0.7 mm voxels)")
      ->check(CLI::IsMember({"small", "full"}))
      ->capture_default_str();
  cmd->add_flag("--no-dicom", options->no_dicom, "Skip the DICOM series");
  cmd->add_flag("--force", options->force,
                "If --out holds files bullseye did not write, move them aside instead of "
                "refusing");
  cmd->callback([options] { runPhantom(*options); });
}

}  // namespace bullseye::cli
