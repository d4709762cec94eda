// biodyn studies | study: the registered studies (analysis/studies).
#include <cmath>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <set>

#include "biodyn/registry.hpp"
#include "cli.hpp"
#include "biodyn/analysis/study.hpp"

namespace biodyn::cli {

int command_studies(const Options& o) {
  if (o.json) {
    // The same keys as everywhere (docs/outputs.md): `study`, `model`.
    ordered_json out = ordered_json::array();
    for (const auto& s : biodyn::studies::all_studies())
      out.push_back({{"study", s.name}, {"model", s.model}, {"description", s.doc}, {"options", s.options}});
    std::cout << out.dump(2) << "\n";
    return 0;
  }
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
  if (auto it = o.values.find("--name"); it != o.values.end()) args.name = it->second;
  if (auto it = o.values.find("--preset"); it != o.values.end()) args.preset = it->second;
  if (auto it = o.values.find("--model"); it != o.values.end()) args.model = it->second;
  const Model model(find_model(args.model.empty() ? study.model : args.model));
  args.parameters = parameter_values(model, o);
  if (auto it = o.values.find("--set"); it != o.values.end()) {
    // Study options are numbers in the units the study's --help lists; an
    // angle option (in degrees) also takes a value with deg or pi.
    std::set<std::string> plain;
    const auto values = parse_assignments(it->second, "--set", [&](const std::string& key) {
      plain.insert(key);
      return 1.0;
    });
    for (const auto& [key, value] : values)
      args.options[key] = biodyn::studies::study_option_value(study, key, value, !plain.count(key));
  }
  biodyn::studies::StudyReport report;
  const std::string summary = biodyn::studies::run_study(study, args, &report);
  // The text summary: on stdout, or on stderr when stdout carries the JSON.
  std::FILE* text = o.json ? stderr : stdout;
  for (const auto& line : report.lines) std::fprintf(text, "%s: %s\n", study.name, line.c_str());
  for (const auto& file : report.files) std::fprintf(text, "%s: wrote %s\n", study.name, file.c_str());
  if (o.json) {
    std::ifstream in(summary);
    std::cout << in.rdbuf();
  }
  return 0;
}

}  // namespace biodyn::cli
