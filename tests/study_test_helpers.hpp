// What the studies' tests share: running a study into a per-process results
// folder and reading its JSON summary, and checking one-line errors.
#pragma once

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <string>
#include <utility>

#include "biodyn/error.hpp"
#include "biodyn/analysis/study.hpp"

namespace study_test {

using Options = std::map<std::string, double>;

/// <tmp>/biodyn_study_<study>_test_<pid>_<tag>: parallel ctest processes do
/// not share files.
inline std::filesystem::path results_dir(const std::string& study, const std::string& tag) {
  return std::filesystem::temp_directory_path() /
         ("biodyn_study_" + study + "_test_" + std::to_string(::getpid()) + "_" + tag);
}

/// Runs `study` with `options` into results_dir(study, tag); its summary.
inline nlohmann::json run(const std::string& study, const std::string& tag, const Options& options) {
  const auto dir = results_dir(study, tag);
  std::filesystem::remove_all(dir);
  biodyn::studies::StudyArgs args;
  args.results_dir = dir.string();
  args.quiet = true;
  args.options = options;
  std::ifstream in(biodyn::studies::run_study(biodyn::studies::find_study(study), args));
  return nlohmann::json::parse(in);
}

/// Each options set must fail with one line containing its fragment.
template <size_t N>
void expect_one_line_errors(const std::string& study, const std::pair<Options, std::string> (&cases)[N]) {
  for (const auto& [options, fragment] : cases) {
    std::string message;
    try {
      run(study, "bad", options);
    } catch (const biodyn::Error& e) {
      message = e.what();
    }
    EXPECT_NE(message.find(fragment), std::string::npos) << "'" << message << "' lacks '" << fragment << "'";
    EXPECT_EQ(message.find('\n'), std::string::npos) << message;
  }
}

}  // namespace study_test
