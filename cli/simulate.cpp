// biodyn simulate.
#include <cmath>
#include <cstdio>
#include <iostream>

#include <algorithm>
#include <memory>
#include <sstream>

#include "biodyn/drawing.hpp"
#include "biodyn/finite.hpp"
#include "biodyn/input/suggest.hpp"
#include "biodyn/io.hpp"
#include "biodyn/schedule_file.hpp"
#include "biodyn/simulate.hpp"
#include "biodyn/units.hpp"
#include "cli.hpp"

namespace biodyn::cli {

namespace {

// The CSV columns of each muscle, NAME_quantity [unit], in the order of the row.
constexpr std::pair<const char*, const char*> kMuscleColumns[] = {
    {"activation", "1"}, {"tendon_force", "N"}, {"fiber_length", "m"}, {"power", "W"}};

// Frames of the stick figure, rendered as one animated GIF at the end.
struct Animation {
  std::string frames;  // every frame's polylines, one gnuplot index each
  std::vector<double> times;
  int polylines = 0;
  double lo_x = 0, hi_x = 0, lo_y = 0, hi_y = 0, next_time = -1e300;

  void add(double t, const StickFigure& f) {
    if (times.empty()) lo_x = f.lo_x, hi_x = f.hi_x, lo_y = f.lo_y, hi_y = f.hi_y;
    lo_x = std::min(lo_x, f.lo_x), hi_x = std::max(hi_x, f.hi_x);
    lo_y = std::min(lo_y, f.lo_y), hi_y = std::max(hi_y, f.hi_y);
    frames += f.polylines;
    polylines = f.num_polylines;
    times.push_back(t);
  }

  void render(const std::string& gif_path, const std::string& title, double frame_seconds) const {
    TemporaryFile data(gif_path + ".dat");
    const std::string& data_path = data.path();
    write_file_atomic(data_path, frames);
    std::ostringstream script;
    script << "set grid\nunset key\n" << square_view(lo_x, hi_x, lo_y, hi_y)
           << "set xlabel 'x [m]'\nset ylabel 'y [m]'\narray T[" << times.size() << "]\n";
    for (size_t k = 0; k < times.size(); ++k) script << "T[" << k + 1 << "] = " << times[k] << "\n";
    script << "do for [f=0:" << times.size() - 1 << "] {\n  set title sprintf('" << title << "   t = %.2f s', T[f+1])\n"
           << "  plot for [i=0:" << polylines - 1 << "] " << gnuplot_string(data_path) << " index f*" << polylines
           << "+i with linespoints lw 3 pt 7 ps 1 lc i+1\n}\n";
    render_animation(gif_path, script.str(), frame_seconds);
  }
};

// Three panels from the run's CSV: the independent coordinates (angles in
// degrees), the inputs, and the energies with the work done.
void plot_run(const Model& model, const std::string& csv_path, const std::string& png_path) {
  const ModelInfo& info = model.info();
  const int nq = info.num_coordinates, nu = info.num_inputs;
  std::ostringstream s;
  s << "set datafile separator ','\nset grid\nset key outside right\nset lmargin at screen 0.09\nset rmargin at screen 0.80\nset multiplot layout 3,1\n"
    << "set xlabel 't [s]'\n";
  // Angles are plotted in degrees; every legend entry and axis label says its unit.
  bool angles = false, lengths = false;
  for (int k = 0; k < info.num_independent; ++k)
    (coordinate_unit(model, info.independent_index[k]) == "rad" ? angles : lengths) = true;
  s << "set title '" << info.name << ": simulation'\nset ylabel '"
    << (angles && lengths ? "angle [deg], length" : angles ? "angle [deg]" : "coordinate") << "'\nplot ";
  for (int k = 0; k < info.num_independent; ++k) {
    const int i = info.independent_index[k];
    const std::string unit = coordinate_unit(model, i);
    const bool angle = unit == "rad";
    s << (k ? ", " : "") << gnuplot_string(csv_path) << " every ::1 using 1:($" << 2 + i << (angle ? "*180/pi" : "")
      << ") with lines lw 2 title '" << header_cell(info.coordinates[i].name, angle ? "deg" : unit) << "'";
  }
  const std::string inputs_unit = common_unit(units_of(model, Quantity::kInput));
  s << "\nset title\nset ylabel '" << (inputs_unit.empty() ? "input" : header_cell("input", inputs_unit)) << "'\nplot ";
  for (int j = 0; j < nu; ++j)
    s << (j ? ", " : "") << gnuplot_string(csv_path) << " every ::1 using 1:" << 2 + 3 * nq + j << " with lines lw 2 title '"
      << header_cell(info.inputs[j].name, input_unit(model, j)) << "'";
  if (nu == 0) s << "0 notitle";
  const int energy = 2 + 3 * nq + nu;
  s << "\nset ylabel 'energy [J]'\nplot ";
  const char* names[] = {"kinetic", "potential", "total", "work"};
  for (int k = 0; k < 4; ++k)
    s << (k ? ", " : "") << gnuplot_string(csv_path) << " every ::1 using 1:" << energy + k << " with lines lw 2 title '"
      << names[k] << "'";
  s << "\nunset multiplot\n";
  render_plot(png_path, s.str(), 1000, 1000);
}

}  // namespace

// biodyn simulate: constant inputs (--u) or schedules (--inputs FILE), an
// end time and/or terminal events (--until NAME=VALUE,... on coordinates or
// outputs), a CSV, a PNG plot and optionally a GIF animation of the stick
// figure as one output set (a failed run: NAME.partial.csv), a JSON summary
// with the energy balance on stdout.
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
    // A coordinate or an output; --degrees: angles given without a unit are in degrees.
    const auto find = [&](const std::string& name) -> std::pair<Event::Source, int> {
      std::vector<std::string> names;
      for (int i = 0; i < info.num_coordinates; ++i) {
        if (name == info.coordinates[i].name) return {Event::Source::kCoordinate, i};
        names.emplace_back(info.coordinates[i].name);
      }
      for (int i = 0; i < info.num_outputs; ++i) {
        if (name == info.outputs[i].name) return {Event::Source::kOutput, i};
        names.emplace_back(info.outputs[i].name);
      }
      throw Error("--until: unknown coordinate or output " + quote(name) + " of model " + info.name +
                  input::hint(name, names));
    };
    const auto bare_scale = [&](const std::string& name) {
      const auto [source, i] = find(name);
      const char* unit = source == Event::Source::kCoordinate ? info.coordinates[i].unit : info.outputs[i].unit;
      return o.degrees && std::string_view(unit) == "rad" ? M_PI / 180.0 : 1.0;
    };
    for (const auto& [name, value] : parse_assignments(it->second, "--until", bare_scale)) {
      Event e;
      e.name = name;
      std::tie(e.source, e.index) = find(name);
      e.value = value;
      events.push_back(e);
    }
  }
  // Without --t-end, a run with --until stops after 10 s at the latest.
  if (o.values.count("--t-end") && !(t_end > 0)) throw Error("--t-end must be positive, got " + o.values.at("--t-end"));
  if (!(t_end > 0) && events.empty()) throw UsageError("give --t-end T (s) or --until NAME=VALUE");
  const double horizon = t_end > 0 ? t_end : 10.0;
  // Rows are bounded before any work: one per --interval, or (--interval 0,
  // a row per integrator step) counted as they come.
  const double max_rows = parse_option_number(o, "--max-rows", 1e6);
  if (!(max_rows >= 1) || max_rows != std::floor(max_rows))
    throw Error("--max-rows must be a whole number >= 1, got " + o.values.at("--max-rows"));
  if (interval > 0 && horizon / interval + 1 > max_rows) {
    char line[256];
    std::snprintf(line, sizeof line,
                  "a run to t = %.6g s at --interval %.6g s would write %.3g rows, over the limit of %.0f "
                  "(--max-rows N raises it)",
                  horizon, interval, horizon / interval + 1, max_rows);
    throw Error(line);
  }

  // Inputs: constants from --u, or the schedules of an --inputs file.
  std::unique_ptr<InputSchedule> inputs;
  if (auto it = o.values.find("--inputs"); it != o.values.end()) {
    if (o.values.count("--u")) throw UsageError("give either --u or --inputs, not both");
    inputs = std::make_unique<ScheduledInputs>(read_schedule_file(it->second, model));
  } else {
    inputs = std::make_unique<ConstantInputs>(initial.u);
  }
  Simulator sim(model, *inputs, options);
  sim.set_events(events);
  sim.data() = start;
  sim.reset_from_data(0.0);

  const std::string csv_path =
      o.values.count("--out") ? o.values.at("--out") : "results/simulate_" + std::string(info.name) + ".csv";
  const std::string stem = csv_path.size() > 4 && csv_path.substr(csv_path.size() - 4) == ".csv"
                               ? csv_path.substr(0, csv_path.size() - 4)
                               : csv_path;
  const std::string plot_path = o.values.count("--plot") ? o.values.at("--plot") : stem + ".png";
  const std::string animation_path = o.values.count("--animation") ? o.values.at("--animation") : "";
  if (!animation_path.empty() && info.num_drawing_indices == 0)
    throw Error(std::string(info.name) + " has no 'drawing' in its model file, so --animation has nothing to draw");
  // Animation frames every 0.02 s of simulated time (at most 500 frames),
  // shown in real time.
  const double frame_step = std::max(0.02, horizon / 500);
  Animation animation;
  std::vector<std::string> columns = {header_cell("t", "s")};
  for (int order = 0; order < 3; ++order)
    for (const auto& c : header_cells(model, Quantity::kCoordinate, order == 0 ? "" : order == 1 ? "_d" : "_dd", order))
      columns.push_back(c);
  for (const auto& c : header_cells(model, Quantity::kInput)) columns.push_back(c);
  for (const char* c : {"kinetic", "potential", "total", "work"}) columns.push_back(header_cell(c, "J"));
  columns.push_back(header_cell("constraint_residual", "m"));
  for (const auto& c : header_cells(model, Quantity::kOutput)) columns.push_back(c);
  for (int m = 0; m < info.num_muscles; ++m)  // the muscles' states and forces (the inputs hold the excitations)
    for (const auto& [quantity, unit] : kMuscleColumns) columns.push_back(header_cell(std::string(info.muscles[m].name) + "_" + quantity, unit));
  const int ns = model.num_segments();
  double energy0 = 0, energy = 0, worst_balance = 0, worst_residual = 0;
  bool first = true;
  std::string failure;
  // The CSV, PNG and GIF are one output set: a failed run leaves an earlier
  // complete result in place and its rows in NAME.partial.csv.
  OutputSet outputs;
  const std::string csv_tmp = outputs.add(csv_path);
  double rows = 0;
  {
    CsvWriter csv(csv_tmp, columns);
    std::vector<double> row;
    try {
      sim.run(horizon, interval, [&](double t, Data& data) {
        if (++rows > max_rows) {
          char line[160];
          std::snprintf(line, sizeof line, "at t = %.9g s: over %.0f rows (--max-rows N raises the limit)", t,
                        max_rows);
          throw Error(line);
        }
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
        for (int m = 0; m < info.num_muscles; ++m)
          for (const double x : {data.activation[m], data.tendon_force[m], data.fiber_length[m], data.muscle_power[m]})
            row.push_back(x);
        csv.row(row);
        if (!animation_path.empty() && t >= animation.next_time - 1e-9) {
          animation.add(t, stick_figure(model, data.q.data()));
          animation.next_time = t + frame_step;
        }
      });
    } catch (const Error& e) {
      failure = e.what();
    }
    csv.close();  // the rows up to a failure stay a complete table
  }
  try {
    if (!failure.empty()) throw Error(failure);
    plot_run(model, csv_tmp, outputs.add(plot_path));
    if (!animation_path.empty()) animation.render(outputs.add(animation_path), info.name, frame_step);
  } catch (const Error& e) {
    outputs.commit_partial();
    throw Error(std::string(e.what()) + " (this run's rows are in " + partial_path(csv_path) + "; " + csv_path +
                " is left as it was)");
  }
  outputs.commit();

  ordered_json out;
  out["model"] = info.name;
  out["status"] = "ok";
  out["t_end"] = sim.time();
  ordered_json fired = ordered_json::array();
  for (const auto& f : sim.fired()) fired.push_back({{"event", sim.events()[f.event].name}, {"time", f.t}});
  out["events"] = fired;
  out["coordinates"] = quantities_json<ordered_json>(model, Quantity::kCoordinate);
  out["q"] = vector_json(sim.data().q);
  out["qd"] = vector_json(sim.data().qd);
  out["energy_initial"] = energy0;
  out["energy_final"] = energy;
  out["work"] = sim.work();
  out["energy_balance_error"] = worst_balance;
  out["constraint_residual_max"] = worst_residual;
  out["steps"] = sim.steps();
  out["rhs_evaluations"] = sim.rhs_evaluations();
  ordered_json files = {csv_path, plot_path};
  if (!animation_path.empty()) files.push_back(animation_path);
  out["files"] = files;
  Units units;
  units.set("t_end", "s").set("events.time", "s").state(model, "", "q,qd");
  for (const char* key : {"energy_initial", "energy_final", "work", "energy_balance_error"}) units.set(key, "J");
  units.set("constraint_residual_max", "m");
  out["units"] = units.json<ordered_json>();
  if (o.json) {
    check_finite_json(out, "simulate");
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
