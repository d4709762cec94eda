// One study as its own program: study_NAME [RESULTS_DIR]. The same study runs
// as `biodyn study NAME`, which also takes presets, parameters and options.
#include <cstdio>
#include <iostream>
#include <string_view>

#include "biodyn/analysis/study.hpp"

#ifndef BIODYN_STUDY
#error "BIODYN_STUDY must name the study"
#endif

int main(int argc, char** argv) {
  try {
    const std::string_view first = argc > 1 ? argv[1] : "";
    if (argc > 2 || (!first.empty() && first[0] == '-')) {
      const bool help = first == "--help" || first == "-h";
      std::fprintf(help ? stdout : stderr,
                   "usage: study_%s [RESULTS_DIR]   (default results/; `biodyn study %s --help` for its options)\n",
                   BIODYN_STUDY, BIODYN_STUDY);
      return help ? 0 : 2;
    }
    biodyn::studies::StudyArgs args;
    if (argc > 1) args.results_dir = argv[1];
    biodyn::studies::StudyReport report;
    biodyn::studies::run_study(biodyn::studies::find_study(BIODYN_STUDY), args, &report);
    for (const auto& line : report.lines) std::printf("%s\n", line.c_str());
    for (const auto& file : report.files) std::printf("wrote %s\n", file.c_str());
    return 0;
  } catch (const std::exception& e) {
    std::cerr << "study " << BIODYN_STUDY << ": error: " << e.what() << "\n";
    return 1;
  }
}
