// biodyn: the command-line front end of the runtime. Each command is a
// function in a file of its own (cli.hpp lists them); this file dispatches.
//
// Bad input gives one line on stderr, "FILE:LINE:COL: error: ..." for a
// place in an input file and "biodyn: error: ..." otherwise, and exit status
// 1 (2 for a malformed command line). Control characters in a message are
// escaped, so it stays one line whatever an input held.
#include <iostream>
#include <new>
#include <string>

#include "cli.hpp"

namespace {

using namespace biodyn::cli;
using biodyn::escape_control;
using biodyn::quote;

constexpr const char* kUsage =
    "usage: biodyn models [--json]\n"
    "       biodyn describe MODEL [--json]\n"
    "       biodyn eval MODEL [--q NAME=VALUE,...] [--qd NAME=VALUE,...] [--u NAME=VALUE,...]\n"
    "                         [--param NAME=VALUE,...] [--preset NAME] [--degrees] [--json]\n"
    "       biodyn simulate MODEL [--q ...] [--qd ...] [--u NAME=VALUE,... | --inputs SCHEDULE.yaml]\n"
    "                         [--t-end T] [--until NAME=VALUE,...] [--rtol R] [--atol A] [--interval DT]\n"
    "                         [--out CSV] [--plot PNG] [--animation GIF] [--max-rows N] [--param ...]\n"
    "                         [--preset ...] [--degrees] [--json]\n"
    "       biodyn studies [--json]\n"
    "       biodyn study NAME [--out DIR] [--name NAME] [--preset NAME,...] [--param NAME=VALUE,...] [--degrees]\n"
    "                         [--set KEY=VALUE,...] [--model MODEL] [--json]\n"
    "       biodyn optimize PROBLEM.yaml [--out PREFIX] [--intervals N] [--guess CSV] [--repeat N]\n"
    "                         [--progress no] [--json]\n"
    "       biodyn sweep SWEEP.yaml [--out DIR] [--jobs N] [--shard I/N] [--max-points N]\n"
    "       biodyn sweep --merge DIR... [--out CSV]\n"
    "       biodyn check MODEL [--seed N] [--samples N] [--preset ...] [--param ...] [--json]\n";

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
    if (command == "studies") return command_studies(parse_options(argc, argv, 2, {}));
    if (command == "simulate")
      return command_simulate(parse_options(
          argc, argv, 2, {"--q", "--qd", "--u", "--param", "--preset", "--t-end", "--until", "--rtol", "--atol",
                          "--interval", "--out", "--inputs", "--plot", "--animation", "--max-rows"}));
    if (command == "optimize")
      return command_optimize(parse_options(argc, argv, 2, {"--out", "--intervals", "--guess", "--progress", "--repeat"}));
    if (command == "study")
      return command_study(parse_options(argc, argv, 2, {"--out", "--name", "--preset", "--param", "--set", "--model"}));
    if (command == "sweep")
      return command_sweep(parse_options(argc, argv, 2, {"--out", "--jobs", "--shard", "--merge", "--max-points"}));
    if (command == "check")
      return command_check(parse_options(argc, argv, 2, {"--seed", "--samples", "--motions", "--motion-time", "--preset", "--param"}));
    throw UsageError("unknown command " + quote(command));
  } catch (const UsageError& e) {
    std::cerr << "biodyn: error: " << escape_control(e.what()) << " (biodyn --help shows the usage)\n";
    return 2;
  } catch (const biodyn::FileError& e) {
    std::cerr << escape_control(e.what()) << "\n";
    return 1;
  } catch (const biodyn::Error& e) {
    std::cerr << "biodyn: error: " << escape_control(e.what()) << "\n";
    return 1;
  } catch (const std::bad_alloc&) {
    std::cerr << "biodyn: error: out of memory\n";
    return 1;
  } catch (const std::exception& e) {
    // Not one of biodyn's own messages: a defect, reported as one.
    std::cerr << "biodyn: error: internal error (please report it): " << escape_control(e.what()) << "\n";
    return 1;
  }
}
