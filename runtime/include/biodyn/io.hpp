// Results on disk: CSV tables and text files written through a temporary
// file and renamed, so a reader never sees half a file, and PNG plots and
// GIF animations rendered by gnuplot from those tables.
#pragma once

#include <fstream>
#include <string>
#include <vector>

namespace biodyn {

/// Writes `text` to `path` atomically (temporary file, then rename). Creates
/// missing parent folders. Throws Error naming the path on failure.
void write_file_atomic(const std::string& path, const std::string& text);

/// A CSV table written row by row to "<path>.tmp<pid>" and renamed to `path` by
/// close() or the destructor, so after an error the rows written so far form
/// a complete, readable table.
class CsvWriter {
 public:
  CsvWriter(std::string path, const std::vector<std::string>& columns);
  ~CsvWriter();
  CsvWriter(const CsvWriter&) = delete;
  CsvWriter& operator=(const CsvWriter&) = delete;

  void row(const std::vector<double>& values);
  void close();
  const std::string& path() const { return path_; }

 private:
  std::string path_, tmp_;
  std::ofstream out_;
  size_t columns_;
  bool open_ = false;
};

/// Renders a PNG with gnuplot. `script` is gnuplot commands without the
/// terminal and output lines, which this adds. Throws Error when gnuplot is
/// missing or fails.
void render_plot(const std::string& png_path, const std::string& script, int width = 1000, int height = 700);

/// Renders an animated GIF with gnuplot: every `plot` in `script` is a
/// frame, shown for `frame_seconds`. Throws Error as render_plot does.
void render_animation(const std::string& gif_path, const std::string& script, double frame_seconds, int width = 600,
                      int height = 600);

}  // namespace biodyn
