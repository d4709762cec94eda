#include "biodyn/analysis/study.hpp"

#include <filesystem>
#include <fstream>

#include "biodyn/error.hpp"
#include "biodyn/finite.hpp"
#include "biodyn/input/suggest.hpp"
#include "biodyn/io.hpp"
#include "biodyn/registry.hpp"
#include <algorithm>
#include <cstdint>
#include <cstdio>
#include <sstream>

namespace biodyn::studies {

void Progress::operator()(const std::string& what, bool force) {
  if (quiet_) return;
  const auto now = std::chrono::steady_clock::now();
  if (!force && last_ != std::chrono::steady_clock::time_point{} && now - last_ < std::chrono::seconds(1)) return;
  last_ = now;
  std::fprintf(stderr, "%s: %s\n", study_.c_str(), what.c_str());
}

namespace {
// The settings that make a run differ from the study's defaults, in a
// canonical order; empty for a default run.
std::string settings_key(const StudyArgs& args) {
  std::ostringstream key;
  key.precision(17);
  if (!args.model.empty()) key << "model=" << args.model << ";";
  if (!args.preset.empty()) key << "preset=" << args.preset << ";";
  for (const auto& [name, value] : args.parameters) key << "param:" << name << "=" << value << ";";
  for (const auto& [name, value] : args.options) key << "set:" << name << "=" << value << ";";
  return key.str();
}

std::string name_for(const std::string& study, const StudyArgs& args) {
  if (args.name.empty()) return study;
  if (const std::string why = outside_folder_problem(args.name, true); !why.empty())
    throw Error("study " + study + ": the output name '" + args.name + "' " + why);
  return args.name;
}
}  // namespace

std::string output_name(const Study& study, const StudyArgs& args) { return name_for(study.name, args); }

StudyOutput::StudyOutput(std::string study, const StudyArgs& args)
    : progress(study, args.quiet),
      study_(std::move(study)),
      name_(name_for(study_, args)),
      dir_(args.results_dir),
      settings_(settings_key(args)),
      quiet_(args.quiet) {
  std::error_code ec;
  std::filesystem::create_directories(dir_, ec);
  if (ec) throw Error(dir_ + ": cannot create the results folder: " + ec.message());
  summary["study"] = study_;
  if (name_ != study_) summary["name"] = name_;
  summary["settings"] = settings_;
}

std::string StudyOutput::path(const std::string& suffix) {
  if (const std::string why = outside_folder_problem(suffix, true); !why.empty())
    throw Error("study " + study_ + ": internal error: the file name '" + suffix + "' " + why);
  const std::string p = (std::filesystem::path(dir_) / (name_ + "_" + suffix)).string();
  if (std::find(files_.begin(), files_.end(), p) == files_.end()) files_.push_back(p);
  return set_.add(p);
}

std::string StudyOutput::finish() {
  const std::string p = (std::filesystem::path(dir_) / (name_ + ".json")).string();
  // Replacing the results of a run with other settings is said, not silent.
  if (std::ifstream old(p); old && !quiet_) {
    const auto before = nlohmann::json::parse(old, nullptr, false);
    if (before.is_object() && before.value("settings", std::string()) != settings_)
      std::fprintf(stderr, "%s: replacing %s of a run with other settings ('%s'); --name NAME keeps both\n",
                   study_.c_str(), p.c_str(), before.value("settings", std::string()).c_str());
  }
  if (!lines_.empty()) summary["summary"] = lines_;
  files_.push_back(p);
  summary["files"] = files_;
  check_finite_json(summary, p);
  write_file_atomic(set_.add_summary(p), summary.dump(2) + "\n");
  set_.commit();
  return p;
}

namespace {
std::vector<Study>& registry() {
  static std::vector<Study> studies;
  return studies;
}
}  // namespace

bool register_study(const Study& study) {
  auto& r = registry();
  r.push_back(study);
  std::sort(r.begin(), r.end(), [](const Study& a, const Study& b) { return std::string_view(a.name) < b.name; });
  return true;
}

std::span<const Study> all_studies() { return registry(); }

const Study& find_study(std::string_view name) {
  std::vector<std::string> known;
  for (const Study& s : all_studies()) {
    if (name == s.name) return s;
    known.emplace_back(s.name);
  }
  throw Error("unknown study " + quote(name) + input::hint(name, known) + " (biodyn studies lists them)");
}

double study_option_value(const Study& study, const std::string& key, double value, bool unit) {
  if (!unit) return value;
  std::string_view list = study.angle_options ? study.angle_options : "";
  while (!list.empty()) {
    const size_t comma = list.find(',');
    if (list.substr(0, comma) == key) return value * 180 / 3.14159265358979323846;  // rad -> deg
    if (comma == std::string_view::npos) break;
    list.remove_prefix(comma + 1);
  }
  throw Error("study " + std::string(study.name) + " option " + quote(key) +
              " is not an angle: give a plain number in the units biodyn study " + study.name +
              " --help lists, without deg or pi");
}

std::string run_study(const Study& study, const StudyArgs& args, StudyReport* report) {
  StudyOutput out(study.name, args);
  study.run(args, out);
  const std::string path = out.finish();
  if (report) *report = {out.name(), path, out.files(), out.lines()};
  return path;
}

Model configured_model(const char* name, const StudyArgs& args) {
  Model model(find_model(name));
  if (!args.preset.empty()) model = model.with_presets(std::string_view(args.preset));  // "a,b": in order
  if (!args.parameters.empty()) model = model.with_parameters(args.parameters);
  return model;
}

double option(const StudyArgs& args, const std::string& key, double fallback) {
  auto it = args.options.find(key);
  return it == args.options.end() ? fallback : it->second;
}

void allow_options(const StudyArgs& args, const std::string& study, const std::vector<std::string>& keys) {
  for (const auto& [key, value] : args.options) {
    if (std::find(keys.begin(), keys.end(), key) != keys.end()) continue;
    throw Error("study " + study + ": unknown option " + quote(key) + input::hint(key, keys));
  }
}

}  // namespace biodyn::studies
