// Solve time of a muscle-driven optimal-control problem file and the phasing
// of its optimal activations (issue 15: the pedaling benchmark at 100
// intervals, docs/results.md). Not a test: it measures and reports.
//   muscle_optimize_bench PROBLEM.yaml [INTERVALS] [MAX_ITERATIONS]
// Prints Ipopt's status, iterations, wall and CPU time, the objective, and for
// each muscle its peak activation and the crank angles (or phases) where its
// activation is above half its peak. Exits 1 when the solve did not converge.
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>

#include "biodyn/error.hpp"
#include "biodyn/optimal_control.hpp"
#include "biodyn/problem_file.hpp"
#include "biodyn/registry.hpp"

int main(int argc, char** argv) {
  if (argc < 2) {
    std::fprintf(stderr, "usage: muscle_optimize_bench PROBLEM.yaml [INTERVALS] [MAX_ITERATIONS]\n");
    return 2;
  }
  try {
    auto file = biodyn::read_problem_file(argv[1], [](std::string_view n) -> const biodyn::ModelInfo& {
      return biodyn::find_model(n);
    });
    if (argc > 2) file.problem.intervals = std::atoi(argv[2]);
    if (argc > 3) file.problem.max_iterations = std::atoi(argv[3]);
    const auto s = biodyn::solve(file.model, file.problem);
    const auto& info = file.model.info();
    std::printf("%s: %s, %d intervals, %d iterations, %.3f s wall, %.3f s CPU, objective %.9g, duration %.6g s, "
                "max constraint violation %.2g\n",
                argv[1], s.status.c_str(), file.problem.intervals, s.iterations, s.solve_seconds, s.solve_cpu_seconds,
                s.objective, s.duration, s.max_constraint_violation);
    // The crank (theta4) when the model has one, else the phase.
    int crank = -1;
    for (int k = 0; k < info.num_coordinates; ++k)
      if (std::string(info.coordinates[k].name) == "theta4") crank = k;
    const int n = static_cast<int>(s.times.size());
    for (int m = 0; m < info.num_muscles; ++m) {
      double peak = 0, mean = 0;
      for (int p = 0; p < n; ++p) peak = std::max(peak, s.activations(p, m)), mean += s.activations(p, m) / n;
      std::string on;
      bool inside = false;
      for (int p = 0; p <= n; ++p) {
        const bool above = p < n && s.activations(p, m) > 0.5 * peak && peak > 0.02;
        if (above == inside) continue;
        const int at = std::min(p, n - 1);
        double where = crank >= 0 ? s.q(at, crank) * 180 / M_PI - 90 : s.times[at] / s.duration;
        const std::string name = info.muscles[m].name;
        if (crank >= 0 && name.size() > 2 && name.substr(name.size() - 2) == "_r") where += 180;  // right leg
        if (crank >= 0) where = std::fmod(std::fmod(where, 360) + 360, 360);
        char text[64];
        std::snprintf(text, sizeof text, crank >= 0 ? (inside ? "-%.0f" : " %.0f") : (inside ? "-%.2f" : " %.2f"),
                      where);
        on += text;
        inside = above;
      }
      double force = 0;
      for (int p = 0; p < n; ++p) force = std::max(force, s.tendon_forces(p, m));
      std::printf("  %-14s peak activation %.3f, mean %.3f, peak tendon force %.0f N, above half peak (%s):%s\n",
                  info.muscles[m].name, peak, mean, force, crank >= 0 ? "crank deg from own TDC" : "phase",
                  on.empty() ? " never" : on.c_str());
    }
    return s.converged ? 0 : 1;
  } catch (const biodyn::Error& e) {
    std::fprintf(stderr, "biodyn: error: %s\n", e.what());
    return 1;
  }
}
