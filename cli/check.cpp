// biodyn check MODEL: a model (built in or a file) verified by independent
// computations (biodyn/check.hpp); a one-screen report or --json, exit 1
// when a check fails.
#include <cmath>
#include <cstdio>
#include <iostream>
#include <limits>

#include "biodyn/check.hpp"
#include "biodyn/load_model.hpp"
#include "cli.hpp"

namespace biodyn::cli {

// The help text of `biodyn check` (for biodyn check --help).

namespace {

long parse_count(const Options& o, const std::string& key, long fallback, long low, long high) {
  auto it = o.values.find(key);
  if (it == o.values.end()) return fallback;
  const double v = parse_number(it->second, key);
  if (v != std::floor(v) || v < static_cast<double>(low) || v > static_cast<double>(high))
    throw Error(key + ": expected a whole number from " + std::to_string(low) + " to " + std::to_string(high) +
                ", got " + quote(it->second));
  return static_cast<long>(v);
}

std::string status_word(const CheckFigure& f) {
  if (f.status == "not_applicable") return "n/a";
  return f.passed ? "PASS" : "FAIL";
}

}  // namespace

int command_check(const Options& o) {
  const Model model = configured_model(o);
  CheckOptions options;
  options.seed = static_cast<unsigned>(parse_count(o, "--seed", 1, 0, 4294967295L));
  options.samples = static_cast<int>(parse_count(o, "--samples", 20, 1, 100000));
  options.motions = static_cast<int>(parse_count(o, "--motions", options.motions, 1, 10000));
  if (o.values.count("--motion-time")) {
    options.motion_time = parse_number(o.values.at("--motion-time"), "--motion-time");
    if (!(options.motion_time > 0))
      throw Error("--motion-time: expected a positive time in s, got " + quote(o.values.at("--motion-time")));
  }
  // The second derivation: the same model file through biodyn-gen --derivation lagrange.
  const std::string& name = o.positional[0];
  try {
    const std::string file = is_model_file(name) ? name : built_in_model_file(model.info());
    options.second_derivation = &load_model_info(file, Derivation::kLagrange);
  } catch (const Error& e) {
    options.second_derivation_missing = std::string("no second derivation: ") + e.what();
  }
  const CheckReport report = check_model(model, options);

  if (o.json) {
    ordered_json out;
    out["model"] = report.model;
    out["seed"] = report.seed;
    out["samples"] = options.samples;
    out["states"] = {{"drawn", report.states_drawn}, {"valid", report.states_valid}};
    if (report.states_valid < report.states_drawn) out["states"]["last_skipped"] = report.last_invalid;
    ordered_json checks = ordered_json::array();
    for (const auto& f : report.checks)
      checks.push_back({{"name", f.name},
                        {"description", f.description},
                        {"value", f.value},
                        {"tolerance", f.tolerance},
                        {"unit", f.unit},
                        {"bound", f.upper_bound ? "upper" : "lower"},
                        {"passed", f.passed},
                        {"status", f.status},
                        {"samples", f.samples},
                        {"detail", f.detail}});
    out["checks"] = checks;
    out["status"] = report.passed() ? "ok" : "failed";
    std::cout << out.dump(2) << "\n";
  } else {
    std::printf("biodyn check %s (seed %u): %d valid random states of %d drawn\n", report.model.c_str(), report.seed,
                report.states_valid, report.states_drawn);
    if (report.states_valid < report.states_drawn)
      std::printf("  skipped states, the last: %s\n", escape_control(report.last_invalid).c_str());
    for (const auto& f : report.checks) {
      char value[32] = "         -";  // no figure: the check could not be made
      if (f.value < std::numeric_limits<double>::max() && f.status != "not_applicable") std::snprintf(value, sizeof value, "%10.3g", f.value);
      std::printf("  %-20s %s %s %-8.3g %-4s  %s\n", f.name.c_str(), value, f.upper_bound ? "<=" : "> ", f.tolerance,
                  status_word(f).c_str(), f.description.c_str());
      if (!f.passed || f.status == "not_applicable")
        std::printf("  %20s %s\n", "", escape_control(f.detail).c_str());
    }
    if (report.passed())
      std::printf("all %zu checks pass\n", report.checks.size());
    else
      std::printf("FAILED: %s\n", report.failed().c_str());
  }
  if (!report.passed()) {
    std::cerr << "biodyn: error: " << report.model << " fails check " << report.failed() << "\n";
    return 1;
  }
  return 0;
}

}  // namespace biodyn::cli
