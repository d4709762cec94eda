// biodyn: the command-line front end of the runtime.
//
//   biodyn models [--json]
//   biodyn describe MODEL [--json]
//   biodyn eval MODEL [--q NAME=VALUE,...] [--qd NAME=VALUE,...] [--u NAME=VALUE,...]
//                     [--param NAME=VALUE,...] [--preset NAME] [--degrees] [--json]
//
// Bad input gives one line "biodyn: error: ..." on stderr and exit status 1
// (2 for a malformed command line).
#include <nlohmann/json.hpp>

#include <charconv>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <map>
#include <string>
#include <vector>

#include "biodyn/dynamics.hpp"
#include "biodyn/error.hpp"
#include "biodyn/io.hpp"
#include "biodyn/registry.hpp"
#include "biodyn/simulate.hpp"
#include "study.hpp"

namespace {

using biodyn::Error;
using nlohmann::ordered_json;

class UsageError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

constexpr const char* kUsage =
    "usage: biodyn models [--json]\n"
    "       biodyn describe MODEL [--json]\n"
    "       biodyn eval MODEL [--q NAME=VALUE,...] [--qd NAME=VALUE,...] [--u NAME=VALUE,...]\n"
    "                         [--param NAME=VALUE,...] [--preset NAME] [--degrees] [--json]\n"
    "       biodyn simulate MODEL [--q ...] [--qd ...] [--u NAME=VALUE,...] [--t-end T] [--until NAME=VALUE,...]\n"
    "                         [--rtol R] [--atol A] [--interval DT] [--out CSV] [--param ...] [--preset ...]\n"
    "                         [--degrees] [--json]\n"
    "       biodyn studies\n"
    "       biodyn study NAME [--out DIR] [--preset NAME,...] [--param NAME=VALUE,...] [--degrees]\n"
    "                         [--set KEY=VALUE,...] [--model MODEL] [--json]\n";

double parse_number(const std::string& text, const std::string& what) {
  double value = 0.0;
  const char* begin = text.data();
  const char* end = text.data() + text.size();
  const auto [ptr, ec] = std::from_chars(begin, end, value);
  if (ec != std::errc() || ptr != end || text.empty() || !std::isfinite(value))
    throw Error(what + ": '" + text + "' is not a finite number");
  return value;
}

// "a=1,b=2" -> {(a, 1), (b, 2)}, in the order given.
std::vector<std::pair<std::string, double>> parse_assignments(const std::string& text, const std::string& flag) {
  std::vector<std::pair<std::string, double>> out;
  size_t start = 0;
  while (start <= text.size()) {
    const size_t comma = text.find(',', start);
    const std::string item = text.substr(start, comma == std::string::npos ? std::string::npos : comma - start);
    const size_t eq = item.find('=');
    if (eq == std::string::npos || eq == 0)
      throw Error(flag + ": expected NAME=VALUE, got '" + item + "'");
    const std::string name = item.substr(0, eq);
    for (const auto& [n, v] : out)
      if (n == name) throw Error(flag + ": '" + name + "' is given twice");
    out.emplace_back(name, parse_number(item.substr(eq + 1), flag + " " + name));
    if (comma == std::string::npos) break;
    start = comma + 1;
  }
  return out;
}

struct Options {
  std::vector<std::string> positional;
  std::map<std::string, std::string> values;
  bool json = false, degrees = false;
};

Options parse_options(int argc, char** argv, int first, const std::vector<std::string>& valued) {
  Options o;
  for (int i = first; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--json") {
      o.json = true;
    } else if (a == "--degrees") {
      o.degrees = true;
    } else if (a.rfind("--", 0) == 0) {
      std::string key = a, value;
      const size_t eq = a.find('=');
      if (eq != std::string::npos) {
        key = a.substr(0, eq);
        value = a.substr(eq + 1);
      }
      if (std::find(valued.begin(), valued.end(), key) == valued.end())
        throw UsageError("unknown option '" + key + "'");
      if (eq == std::string::npos) {
        if (i + 1 >= argc) throw UsageError(key + " needs a value");
        value = argv[++i];
      }
      if (o.values.count(key)) throw UsageError(key + " is given twice");
      o.values[key] = value;
    } else {
      o.positional.push_back(a);
    }
  }
  return o;
}

ordered_json matrix_json(const Eigen::MatrixXd& m) {
  ordered_json rows = ordered_json::array();
  for (int i = 0; i < m.rows(); ++i) {
    ordered_json row = ordered_json::array();
    for (int j = 0; j < m.cols(); ++j) row.push_back(m(i, j));
    rows.push_back(row);
  }
  return rows;
}

ordered_json vector_json(const Eigen::VectorXd& v) {
  ordered_json out = ordered_json::array();
  for (int i = 0; i < v.size(); ++i) out.push_back(v[i]);
  return out;
}

template <typename Item>
ordered_json names_json(const Item* items, int count) {
  ordered_json out = ordered_json::array();
  for (int i = 0; i < count; ++i) out.push_back(items[i].name);
  return out;
}

biodyn::Model configured_model(const Options& o) {
  if (o.positional.empty()) throw UsageError("no model given (biodyn models lists them)");
  if (o.positional.size() > 1) throw UsageError("unexpected argument '" + o.positional[1] + "'");
  biodyn::Model model(biodyn::find_model(o.positional[0]));
  if (auto it = o.values.find("--preset"); it != o.values.end()) {
    // Several presets apply in order: --preset recumbent,seed_compatible.
    size_t start = 0;
    const std::string& list = it->second;
    while (start <= list.size()) {
      const size_t comma = list.find(',', start);
      model = model.with_preset(list.substr(start, comma == std::string::npos ? std::string::npos : comma - start));
      if (comma == std::string::npos) break;
      start = comma + 1;
    }
  }
  if (auto it = o.values.find("--param"); it != o.values.end()) {
    auto values = parse_assignments(it->second, "--param");
    // --degrees: parameters in rad (seat angle xi, ankle limits) are given in degrees.
    for (auto& [name, value] : values)
      if (o.degrees && std::string_view(model.info().parameters[model.parameter_index(name)].unit) == "rad")
        value *= M_PI / 180.0;
    model = model.with_parameters(values);
  }
  return model;
}

int command_models(const Options& o) {
  if (o.json) {
    ordered_json out = ordered_json::array();
    for (const auto* m : biodyn::registered_models())
      out.push_back({{"name", m->name}, {"description", m->description}});
    std::cout << out.dump(2) << "\n";
    return 0;
  }
  for (const auto* m : biodyn::registered_models()) std::printf("%-20s %s\n", m->name, m->description);
  return 0;
}

int command_describe(const Options& o) {
  const biodyn::Model model = configured_model(o);
  const biodyn::ModelInfo& info = model.info();
  if (o.json) {
    ordered_json out;
    out["model"] = info.name;
    out["description"] = info.description;
    out["generator_version"] = info.generator_version;
    out["source_hash"] = info.source_hash;
    ordered_json coords = ordered_json::array();
    for (int i = 0; i < info.num_coordinates; ++i) {
      const auto& c = info.coordinates[i];
      coords.push_back({{"name", c.name}, {"unit", c.unit}, {"independent", c.independent}, {"reference", c.guess},
                        {"doc", c.doc}});
    }
    out["coordinates"] = coords;
    ordered_json params = ordered_json::array();
    for (int i = 0; i < info.num_parameters; ++i) {
      const auto& p = info.parameters[i];
      params.push_back({{"name", p.name}, {"value", model.parameters()[i]}, {"default", p.default_value},
                        {"unit", p.unit}, {"doc", p.doc}});
    }
    out["parameters"] = params;
    auto named = [](const biodyn::NamedInfo* items, int n) {
      ordered_json a = ordered_json::array();
      for (int i = 0; i < n; ++i) a.push_back({{"name", items[i].name}, {"unit", items[i].unit}, {"doc", items[i].doc}});
      return a;
    };
    out["inputs"] = named(info.inputs, info.num_inputs);
    out["outputs"] = named(info.outputs, info.num_outputs);
    out["segments"] = named(info.segments, info.num_segments);
    out["presets"] = names_json(info.presets, info.num_presets);
    ordered_json ops = ordered_json::object();
    for (int k = 0; k < info.num_kernels; ++k)
      ops[info.kernel_stats[k].name] = {{"before_cse", info.kernel_stats[k].ops_before_cse},
                                        {"after_cse", info.kernel_stats[k].ops_after_cse}};
    out["operation_counts"] = ops;
    std::cout << out.dump(2) << "\n";
    return 0;
  }
  std::printf("%s: %s\n(generated by biodyn-gen %s from a model file with fnv1a64 %s)\n\n", info.name,
              info.description, info.generator_version, info.source_hash);
  std::printf("coordinates (%d, %d independent):\n", info.num_coordinates, info.num_independent);
  for (int i = 0; i < info.num_coordinates; ++i) {
    const auto& c = info.coordinates[i];
    std::printf("  %-12s %-5s %-11s reference %-10.6g %s\n", c.name, c.unit, c.independent ? "independent" : "dependent",
                c.guess, c.doc);
  }
  std::printf("\nparameters (%d):\n", info.num_parameters);
  for (int i = 0; i < info.num_parameters; ++i) {
    const auto& p = info.parameters[i];
    std::printf("  %-12s %-12.6g %-10s %s\n", p.name, model.parameters()[i], p.unit, p.doc);
  }
  auto list = [](const char* title, const biodyn::NamedInfo* items, int n) {
    std::printf("\n%s (%d):\n", title, n);
    for (int i = 0; i < n; ++i) std::printf("  %-20s %-8s %s\n", items[i].name, items[i].unit, items[i].doc);
  };
  list("inputs", info.inputs, info.num_inputs);
  list("outputs", info.outputs, info.num_outputs);
  list("segments", info.segments, info.num_segments);
  if (info.num_presets) {
    std::printf("\npresets (%d):\n", info.num_presets);
    for (int i = 0; i < info.num_presets; ++i) std::printf("  %-12s %s\n", info.presets[i].name, info.presets[i].doc);
  }
  std::printf("\noperation counts (as trees -> after CSE):\n");
  for (int k = 0; k < info.num_kernels; ++k)
    std::printf("  %-22s %10.0f -> %8.0f\n", info.kernel_stats[k].name, info.kernel_stats[k].ops_before_cse,
                info.kernel_stats[k].ops_after_cse);
  return 0;
}

// The state a command starts from: --q and --qd give the independent
// coordinates and rates (omitted: the reference configuration, at rest),
// --u the inputs (omitted: zero). Angles in degrees with --degrees.
struct InitialState {
  Eigen::VectorXd q, qd, u;
};

InitialState read_initial_state(const biodyn::Model& model, const Options& o) {
  const biodyn::ModelInfo& info = model.info();
  const int ni = model.num_independent();
  InitialState s{Eigen::VectorXd(ni), Eigen::VectorXd::Zero(ni), Eigen::VectorXd::Zero(model.num_inputs())};
  for (int k = 0; k < ni; ++k) s.q[k] = info.coordinates[info.independent_index[k]].guess;
  for (const char* flag : {"--q", "--qd"}) {
    auto it = o.values.find(flag);
    if (it == o.values.end()) continue;
    for (const auto& [name, value] : parse_assignments(it->second, flag)) {
      const int k = model.independent_position(name);
      const bool angle = std::string_view(info.coordinates[info.independent_index[k]].unit) == "rad";
      (std::string_view(flag) == "--q" ? s.q : s.qd)[k] = value * (o.degrees && angle ? M_PI / 180.0 : 1.0);
    }
  }
  if (auto it = o.values.find("--u"); it != o.values.end())
    for (const auto& [name, value] : parse_assignments(it->second, "--u")) s.u[model.input_index(name)] = value;
  return s;
}

// Closes the loops at the initial state, naming changed parameters on failure.
void assemble_initial(const biodyn::Model& model, biodyn::Data& data, const InitialState& s) {
  try {
    biodyn::assemble(model, data, s.q.data());
  } catch (const Error& e) {
    const std::string changed = model.changed_parameters();
    throw Error(std::string(e.what()) + (changed.empty() ? "" : " (parameters changed: " + changed + ")"));
  }
  for (int k = 0; k < model.num_independent(); ++k) data.qd[model.info().independent_index[k]] = s.qd[k];
  biodyn::solve_velocities(model, data);
  data.u = s.u;
}

int command_eval(const Options& o) {
  const biodyn::Model model = configured_model(o);
  const biodyn::ModelInfo& info = model.info();
  const int ni = model.num_independent();
  biodyn::Data data(model);
  assemble_initial(model, data, read_initial_state(model, o));
  biodyn::forward_dynamics(model, data);
  biodyn::compute_g_matrix(model, data);
  biodyn::compute_energy(model, data);
  biodyn::compute_outputs(model, data);
  const double residual = biodyn::constraint_residual(model, data);
  const int ns = model.num_segments();

  if (o.json) {
    ordered_json out;
    out["model"] = info.name;
    out["coordinates"] = names_json(info.coordinates, info.num_coordinates);
    out["q"] = vector_json(data.q);
    out["qd"] = vector_json(data.qd);
    out["qdd"] = vector_json(data.qdd);
    ordered_json independent = ordered_json::array();
    for (int k = 0; k < ni; ++k) independent.push_back(info.coordinates[info.independent_index[k]].name);
    out["independent"] = independent;
    out["inputs"] = names_json(info.inputs, info.num_inputs);
    out["u"] = vector_json(data.u);
    out["reduced_mass_matrix"] = matrix_json(data.reduced_mass_matrix);
    out["reduced_forcing"] = vector_json(data.reduced_forcing);
    out["reduced_input_matrix"] = matrix_json(data.reduced_input_matrix);
    out["g_matrix"] = matrix_json(data.g_matrix);
    out["velocity_map"] = matrix_json(data.velocity_map);
    ordered_json energy;
    energy["kinetic"] = data.energy[2 * ns];
    energy["potential"] = data.energy[2 * ns + 1];
    energy["total"] = data.energy[2 * ns + 2];
    ordered_json per_segment;
    for (int s = 0; s < ns; ++s)
      per_segment[info.segments[s].name] = {{"kinetic", data.energy[s]}, {"potential", data.energy[ns + s]}};
    energy["segments"] = per_segment;
    out["energy"] = energy;
    ordered_json outputs = ordered_json::object();
    for (int k = 0; k < model.num_outputs(); ++k) outputs[info.outputs[k].name] = data.outputs[k];
    out["outputs"] = outputs;
    out["constraint_residual"] = residual;
    ordered_json params = ordered_json::object();
    for (int i = 0; i < info.num_parameters; ++i) params[info.parameters[i].name] = model.parameters()[i];
    out["parameters"] = params;
    std::cout << out.dump(2) << "\n";
    return 0;
  }
  std::printf("%s at %s\n\n", info.name, biodyn::describe_configuration(model, data.q).c_str());
  std::printf("  %-12s %16s %16s %16s\n", "coordinate", "q", "qd", "qdd");
  for (int i = 0; i < info.num_coordinates; ++i)
    std::printf("  %-12s %16.9g %16.9g %16.9g\n", info.coordinates[i].name, data.q[i], data.qd[i], data.qdd[i]);
  std::printf("\n  g-matrix (rows: independent coordinates, columns: inputs)\n");
  for (int k = 0; k < ni; ++k) {
    std::printf("  %-12s", info.coordinates[info.independent_index[k]].name);
    for (int j = 0; j < model.num_inputs(); ++j) std::printf(" %14.6g", data.g_matrix(k, j));
    std::printf("\n");
  }
  std::printf("\n  energy: kinetic %.9g J, potential %.9g J, total %.9g J\n", data.energy[2 * ns],
              data.energy[2 * ns + 1], data.energy[2 * ns + 2]);
  for (int k = 0; k < model.num_outputs(); ++k)
    std::printf("  %-20s %16.9g %s\n", info.outputs[k].name, data.outputs[k], info.outputs[k].unit);
  std::printf("  constraint residual %.3g\n", residual);
  return 0;
}

double parse_option_number(const Options& o, const std::string& key, double fallback) {
  auto it = o.values.find(key);
  return it == o.values.end() ? fallback : parse_number(it->second, key);
}

// biodyn simulate: constant inputs, an end time and/or terminal events
// (--until NAME=VALUE,... on coordinates or outputs), CSV through a
// temporary file (complete up to a failure), JSON summary with the energy
// balance, and a plot of the independent coordinates and the energies.
int command_simulate(const Options& o) {
  const biodyn::Model model = configured_model(o);
  const biodyn::ModelInfo& info = model.info();
  biodyn::Data start(model);
  const InitialState initial = read_initial_state(model, o);
  assemble_initial(model, start, initial);

  biodyn::SimulationOptions options;
  options.rtol = parse_option_number(o, "--rtol", 1e-8);
  options.atol = parse_option_number(o, "--atol", 1e-10);
  const double t_end = parse_option_number(o, "--t-end", 0.0);
  const double interval = parse_option_number(o, "--interval", 0.01);
  if (!(interval >= 0)) throw Error("--interval must be >= 0 (0: every integrator step), got " + std::to_string(interval));
  std::vector<biodyn::Event> events;
  if (auto it = o.values.find("--until"); it != o.values.end()) {
    for (const auto& [name, value] : parse_assignments(it->second, "--until")) {
      biodyn::Event e;
      e.name = name;
      bool found = false;
      for (int i = 0; i < info.num_coordinates && !found; ++i)
        if (name == info.coordinates[i].name) {
          e.source = biodyn::Event::Source::kCoordinate, e.index = i, found = true;
          const bool angle = std::string_view(info.coordinates[i].unit) == "rad";
          e.value = value * (o.degrees && angle ? M_PI / 180.0 : 1.0);
        }
      if (!found) {
        e.source = biodyn::Event::Source::kOutput;
        e.index = model.output_index(name);  // throws, listing the outputs
        const bool angle = std::string_view(info.outputs[e.index].unit) == "rad";
        e.value = value * (o.degrees && angle ? M_PI / 180.0 : 1.0);
      }
      events.push_back(e);
    }
  }
  // Without --t-end, a run with --until stops after 10 s at the latest.
  if (o.values.count("--t-end") && !(t_end > 0)) throw Error("--t-end must be positive, got " + o.values.at("--t-end"));
  if (!(t_end > 0) && events.empty()) throw UsageError("give --t-end T (s) or --until NAME=VALUE");
  const double horizon = t_end > 0 ? t_end : 10.0;

  biodyn::ConstantInputs inputs(initial.u);
  biodyn::Simulator sim(model, inputs, options);
  sim.set_events(events);
  sim.data() = start;
  sim.reset_from_data(0.0);

  const std::string csv_path =
      o.values.count("--out") ? o.values.at("--out") : "results/simulate_" + std::string(info.name) + ".csv";
  std::vector<std::string> columns = {"t"};
  for (int i = 0; i < info.num_coordinates; ++i) columns.push_back(info.coordinates[i].name);
  for (int i = 0; i < info.num_coordinates; ++i) columns.push_back(std::string(info.coordinates[i].name) + "_d");
  for (int i = 0; i < info.num_coordinates; ++i) columns.push_back(std::string(info.coordinates[i].name) + "_dd");
  for (int j = 0; j < info.num_inputs; ++j) columns.push_back(info.inputs[j].name);
  for (const char* c : {"kinetic", "potential", "total", "work", "constraint_residual"}) columns.push_back(c);
  for (int k = 0; k < info.num_outputs; ++k) columns.push_back(info.outputs[k].name);
  const int ns = model.num_segments();
  double energy0 = 0, energy = 0, worst_balance = 0, worst_residual = 0;
  bool first = true;
  std::string failure;
  {
    biodyn::CsvWriter csv(csv_path, columns);
    std::vector<double> row;
    try {
      sim.run(horizon, interval, [&](double t, biodyn::Data& data) {
        biodyn::compute_energy(model, data);
        biodyn::compute_outputs(model, data);
        const double residual = biodyn::constraint_residual(model, data);
        energy = data.energy[2 * ns + 2];
        if (first) energy0 = energy, first = false;
        worst_balance = std::max(worst_balance, std::abs(energy - energy0 - sim.work()));
        worst_residual = std::max(worst_residual, residual);
        row.assign(1, t);
        for (const auto* v : {&data.q, &data.qd, &data.qdd, &data.u})
          for (int i = 0; i < v->size(); ++i) row.push_back((*v)[i]);
        for (double x : {data.energy[2 * ns], data.energy[2 * ns + 1], energy, sim.work(), residual}) row.push_back(x);
        for (int k = 0; k < data.outputs.size(); ++k) row.push_back(data.outputs[k]);
        csv.row(row);
      });
    } catch (const Error& e) {
      failure = e.what();
    }
    csv.close();  // the rows up to a failure stay a complete table
  }
  if (!failure.empty()) throw Error(failure + " (rows up to then in " + csv_path + ")");

  ordered_json out;
  out["model"] = info.name;
  out["t_end"] = sim.time();
  ordered_json fired = ordered_json::array();
  for (const auto& f : sim.fired()) fired.push_back({{"event", sim.events()[f.event].name}, {"t", f.t}});
  out["events"] = fired;
  out["coordinates"] = names_json(info.coordinates, info.num_coordinates);
  out["q"] = vector_json(sim.data().q);
  out["qd"] = vector_json(sim.data().qd);
  out["energy_initial"] = energy0;
  out["energy_final"] = energy;
  out["work"] = sim.work();
  out["energy_balance_error"] = worst_balance;
  out["constraint_residual_max"] = worst_residual;
  out["steps"] = sim.steps();
  out["rhs_evaluations"] = sim.rhs_evaluations();
  out["csv"] = csv_path;
  if (o.json) {
    std::cout << out.dump(2) << "\n";
  } else {
    std::printf("%s: simulated to t = %.9g s (%ld steps), %zu event(s); energy %.9g -> %.9g J, work %.9g J, "
                "balance error %.2g J; wrote %s\n",
                info.name, sim.time(), sim.steps(), sim.fired().size(), energy0, energy, sim.work(), worst_balance,
                csv_path.c_str());
  }
  return 0;
}

int command_studies() {
  for (const auto& s : biodyn::studies::all_studies())
    std::printf("%-24s %-14s %s\n    options: %s\n", s.name, s.model, s.doc, s.options);
  return 0;
}

int command_study(const Options& o) {
  if (o.positional.empty()) throw UsageError("no study given (biodyn studies lists them)");
  if (o.positional.size() > 1) throw UsageError("unexpected argument '" + o.positional[1] + "'");
  const auto& study = biodyn::studies::find_study(o.positional[0]);
  biodyn::studies::StudyArgs args;
  if (auto it = o.values.find("--out"); it != o.values.end()) args.results_dir = it->second;
  if (auto it = o.values.find("--preset"); it != o.values.end()) args.preset = it->second;
  if (auto it = o.values.find("--model"); it != o.values.end()) args.model = it->second;
  const biodyn::Model model(biodyn::find_model(args.model.empty() ? study.model : args.model));
  if (auto it = o.values.find("--param"); it != o.values.end()) {
    args.parameters = parse_assignments(it->second, "--param");
    for (auto& [name, value] : args.parameters)
      if (o.degrees && std::string_view(model.info().parameters[model.parameter_index(name)].unit) == "rad")
        value *= M_PI / 180.0;
  }
  if (auto it = o.values.find("--set"); it != o.values.end())
    for (const auto& [key, value] : parse_assignments(it->second, "--set")) args.options[key] = value;
  args.quiet = o.json;
  const std::string summary = biodyn::studies::run_study(study, args);
  if (o.json) {
    std::ifstream in(summary);
    std::cout << in.rdbuf();
  } else {
    std::printf("study %s: wrote %s\n", study.name, summary.c_str());
  }
  return 0;
}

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
                          "--interval", "--out"}));
    if (command == "study")
      return command_study(parse_options(argc, argv, 2, {"--out", "--preset", "--param", "--set", "--model"}));
    throw UsageError("unknown command '" + command + "'");
  } catch (const UsageError& e) {
    std::cerr << "biodyn: error: " << e.what() << " (biodyn --help shows the usage)\n";
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "biodyn: error: " << e.what() << "\n";
    return 1;
  }
}
