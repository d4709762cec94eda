// biodyn: the command-line front end of the runtime. Each command is a
// function in a file of its own (cli.hpp lists them); this file dispatches.
//
// Bad input gives one line "biodyn: error: ..." on stderr and exit status 1
// (2 for a malformed command line).
#include <iostream>
#include <string>

#include "cli.hpp"

namespace {

using namespace biodyn::cli;

constexpr const char* kUsage =
    "usage: biodyn models [--json]\n"
    "       biodyn describe MODEL [--json]\n"
    "       biodyn eval MODEL [--q NAME=VALUE,...] [--qd NAME=VALUE,...] [--u NAME=VALUE,...]\n"
    "                         [--param NAME=VALUE,...] [--preset NAME] [--degrees] [--json]\n"
    "       biodyn simulate MODEL [--q ...] [--qd ...] [--u NAME=VALUE,... | --inputs SCHEDULE.yaml]\n"
    "                         [--t-end T] [--until NAME=VALUE,...] [--rtol R] [--atol A] [--interval DT]\n"
    "                         [--out CSV] [--plot PNG] [--animation GIF] [--max-rows N] [--param ...]\n"
    "                         [--preset ...] [--degrees] [--json]\n"
    "       biodyn studies\n"
    "       biodyn study NAME [--out DIR] [--preset NAME,...] [--param NAME=VALUE,...] [--degrees]\n"
    "                         [--set KEY=VALUE,...] [--model MODEL] [--json]\n"
    "       biodyn optimize PROBLEM.yaml [--out PREFIX] [--intervals N] [--guess CSV] [--repeat N]\n"
    "                         [--progress no] [--json]\n"
    "       biodyn sweep SWEEP.yaml [--out DIR] [--jobs N] [--shard I/N] [--max-points N]\n"
    "       biodyn sweep --merge DIR... [--out CSV]\n";

}  // namespace

int main(int argc, char** argv) {
  try {
    if (argc < 2) throw UsageError("no command given");
    const std::string command = argv[1];
    if (command == "--help" || command == "help") {
      std::cout << kUsage;
      return 0;
    }
    if (command == "models") return command_models(parse_options(argc, argv, 2, {}));
    if (command == "describe") return command_describe(parse_options(argc, argv, 2, {"--preset", "--param"}));
    if (command == "eval")
      return command_eval(parse_options(argc, argv, 2, {"--q", "--qd", "--u", "--param", "--preset"}));
    if (command == "studies") return command_studies();
    if (command == "simulate")
      return command_simulate(parse_options(
          argc, argv, 2, {"--q", "--qd", "--u", "--param", "--preset", "--t-end", "--until", "--rtol", "--atol",
                          "--interval", "--out", "--inputs", "--plot", "--animation", "--max-rows"}));
    if (command == "optimize")
      return command_optimize(parse_options(argc, argv, 2, {"--out", "--intervals", "--guess", "--progress", "--repeat"}));
    if (command == "study")
      return command_study(parse_options(argc, argv, 2, {"--out", "--preset", "--param", "--set", "--model"}));
    if (command == "sweep")
      return command_sweep(parse_options(argc, argv, 2, {"--out", "--jobs", "--shard", "--merge", "--max-points"}));
    throw UsageError("unknown command '" + command + "'");
  } catch (const UsageError& e) {
    std::cerr << "biodyn: error: " << e.what() << " (biodyn --help shows the usage)\n";
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "biodyn: error: " << e.what() << "\n";
    return 1;
  }
}
