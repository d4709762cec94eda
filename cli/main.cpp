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
#include "help.hpp"

namespace {

using namespace biodyn::cli;
using biodyn::escape_control;
using biodyn::quote;

}  // namespace

int main(int argc, char** argv) {
  try {
    if (argc < 2) throw UsageError("no command given");
    const std::string command = argv[1];
    if (command == "--help" || command == "-h" || command == "help") {
      if (argc > 2) std::cout << command_help(find_command(argv[2]));
      else std::cout << usage();
      return 0;
    }
    if (command == "--version") {
      std::cout << version() << "\n";
      return 0;
    }
    // The command's options come from its entry in help.cpp's table.
    const CommandHelp& entry = find_command(command);
    const Options o = parse_options(argc, argv, 2, entry);
    if (o.help) {
      std::cout << command_help(entry);
      return 0;
    }
    if (command == "models") return command_models(o);
    if (command == "describe") return command_describe(o);
    if (command == "eval") return command_eval(o);
    if (command == "studies") return command_studies(o);
    if (command == "simulate") return command_simulate(o);
    if (command == "optimize") return command_optimize(o);
    if (command == "study") return command_study(o);
    if (command == "sweep") return command_sweep(o);
    if (command == "check") return command_check(o);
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
