#include "study.hpp"

#include <filesystem>

#include "biodyn/error.hpp"
#include "biodyn/finite.hpp"
#include "biodyn/input/suggest.hpp"
#include "biodyn/io.hpp"
#include "biodyn/registry.hpp"
#include <algorithm>

namespace biodyn::studies {

StudyOutput::StudyOutput(std::string study, const StudyArgs& args)
    : study_(std::move(study)), dir_(args.results_dir) {
  std::error_code ec;
  std::filesystem::create_directories(dir_, ec);
  if (ec) throw Error(dir_ + ": cannot create the results folder: " + ec.message());
  summary["study"] = study_;
}

std::string StudyOutput::path(const std::string& suffix) {
  if (const std::string why = outside_folder_problem(suffix, true); !why.empty())
    throw Error("study " + study_ + ": internal error: the file name '" + suffix + "' " + why);
  const std::string p = (std::filesystem::path(dir_) / (study_ + "_" + suffix)).string();
  if (std::find(files_.begin(), files_.end(), p) == files_.end()) files_.push_back(p);
  return set_.add(p);
}

std::string StudyOutput::finish() {
  const std::string p = (std::filesystem::path(dir_) / (study_ + ".json")).string();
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

std::string run_study(const Study& study, const StudyArgs& args) {
  StudyOutput out(study.name, args);
  study.run(args, out);
  return out.finish();
}

Model configured_model(const char* name, const StudyArgs& args) {
  Model model(find_model(name));
  if (!args.preset.empty()) model = model.with_presets(args.preset);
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
