// The main demo: the rower's legs (rowing_legs) evaluated along the drive,
// from the catch (q1 = 66.6 deg) until the included knee angle reaches
// 164 deg, with the shank turning at a constant rate so that the drive takes
// one third of a 3 s stroke. Writes results/rowing_sweep.csv and
// results/rowing_sweep.png (knee angle, slider position, energies).
//
//   rowing_sweep [RESULTS_DIR]
#include <cmath>
#include <cstdio>
#include <iostream>
#include <string>

#include "biodyn/dynamics.hpp"
#include "biodyn/error.hpp"
#include "biodyn/io.hpp"
#include "biodyn/registry.hpp"
#include "biodyn/units.hpp"

int main(int argc, char** argv) {
  try {
    const std::string dir = argc > 1 ? argv[1] : "results";
    const biodyn::Model model(biodyn::find_model("rowing_legs"));
    biodyn::Data data(model);
    const int q1 = model.coordinate_index("q1"), q2 = model.coordinate_index("q2"),
              q3 = model.coordinate_index("q3");
    const int knee = model.output_index("knee_angle"), power = model.output_index("slider_power");
    const int ns = model.num_segments();

    // The finish: knee angle pi/2 + q2 - q1 = 164 deg, found by bisection
    // along the drive (q1 falls from the catch as the legs extend).
    const double catch_q1 = model.info().coordinates[q1].guess;
    const double finish_knee = 164.0 * M_PI / 180.0;
    auto knee_at = [&](double shank) {
      biodyn::assemble(model, data, &shank);
      return M_PI / 2 + data.q[q2] - data.q[q1];
    };
    double lo = 5.0 * M_PI / 180.0, hi = catch_q1;  // knee(lo) > 164 deg > knee(hi)
    for (int i = 0; i < 60; ++i) {
      const double mid = 0.5 * (lo + hi);
      (knee_at(mid) > finish_knee ? lo : hi) = mid;
    }
    const double finish_q1 = 0.5 * (lo + hi);
    const double drive_time = 1.0;  // s, one third of a 3 s stroke
    const double rate = (finish_q1 - catch_q1) / drive_time;

    // Header cells "name [unit]" (docs/outputs.md), SI values.
    using biodyn::header_cell;
    std::vector<std::string> columns = {header_cell("t", "s")};
    for (int i : {q1, q2, q3}) columns.push_back(header_cell(model.info().coordinates[i].name, biodyn::coordinate_unit(model, i)));
    for (int i : {q1, q2, q3})
      columns.push_back(header_cell(std::string(model.info().coordinates[i].name) + "_d", biodyn::rate_unit(model, i)));
    columns.push_back(header_cell("knee_angle", biodyn::output_unit(model, knee)));
    columns.push_back(header_cell("T_knee_constant_rate", biodyn::input_unit(model, 0)));
    for (int s = 0; s < ns; ++s) {
      columns.push_back(header_cell(std::string("kinetic_") + model.info().segments[s].name, "J"));
      columns.push_back(header_cell(std::string("potential_") + model.info().segments[s].name, "J"));
    }
    for (const char* c : {"kinetic", "potential", "total"}) columns.push_back(header_cell(c, "J"));
    columns.push_back(header_cell("slider_power", biodyn::output_unit(model, power)));
    // The table and its plot appear together (one output set), or not at all.
    biodyn::OutputSet outputs;
    const std::string csv_path = dir + "/rowing_sweep.csv", png = dir + "/rowing_sweep.png";
    biodyn::CsvWriter csv(outputs.add(csv_path), columns);

    biodyn::assemble(model, data, &catch_q1);
    const int n = 200;
    for (int i = 0; i <= n; ++i) {
      const double t = drive_time * i / n;
      data.q[q1] = catch_q1 + rate * t;
      biodyn::solve_positions(model, data);  // from the previous solution
      data.qd[q1] = rate;
      biodyn::solve_velocities(model, data);
      // The knee torque that keeps the shank rate constant: q1'' = f + G u = 0.
      data.u.setZero();
      biodyn::forward_dynamics(model, data);
      biodyn::compute_g_matrix(model, data);
      data.u[0] = -data.drift[0] / data.g_matrix(0, 0);
      biodyn::forward_dynamics(model, data);
      biodyn::compute_energy(model, data);
      biodyn::compute_outputs(model, data);
      std::vector<double> row = {t, data.q[q1], data.q[q2], data.q[q3], data.qd[q1], data.qd[q2], data.qd[q3],
                                 data.outputs[knee], data.u[0]};
      for (int s = 0; s < ns; ++s) {
        row.push_back(data.energy[s]);
        row.push_back(data.energy[ns + s]);
      }
      row.push_back(data.energy[2 * ns]);
      row.push_back(data.energy[2 * ns + 1]);
      row.push_back(data.energy[2 * ns + 2]);
      row.push_back(data.outputs[power]);
      csv.row(row);
    }
    csv.close();

    // Columns by position: 8 knee angle (rad, plotted in deg), 4 q3, then
    // the energies after the per-segment ones.
    const std::string energy = std::to_string(10 + 2 * ns);
    biodyn::render_plot(outputs.add(png),
                        "set datafile separator ','\n"
                        "set multiplot layout 3,1 title 'rowing_legs: drive from the catch (q1 = 66.6 deg) to a "
                        "164 deg knee in 1 s'\n"
                        "set grid\nset key outside right\nset lmargin 10\nset rmargin 16\nset xlabel 't [s]'\n"
                        "set ylabel 'knee angle [deg]'\n"
                        "plot " + biodyn::gnuplot_string(csv.path()) + " skip 1 using 1:($8*180/pi) with lines lw 2 title 'knee'\n"
                        "set ylabel 'slider q3 [m]'\n"
                        "plot '' skip 1 using 1:4 with lines lw 2 title 'q3'\n"
                        "set ylabel 'energy [J]'\n"
                        "plot '' skip 1 using 1:" + energy + " with lines lw 2 title 'kinetic', "
                        "'' skip 1 using 1:" + std::to_string(11 + 2 * ns) + " with lines lw 2 title 'potential', "
                        "'' skip 1 using 1:" + std::to_string(12 + 2 * ns) + " with lines lw 2 title 'total'\n"
                        "unset multiplot\n",
                        1000, 900);
    outputs.commit();
    std::printf("rowing_legs drive: catch q1 = %.2f deg, finish q1 = %.2f deg (knee 164 deg), %d states\n",
                catch_q1 * 180 / M_PI, finish_q1 * 180 / M_PI, n + 1);
    std::printf("wrote %s and %s\n", csv_path.c_str(), png.c_str());
    return 0;
  } catch (const std::exception& e) {
    std::cerr << "rowing_sweep: error: " << e.what() << "\n";
    return 1;
  }
}
