// The studies: each reproduces (and goes beyond) one analysis of a seed
// document, writes CSV, a JSON summary and PNG plots under a results folder,
// and is run by `biodyn study NAME` or by its own example program
// (examples/study_NAME).
#pragma once

#include <nlohmann/json.hpp>

#include <map>
#include <span>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "biodyn/io.hpp"
#include "biodyn/model.hpp"

namespace biodyn::studies {

/// What the user asked for: where results go, which preset and parameter
/// overrides apply to the study's model, and study-specific options
/// (`--set key=value,...`). Angles in parameters are SI (rad) here; the CLI
/// converts degrees.
struct StudyArgs {
  std::string results_dir = "results";
  std::string preset;  ///< comma-separated preset names, applied in order
  std::vector<std::pair<std::string, double>> parameters;
  std::map<std::string, double> options;
  std::string model;  ///< another model, for studies that take one (picture)
  bool quiet = false;
};

/// Collects what a study writes, as one OutputSet: the files appear in the
/// results folder together, when `finish` writes the JSON summary (last); a
/// study that fails leaves the results of an earlier run as they were.
class StudyOutput {
 public:
  StudyOutput(std::string study, const StudyArgs& args);
  /// Where to write results_dir/<study>_<suffix> (suffix such as
  /// "table.csv", a plain name): a temporary name until `finish`.
  std::string path(const std::string& suffix);
  const std::vector<std::string>& files() const { return files_; }
  nlohmann::ordered_json summary;
  /// Writes results_dir/<study>.json (the summary plus the list of files).
  std::string finish();

 private:
  std::string study_, dir_;
  std::vector<std::string> files_;
  OutputSet set_;
};

struct Study {
  const char* name;
  const char* doc;         ///< one line: what it reproduces
  const char* model;       ///< the model it runs on
  const char* options;     ///< "key=default: meaning; ..." for --help
  void (*run)(const StudyArgs& args, StudyOutput& out);
};

/// Every study, sorted by name.
std::span<const Study> all_studies();

/// Adds a study to the list (used through BIODYN_REGISTER_STUDY at namespace
/// scope in the study's file; the studies are an object library, so every
/// file is linked).
bool register_study(const Study& study);
#define BIODYN_REGISTER_STUDY(var, ...) \
  static const bool var = ::biodyn::studies::register_study(::biodyn::studies::Study{__VA_ARGS__})
/// The study called `name`; throws biodyn::Error listing the known ones.
const Study& find_study(std::string_view name);
/// Runs a study and returns the path of its JSON summary.
std::string run_study(const Study& study, const StudyArgs& args);

/// The study's model with the user's preset and parameters applied (checked).
Model configured_model(const char* name, const StudyArgs& args);
/// A study option, or its default; throws Error naming unknown options
/// (a study calls `allow_options` first with the ones it takes).
double option(const StudyArgs& args, const std::string& key, double fallback);
void allow_options(const StudyArgs& args, const std::string& study, const std::vector<std::string>& keys);

}  // namespace biodyn::studies
