// Shared pieces of the biodyn command-line front end: option parsing, the
// configured model, the initial state, JSON helpers. Each command lives in a
// file of its own (inspect.cpp, simulate.cpp, study.cpp, ...) and is listed
// in main.cpp.
#pragma once

#include <nlohmann/json.hpp>

#include <functional>
#include <map>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "biodyn/dynamics.hpp"
#include "biodyn/error.hpp"
#include "biodyn/model.hpp"
#include "biodyn/optimal_control.hpp"
#include "biodyn/simulate.hpp"

namespace biodyn::cli {

using nlohmann::ordered_json;

// A malformed command line (exit status 2).
class UsageError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct CommandHelp;

// A number as model files write them (biodyn/input/number.hpp: 1.5, 90deg, pi/2).
double parse_number(const std::string& text, const std::string& what);

// "a=1,b=2" -> {(a, 1), (b, 2)}, in the order given; numbers as parse_number.
// A value written without pi or deg is multiplied by bare_scale(name) when
// that is given (--degrees: angles given without a unit are in degrees).
std::vector<std::pair<std::string, double>> parse_assignments(
    const std::string& text, const std::string& flag,
    const std::function<double(const std::string& name)>& bare_scale = {});

struct Options {
  std::vector<std::string> positional;
  std::map<std::string, std::string> values;
  bool json = false, degrees = false, help = false;
};

// Parses argv[first..] for `command` (help.hpp): --json, --degrees, --help
// and the command's options that take a value (as "--key value" or
// "--key=value"); anything else is positional. An unknown option is answered
// with the closest ones.
Options parse_options(int argc, char** argv, int first, const CommandHelp& command);

// --param of the command line, angle parameters in degrees with --degrees.
std::vector<std::pair<std::string, double>> parameter_values(const Model& model, const Options& o);

double parse_option_number(const Options& o, const std::string& key, double fallback);

ordered_json matrix_json(const Eigen::MatrixXd& m);
ordered_json vector_json(const Eigen::VectorXd& v);

template <typename Item>
ordered_json names_json(const Item* items, int count) {
  ordered_json out = ordered_json::array();
  for (int i = 0; i < count; ++i) out.push_back(items[i].name);
  return out;
}

// The model named by the first positional argument, with --preset a,b and
// --param NAME=VALUE,... applied (angle parameters in degrees with --degrees).
Model configured_model(const Options& o);


// The state a command starts from: --q and --qd give the independent
// coordinates and rates (omitted: the reference configuration, at rest),
// --u the inputs (omitted: zero). Angles in degrees with --degrees.
struct InitialState {
  Eigen::VectorXd q, qd, u;
};
InitialState read_initial_state(const Model& model, const Options& o);

// Closes the loops at the initial state, naming changed parameters on failure.
void assemble_initial(const Model& model, Data& data, const InitialState& s);

// Reads and checks a sweep file and expands its points, running nothing
// (for the fuzz target; `biodyn sweep` reads it the same way).
void check_sweep_file(const std::string& path);


int command_models(const Options& o);
int command_describe(const Options& o);
int command_eval(const Options& o);
int command_simulate(const Options& o);
int command_studies(const Options& o);
int command_study(const Options& o);
int command_optimize(const Options& o);
int command_sweep(const Options& o);
int command_check(const Options& o);



}  // namespace biodyn::cli
