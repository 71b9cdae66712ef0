// compass-eval's subcommands register themselves: each cmd_<name>.cpp ends with one
// COMPASS_EVAL_COMMAND(...) line and CMake picks the file up, so adding a subcommand touches no
// other file. Each declares its own arguments on a CLI11 subcommand, so each has its own --help.
#pragma once

#include <CLI/CLI.hpp>
#include <cstdint>
#include <functional>
#include <span>
#include <string>
#include <string_view>

#include "sim/error_model.hpp"

namespace compass::eval {

// Declares the subcommand's arguments on `app` and returns what runs it once they are parsed
// (the process exit code).
using SetupFn = std::function<int()> (*)(CLI::App& app);

struct Command {
  std::string_view name;
  std::string_view description;  // one line for compass-eval --help
  SetupFn setup;
};

// Registered commands, in registration order.
std::span<const Command> commands();

struct CommandRegistrar {
  CommandRegistrar(std::string_view name, std::string_view description, SetupFn setup);
};

// The options the simulated-unit subcommands (calibration, thermal, turntable) share.
struct SimUnitOptions {
  std::uint64_t seed{1};
  bool json{false};
  bool firmware{true};  // --pipeline firmware (the real firmware core) or models
  sim::ErrorSpec errors{};
};
void add_sim_unit_options(CLI::App& app, SimUnitOptions& o);

}  // namespace compass::eval

#define COMPASS_EVAL_COMMAND(name, description, setup) \
  static const ::compass::eval::CommandRegistrar compass_eval_registrar_##name{#name, description, setup}
