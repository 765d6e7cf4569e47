#include "cli/plan_flags.hpp"

#include <stdexcept>

namespace bullseye::cli {

void PlanOptionFlags::add(CLI::App& command, const std::string& flag, const std::string& key,
                          const std::string& note) {
  const pipeline::PlanOption* option = nullptr;
  for (const auto& o : pipeline::planOptions())
    if (o.key == key)
      option = &o;
  if (option == nullptr)
    throw std::logic_error("no planning option " + key);
  flags_.push_back(std::make_unique<Flag>(Flag{flag, key, ""}));
  std::string help = option->meaning + "; " + option->range();
  if (!note.empty())
    help += " (" + note + ")";
  command.add_option(flag, flags_.back()->value, help);
}

void PlanOptionFlags::apply(pipeline::PlanJobOptions& options) const {
  for (const auto& f : flags_) {
    if (!f->value.empty())
      pipeline::setPlanOption(options, f->key, f->value, f->flag + ": planner.");
  }
}

}  // namespace bullseye::cli
