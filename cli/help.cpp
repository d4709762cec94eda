// The table of commands and options (help.hpp).
#include "help.hpp"

#include "biodyn/input/suggest.hpp"
#include "biodyn/model_info.hpp"
#include "cli.hpp"

#ifndef BIODYN_VERSION
#error "BIODYN_VERSION must be the project's version (cli/CMakeLists.txt)"
#endif

namespace biodyn::cli {
namespace {

// Options several commands share.
const OptionHelp kJson{"--json", nullptr, "print the result as JSON on stdout instead of text"};
const OptionHelp kDegrees{"--degrees", nullptr,
                          "read angles given without a unit in degrees (coordinates, rates, angle parameters)"};
const OptionHelp kPreset{"--preset", "NAME,...", "apply the model's named parameter sets in order (biodyn describe MODEL lists them)"};
const OptionHelp kParam{"--param", "NAME=VALUE,...", "set model parameters (numbers as in model files: 0.35, 110 deg, pi/4)"};
const OptionHelp kQ{"--q", "NAME=VALUE,...",
                    "independent coordinates (default: the model's reference configuration), e.g. theta4=90deg"};
const OptionHelp kQd{"--qd", "NAME=VALUE,...", "independent rates (default 0), e.g. theta4=2pi"};
const OptionHelp kU{"--u", "NAME=VALUE,...", "constant inputs (default 0), e.g. u_hl=10"};
const OptionHelp kHelp{"--help", nullptr, "print this help and exit"};

}  // namespace

const std::vector<CommandHelp>& commands() {
  static const std::vector<CommandHelp> table = {
      {"models", "", "list the built-in models", {kJson, kHelp}, {"biodyn models", "biodyn models --json"}},
      {"describe",
       "MODEL",
       "a model's coordinates, parameters, presets, inputs and outputs (MODEL: a name or a model file)",
       {kPreset, kParam, kDegrees, kJson, kHelp},
       {"biodyn describe bicycle_1dof", "biodyn describe my_arm.yaml --json"}},
      {"eval",
       "MODEL",
       "close the loops at one state and print the dynamics there (mass matrix, accelerations, outputs)",
       {kQ, kQd, kU, kParam, kPreset, kDegrees, kJson, kHelp},
       {"biodyn eval bicycle_1dof --q theta4=90deg --qd theta4=1", "biodyn eval four_bar --q theta1=pi/3 --json"}},
      {"simulate",
       "MODEL",
       "integrate the equations of motion from a state; writes a CSV table and a plot",
       {kQ,
        kQd,
        kU,
        {"--inputs", "SCHEDULE.yaml", "inputs over time, a coordinate or as feedback (docs/simulation.md); not with --u"},
        {"--t-end", "T", "the final time in s (numbers as in model files)"},
        {"--until", "NAME=VALUE,...", "stop when a coordinate or output reaches a value, e.g. theta4=2pi"},
        {"--rtol", "R", "relative tolerance of the integrator (default 1e-8)"},
        {"--atol", "A", "absolute tolerance of the integrator (default 1e-10)"},
        {"--integrator", "NAME", "runge-kutta (ARKODE, the default) or adams (CVODE) (docs/simulation.md)"},
        {"--interval", "DT", "time between output rows in s (default 0.01)"},
        {"--max-rows", "N", "the most rows the table may have (default 1000000)"},
        {"--out", "CSV", "the table's path (default results/simulate_MODEL.csv)"},
        {"--plot", "PNG", "the plot's path (default: the table's, with .png)"},
        {"--animation", "GIF", "also draw the motion as an animated GIF (needs the model's drawing:)"},
        kParam,
        kPreset,
        kDegrees,
        kJson,
        kHelp},
       {"biodyn simulate bicycle_1dof --qd theta4=2pi --t-end 2 --out run.csv",
        "biodyn simulate four_bar --q q1=30 --degrees --until q1=180 --json"}},
      {"studies", "", "list the studies with their options", {kJson, kHelp}, {"biodyn studies", "biodyn studies --json"}},
      {"study",
       "NAME",
       "run one study (biodyn studies lists them); writes its tables, plots and summary JSON",
       {{"--out", "DIR", "the results folder (default results)"},
        {"--name", "NAME", "the base name of the files written (default: the study's name)"},
        {"--model", "MODEL", "run the study on another model (a name or a model file)"},
        {"--set", "KEY=VALUE,...", "the study's own options (biodyn studies lists them)"},
        kPreset,
        kParam,
        kDegrees,
        {"--json", nullptr, "print the study's summary JSON on stdout"},
        kHelp},
       {"biodyn study picture --set theta4=90 --out results", "biodyn study extremal_angles --preset recumbent --json"}},
      {"optimize",
       "PROBLEM.yaml",
       "solve an optimal-control problem by direct collocation with Ipopt (docs/optimal-control.md)",
       {{"--out", "PREFIX", "output path prefix (default: the file's output:, else results/NAME)"},
        {"--intervals", "N", "mesh intervals, overriding the file's mesh (2 to 100000)"},
        {"--guess", "CSV", "an initial guess from a table of biodyn simulate or optimize"},
        {"--repeat", "N", "repeat a periodic solution N cycles in the output table"},
        {"--progress", "yes|no", "print Ipopt's iterations on stderr (default yes)"},
        kJson,
        kHelp},
       {"biodyn optimize models/problems/bicycle_1dof_min_time.yaml --out results/min_time"}},
      {"sweep",
       "SWEEP.yaml",
       "run a study or simulation over a grid of values, in parallel, resumable (docs/sweeps.md)",
       {{"--out", "DIR", "the sweep's folder (default results/sweeps/NAME); with --merge the merged table"},
        {"--jobs", "N", "points run at once (default: the number of cores)"},
        {"--shard", "I/N", "run only shard I of N (for several machines)"},
        {"--max-points", "N", "raise the limit of 100000 points"},
        {"--merge", "DIR", "merge the shards' folders into one table instead of running"},
        kHelp},
       {"biodyn sweep examples/sweeps/cyclist_seat_coast.yaml --jobs 2", "biodyn sweep --merge results/sweeps/a --out all.csv"}},
      {"check",
       "MODEL",
       "verify a model (a name or a model file) by independent computations; exit 1 when a check fails",
       {{"--seed", "N", "seed of the random states, inputs and motions (default 1)"},
        {"--samples", "N", "valid random states per check (default 20)"},
        {"--motions", "N", "motions for the loop and branch checks (default 3)"},
        {"--motion-time", "T", "the length of each motion in s (default 0.5)"},
        kPreset,
        kParam,
        kDegrees,
        kJson,
        kHelp},
       {"biodyn check four_bar --samples 50", "biodyn check my_arm.yaml --json"}},
  };
  return table;
}

const CommandHelp& find_command(std::string_view name) {
  std::vector<std::string> names;
  for (const CommandHelp& c : commands()) {
    if (name == c.name) return c;
    names.emplace_back(c.name);
  }
  throw UsageError("unknown command " + quote(name) + input::hint(name, names));
}

std::string usage() {
  std::string out = "usage: biodyn COMMAND [OPTIONS]   (biodyn COMMAND --help shows a command's options)\n\n";
  for (const CommandHelp& c : commands()) {
    std::string head = std::string("  ") + c.name + (c.operands[0] ? " " : "") + c.operands;
    head.resize(std::max<size_t>(head.size() + 1, 26), ' ');
    out += head + c.summary + "\n";
  }
  out += "\n  biodyn --version      the version\n  biodyn help COMMAND   the same as biodyn COMMAND --help\n";
  return out;
}

std::string command_help(const CommandHelp& c) {
  std::string out = std::string("usage: biodyn ") + c.name + (c.operands[0] ? " " : "") + c.operands +
                    (c.options.empty() ? "" : " [OPTIONS]") + "\n\n" + c.summary + "\n\noptions:\n";
  for (const OptionHelp& o : c.options) {
    std::string head = std::string("  ") + o.name + (o.value ? " " : "") + (o.value ? o.value : "");
    head.resize(std::max<size_t>(head.size() + 2, 28), ' ');
    out += head + o.meaning + "\n";
  }
  out += "\nexample" + std::string(c.examples.size() > 1 ? "s" : "") + ":\n";
  for (const char* e : c.examples) out += std::string("  ") + e + "\n";
  return out;
}

std::string version() {
  return std::string("biodyn ") + BIODYN_VERSION + " (kernel ABI " + std::to_string(kKernelAbiVersion) + ")";
}

}  // namespace biodyn::cli
