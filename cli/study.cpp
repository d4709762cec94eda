// biodyn studies | study: the registered studies (examples/studies).
#include <cmath>
#include <cstdio>
#include <fstream>
#include <iostream>

#include "biodyn/registry.hpp"
#include "cli.hpp"
#include "study.hpp"

namespace biodyn::cli {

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
  const Model model(find_model(args.model.empty() ? study.model : args.model));
  args.parameters = parameter_values(model, o);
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

}  // namespace biodyn::cli
