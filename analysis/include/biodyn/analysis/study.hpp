// The studies: each reproduces (and goes beyond) one analysis of a seed
// document, writes CSV, a JSON summary and PNG plots under a results folder,
// and is run by `biodyn study NAME` or by its own example program
// (examples/study_NAME).
#pragma once

#include <nlohmann/json.hpp>

#include <chrono>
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
  /// Base name of the output files (<name>.json, <name>_<suffix>); empty:
  /// the study's name. Replacing the results of a run with other settings
  /// is said on stderr (docs/outputs.md).
  std::string name;
  std::string preset;  ///< comma-separated preset names, applied in order
  std::vector<std::pair<std::string, double>> parameters;
  std::map<std::string, double> options;
  std::string model;  ///< another model, for studies that take one (picture)
  bool quiet = false;  ///< no progress lines on stderr
};

/// Progress of long work on stderr ("learning: start 3/12, row 2/4"), at
/// most one line a second unless forced; silent when the run is quiet.
class Progress {
 public:
  Progress(std::string study, bool quiet) : study_(std::move(study)), quiet_(quiet) {}
  void operator()(const std::string& what, bool force = false);

 private:
  std::string study_;
  bool quiet_;
  std::chrono::steady_clock::time_point last_{};
};

/// What a finished run produced, for the caller to tell the user.
struct StudyReport {
  std::string name;                ///< the base name used for the files
  std::string summary_path;        ///< <results_dir>/<name>.json
  std::vector<std::string> files;  ///< every file written, the summary last
  std::vector<std::string> lines;  ///< the text summary: the main result in a few lines
};

/// Collects what a study writes, as one OutputSet: the files appear in the
/// results folder together, when `finish` writes the JSON summary (last); a
/// study that fails leaves the results of an earlier run as they were.
class StudyOutput {
 public:
  StudyOutput(std::string study, const StudyArgs& args);
  /// Where to write results_dir/<name>_<suffix> (suffix such as
  /// "table.csv", a plain name): a temporary name until `finish`.
  std::string path(const std::string& suffix);
  const std::vector<std::string>& files() const { return files_; }
  const std::string& name() const { return name_; }
  nlohmann::ordered_json summary;
  /// One line of the text summary the user sees at the end (the main
  /// result: "fastest revolution 0.3163 s at ..."); also kept in the JSON.
  void say(std::string line) { lines_.push_back(std::move(line)); }
  const std::vector<std::string>& lines() const { return lines_; }
  /// Progress of the study's long work (stderr, rate-limited).
  Progress progress;
  /// Writes results_dir/<name>.json (the summary plus the list of files)
  /// and renames every file into place, as a set.
  std::string finish();

 private:
  std::string study_, name_, dir_, settings_;
  bool quiet_;
  std::vector<std::string> files_, lines_;
  OutputSet set_;
};

struct Study {
  const char* name;
  const char* doc;         ///< one line: what it reproduces
  const char* model;       ///< the model it runs on
  const char* options;     ///< "key=default: meaning; ..." for --help
  void (*run)(const StudyArgs& args, StudyOutput& out);
  /// The keys of `options` whose values are angles in degrees, comma
  /// separated ("theta4_0,theta3"): a value written there with deg or pi
  /// (`--set theta3=pi/6`) is converted to degrees; elsewhere it is refused.
  const char* angle_options = nullptr;
};

/// A study option's value as written: `value` as evaluated (rad when `unit`,
/// the text naming deg or pi), in the option's units; throws Error naming
/// the key when a unit is given to an option that is not an angle.
double study_option_value(const Study& study, const std::string& key, double value, bool unit);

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
/// Runs a study and returns the path of its JSON summary; `report`, when
/// given, receives the name used, the files and the text summary.
std::string run_study(const Study& study, const StudyArgs& args, StudyReport* report = nullptr);
/// The base name of a run's output files (see StudyArgs::name).
std::string output_name(const Study& study, const StudyArgs& args);

/// The study's model with the user's preset and parameters applied (checked).
Model configured_model(const char* name, const StudyArgs& args);
/// A study option, or its default; throws Error naming unknown options
/// (a study calls `allow_options` first with the ones it takes).
double option(const StudyArgs& args, const std::string& key, double fallback);
void allow_options(const StudyArgs& args, const std::string& study, const std::vector<std::string>& keys);

}  // namespace biodyn::studies
