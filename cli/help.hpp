// The commands of `biodyn` and their options, in one table (help.cpp): the
// usage, each `biodyn COMMAND --help`, and the options parse_options accepts
// all come from it. A new command adds one entry there and one line in
// main.cpp's dispatch.
#pragma once

#include <string>
#include <string_view>
#include <vector>

namespace biodyn::cli {

struct OptionHelp {
  const char* name;     ///< "--q"
  const char* value;    ///< "NAME=VALUE,..." for an option that takes a value, nullptr for a flag
  const char* meaning;  ///< one line
};

struct CommandHelp {
  const char* name;      ///< "eval"
  const char* operands;  ///< "MODEL"
  const char* summary;   ///< one line
  std::vector<OptionHelp> options;
  std::vector<const char*> examples;
};

/// Every command, in the order the usage lists them.
const std::vector<CommandHelp>& commands();

/// The command named `name`; a UsageError naming the closest commands otherwise.
const CommandHelp& find_command(std::string_view name);

/// `biodyn --help`: one line per command.
std::string usage();

/// `biodyn COMMAND --help`: the synopsis, each option with its meaning, examples.
std::string command_help(const CommandHelp& command);

/// The project's version and the kernel ABI (`biodyn --version`).
std::string version();

}  // namespace biodyn::cli
