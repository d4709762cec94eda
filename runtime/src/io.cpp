#include "biodyn/io.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>

#include <unistd.h>

#include "biodyn/error.hpp"
#include "biodyn/finite.hpp"

namespace biodyn {
namespace fs = std::filesystem;

namespace {
// A temporary name beside `path`, unique to this process, so two programs
// writing the same result never write into one temporary file.
std::string temporary_for(const std::string& path) { return path + ".tmp" + std::to_string(::getpid()); }

void make_parent(const std::string& path) {
  const fs::path parent = fs::path(path).parent_path();
  std::error_code ec;
  if (!parent.empty()) fs::create_directories(parent, ec);
}
}  // namespace

void write_file_atomic(const std::string& path, const std::string& text) {
  make_parent(path);
  const std::string tmp = temporary_for(path);
  {
    std::ofstream out(tmp, std::ios::binary);
    if (!out) throw Error(path + ": cannot write the file (is the folder writable?)");
    out << text;
    if (!out.flush()) throw Error(path + ": write failed");
  }
  std::error_code ec;
  fs::rename(tmp, path, ec);
  if (ec) throw Error(path + ": cannot rename the temporary file: " + ec.message());
}

CsvWriter::CsvWriter(std::string path, const std::vector<std::string>& columns)
    : path_(std::move(path)), tmp_(temporary_for(path_)), columns_(columns.size()) {
  make_parent(path_);
  out_.open(tmp_, std::ios::binary);
  if (!out_) throw Error(path_ + ": cannot write the file (is the folder writable?)");
  open_ = true;
  for (size_t i = 0; i < columns.size(); ++i) out_ << (i ? "," : "") << columns[i];
  out_ << "\n";
}

CsvWriter::~CsvWriter() {
  try {
    close();
  } catch (...) {  // a destructor must not throw; close() reports errors when called directly
  }
}

void CsvWriter::row(const std::vector<double>& values) {
  if (values.size() != columns_) throw Error(path_ + ": internal error: row has the wrong number of columns");
  for (size_t i = 0; i < values.size(); ++i)
    if (!std::isfinite(values[i]))
      throw Error(path_ + ": refusing to write a non-finite value (" + non_finite_text(values[i]) + ") in column " +
                  std::to_string(i + 1) + " of a row");
  char buf[32];
  for (size_t i = 0; i < values.size(); ++i) {
    std::snprintf(buf, sizeof buf, "%.17g", values[i]);
    out_ << (i ? "," : "") << buf;
  }
  out_ << "\n";
}

void CsvWriter::close() {
  if (!open_) return;
  open_ = false;
  out_.close();
  if (!out_) throw Error(path_ + ": write failed");
  std::error_code ec;
  fs::rename(tmp_, path_, ec);
  if (ec) throw Error(path_ + ": cannot rename the temporary file: " + ec.message());
}

namespace {
// Runs gnuplot on `script` with the terminal line `terminal`, writing a
// temporary image beside `image_path` that is renamed when gnuplot succeeds.
void run_gnuplot(const std::string& image_path, const std::string& terminal, const std::string& script) {
  make_parent(image_path);
  const std::string extension = fs::path(image_path).extension().string();
  const std::string tmp_image = temporary_for(image_path) + extension;
  const std::string script_path = temporary_for(image_path) + ".gp";
  write_file_atomic(script_path, terminal + "\nset output '" + tmp_image + "'\n" + script + "\nset output\n");
  const std::string command = "gnuplot '" + script_path + "' 2>&1";
  FILE* pipe = popen(command.c_str(), "r");
  if (!pipe) throw Error("cannot run gnuplot (install the gnuplot-nox package)");
  std::string messages;
  char buf[512];
  while (fgets(buf, sizeof buf, pipe)) messages += buf;
  const int status = pclose(pipe);
  std::error_code ignored;
  fs::remove(script_path, ignored);
  if (status != 0) {
    fs::remove(tmp_image, ignored);
    if (messages.find("not found") != std::string::npos || WEXITSTATUS(status) == 127)
      throw Error("gnuplot is not installed (apt-get install gnuplot-nox); needed for " + image_path);
    const auto newline = messages.find_last_not_of("\n");
    throw Error("gnuplot failed on " + image_path + ": " + messages.substr(0, newline + 1));
  }
  std::error_code ec;
  fs::rename(tmp_image, image_path, ec);
  if (ec) throw Error(image_path + ": cannot rename the temporary file: " + ec.message());
}
}  // namespace

void render_plot(const std::string& png_path, const std::string& script, int width, int height) {
  run_gnuplot(png_path,
              "set terminal pngcairo size " + std::to_string(width) + "," + std::to_string(height) +
                  " noenhanced font 'Sans,11'",
              script);
}

void render_animation(const std::string& gif_path, const std::string& script, double frame_seconds, int width,
                      int height) {
  const int delay = std::max(1, static_cast<int>(std::lround(frame_seconds * 100.0)));  // in 1/100 s
  run_gnuplot(gif_path,
              "set terminal gif animate delay " + std::to_string(delay) + " loop 0 optimize size " +
                  std::to_string(width) + "," + std::to_string(height) + " noenhanced",
              script);
}

}  // namespace biodyn
