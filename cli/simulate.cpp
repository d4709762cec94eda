// biodyn simulate.
#include <cmath>
#include <cstdio>
#include <iostream>

#include "biodyn/io.hpp"
#include "biodyn/simulate.hpp"
#include "cli.hpp"

namespace biodyn::cli {

// biodyn simulate: constant inputs, an end time and/or terminal events
// (--until NAME=VALUE,... on coordinates or outputs), CSV through a
// temporary file (complete up to a failure), JSON summary with the energy
// balance, and a plot of the independent coordinates and the energies.
int command_simulate(const Options& o) {
  const Model model = configured_model(o);
  const ModelInfo& info = model.info();
  Data start(model);
  const InitialState initial = read_initial_state(model, o);
  assemble_initial(model, start, initial);

  SimulationOptions options;
  options.rtol = parse_option_number(o, "--rtol", 1e-8);
  options.atol = parse_option_number(o, "--atol", 1e-10);
  const double t_end = parse_option_number(o, "--t-end", 0.0);
  const double interval = parse_option_number(o, "--interval", 0.01);
  if (!(interval >= 0)) throw Error("--interval must be >= 0 (0: every integrator step), got " + std::to_string(interval));
  std::vector<Event> events;
  if (auto it = o.values.find("--until"); it != o.values.end()) {
    for (const auto& [name, value] : parse_assignments(it->second, "--until")) {
      Event e;
      e.name = name;
      bool found = false;
      for (int i = 0; i < info.num_coordinates && !found; ++i)
        if (name == info.coordinates[i].name) {
          e.source = Event::Source::kCoordinate, e.index = i, found = true;
          const bool angle = std::string_view(info.coordinates[i].unit) == "rad";
          e.value = value * (o.degrees && angle ? M_PI / 180.0 : 1.0);
        }
      if (!found) {
        e.source = Event::Source::kOutput;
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

  ConstantInputs inputs(initial.u);
  Simulator sim(model, inputs, options);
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
    CsvWriter csv(csv_path, columns);
    std::vector<double> row;
    try {
      sim.run(horizon, interval, [&](double t, Data& data) {
        compute_energy(model, data);
        compute_outputs(model, data);
        const double residual = constraint_residual(model, data);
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

}  // namespace biodyn::cli
