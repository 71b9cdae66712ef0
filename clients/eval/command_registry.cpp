#include "command_registry.hpp"

#include <vector>

#include "sim_pipeline.hpp"

namespace compass::eval {
namespace {
// Function-local so registration from other translation units' static initialisers is safe.
std::vector<Command>& registry() {
  static std::vector<Command> list;
  return list;
}
}  // namespace

std::span<const Command> commands() { return registry(); }

CommandRegistrar::CommandRegistrar(std::string_view name, std::string_view description, SetupFn setup) {
  registry().push_back(Command{name, description, setup});
}

void add_sim_unit_options(CLI::App& app, SimUnitOptions& o) {
  app.add_option("--seed", o.seed, "the simulated unit: its sensor errors are drawn from this seed")->capture_default_str();
  app.add_flag("--json", o.json, "JSON lines only on stdout (one per row, then a summary); without: the report");
  app.add_option_function<std::string>(
         "--pipeline", [&o](const std::string& v) { o.firmware = v == "firmware"; },
         "firmware: the models feed the real firmware core, whose frames reach the host; models: the drivers read "
         "the models directly and the device's estimator is emulated")
      ->check(CLI::IsMember({"firmware", "models"}))
      ->default_str("firmware");
  app.add_option_function<std::vector<std::string>>(
         "--without",
         [&o](const std::vector<std::string>& names) {
           for (const auto& n : names) disable_error(o.errors, n);
         },
         std::string("leave one error source out of the simulated unit (repeatable): ") + kErrorNames)
      ->check(CLI::Validator(
          [](std::string& name) -> std::string {
            sim::ErrorSpec probe{};
            return disable_error(probe, name) ? std::string() : "unknown error source '" + name + "'";
          },
          "ERROR_SOURCE"));
}

}  // namespace compass::eval
