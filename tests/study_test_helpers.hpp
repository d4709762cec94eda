// What the studies' tests share: running a study into a per-process results
// folder and reading its JSON summary, reading its CSV files, and checking
// one-line errors.
#pragma once

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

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

/// A CSV file as the studies write it: a header line of cells `name [unit]`
/// (or bare `name`), then rows of numbers; an empty cell is a gap
/// (CsvWriter::row_with_gaps) and reads as NaN.
struct Csv {
  std::vector<std::string> header;        // the header cells as written
  std::vector<std::vector<double>> rows;  // every row has header.size() cells

  /// The column whose cell is `name` or whose bare name (the cell without
  /// its ` [unit]`) is `name`; a test failure and 0 when there is none.
  size_t column(const std::string& name) const {
    for (size_t i = 0; i < header.size(); ++i)
      if (header[i] == name || bare(header[i]) == name) return i;
    ADD_FAILURE() << "no column '" << name << "'";
    return 0;
  }
  /// The unit in the header cell of column `name` ("" when it has none).
  std::string unit(const std::string& name) const {
    const std::string& cell = header[column(name)];
    const size_t open = cell.rfind(" [");
    return open == std::string::npos || cell.back() != ']' ? "" : cell.substr(open + 2, cell.size() - open - 3);
  }
  /// Every row's value in column `name`.
  std::vector<double> values(const std::string& name) const {
    const size_t k = column(name);
    std::vector<double> out;
    for (const auto& row : rows) out.push_back(row.at(k));
    return out;
  }
  /// Row `r`'s value in column `name`.
  double at(size_t r, const std::string& name) const { return rows.at(r).at(column(name)); }

  static std::string bare(const std::string& cell) {
    const size_t open = cell.rfind(" [");
    return open == std::string::npos || cell.empty() || cell.back() != ']' ? cell : cell.substr(0, open);
  }
};

/// Reads `path` (a test failure if it cannot be opened, a cell is not a
/// number or a row's length differs from the header's).
inline Csv read_csv(const std::filesystem::path& path) {
  Csv csv;
  std::ifstream in(path);
  EXPECT_TRUE(in.good()) << "cannot read " << path;
  std::string line, cell;
  std::getline(in, line);
  for (std::stringstream s(line); std::getline(s, cell, ',');) csv.header.push_back(cell);
  while (std::getline(in, line)) {
    auto& row = csv.rows.emplace_back();
    for (std::stringstream s(line); std::getline(s, cell, ',');) {
      if (cell.empty()) {
        row.push_back(std::numeric_limits<double>::quiet_NaN());
        continue;
      }
      size_t used = 0;
      double value = std::numeric_limits<double>::quiet_NaN();
      try {
        value = std::stod(cell, &used);
      } catch (const std::exception&) {
      }
      EXPECT_EQ(used, cell.size()) << path << ": '" << cell << "' is not a number";
      row.push_back(value);
    }
    if (!line.empty() && line.back() == ',') row.push_back(std::numeric_limits<double>::quiet_NaN());
    EXPECT_EQ(row.size(), csv.header.size()) << path << ": " << line;
  }
  return csv;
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
