// Results on disk, and the programs that help write them.
//
// Every file is written to a temporary name and renamed, so a reader never
// sees half a file; the files of one run form an OutputSet, committed as a
// unit (the summary renamed last), so a failed or killed run never replaces
// a complete earlier result. Temporaries and child processes are registered:
// SIGINT, SIGTERM, SIGHUP and SIGPIPE remove the temporaries and stop the
// children before the process dies of the signal. External programs
// (gnuplot, sweep points) start from an argument vector, never a shell, and
// die with the process that started them.
#pragma once

#include <sys/types.h>

#include <fstream>
#include <memory>
#include <string>
#include <vector>

namespace biodyn {

/// A file under a temporary name beside `path` (`path.tmpPID-N`), removed by
/// the destructor and by the cleanup signals unless committed. Nothing is
/// created: the name is for a writer (or a child process) to create.
class TemporaryFile {
 public:
  explicit TemporaryFile(const std::string& path);
  ~TemporaryFile();
  TemporaryFile(const TemporaryFile&) = delete;
  TemporaryFile& operator=(const TemporaryFile&) = delete;

  const std::string& path() const { return path_; }
  /// Renames the file to `destination` and forgets it. Throws Error naming
  /// `destination` on failure.
  void commit_to(const std::string& destination);
  /// Removes the file (if it exists) and forgets it.
  void discard();

 private:
  std::string path_;
  bool registered_ = false;
};

/// Writes `text` to `path` atomically (temporary file, then rename). Creates
/// missing parent folders. Throws Error naming the path on failure.
void write_file_atomic(const std::string& path, const std::string& text);

/// A CSV table written row by row to a temporary file and renamed to `path`
/// by close(), or by the destructor on a normal scope exit. When the scope
/// is left by an exception, the temporary is removed and `path` is left
/// as it was (an OutputSet keeps the rows of a failed run, see
/// commit_partial).
class CsvWriter {
 public:
  CsvWriter(std::string path, const std::vector<std::string>& columns);
  ~CsvWriter();
  CsvWriter(const CsvWriter&) = delete;
  CsvWriter& operator=(const CsvWriter&) = delete;

  /// One row; a non-finite value is refused (Error naming the column).
  void row(const std::vector<double>& values);
  /// One row of a table with gaps: a NaN is a quantity that does not exist
  /// there (the ankle angles of a configuration whose loops cannot close) and
  /// is written as an empty cell, never as "nan"; infinities are refused.
  void row_with_gaps(const std::vector<double>& values);
  void close();
  const std::string& path() const { return path_; }

 private:
  std::string path_;
  TemporaryFile tmp_;
  std::ofstream out_;
  size_t columns_;
  int uncaught_;
  bool open_ = false;
  void write(const std::vector<double>& values, bool gaps);
};

/// "results/run.csv" -> "results/run.partial.csv" (before the last
/// extension; "run" -> "run.partial"): where a failed run's files go.
std::string partial_path(const std::string& path);

/// The files of one run, written under temporary names and committed
/// together: add() gives the name to write a result to (through any writer
/// above, or gnuplot); commit() renames every file written, the summary
/// last, with the cleanup signals held off, so an interrupted run leaves the
/// earlier results as they were. A set neither committed nor
/// commit_partial()'d removes its temporaries when destroyed.
class OutputSet {
 public:
  OutputSet() = default;
  ~OutputSet();
  OutputSet(const OutputSet&) = delete;
  OutputSet& operator=(const OutputSet&) = delete;

  /// The temporary name to write the result `path` to (the same for the
  /// same path). Creates missing parent folders of `path`.
  std::string add(const std::string& path);
  /// add() for the summary, which is renamed after every other file.
  std::string add_summary(const std::string& path);
  /// Renames every written file to its path (a file never written is
  /// skipped) and removes what partial_path() of those paths left from an
  /// earlier failed run. Throws Error naming a file that cannot be renamed.
  void commit();
  /// For a failed run: renames every written file to partial_path() of its
  /// path, so the complete results of an earlier run stay in place.
  /// Returns the partial files, in the order added.
  std::vector<std::string> commit_partial();

 private:
  struct Entry {
    std::string path;
    std::unique_ptr<TemporaryFile> tmp;
  };
  std::vector<std::string> rename_all(bool partial);
  std::vector<Entry> entries_;
  int summary_ = -1;
};

/// Why `path` cannot name a result inside the folder it is relative to
/// (empty, absolute, a ".." component, a control character; with
/// `single_name`, also a '/'), or "" when it can. For names taken from input
/// files: a sweep's `name:`, a problem's `output:`.
std::string outside_folder_problem(const std::string& path, bool single_name);

/// A gnuplot string expression that stands for exactly the file `path`, for
/// `plot EXPR ...` and `set output EXPR`: single-quoted pieces (gnuplot
/// substitutes nothing inside single quotes), control characters as octal
/// escapes, and "./" before a relative path so that no name can mean a pipe
/// ("<cmd", "|cmd"), standard input ("-"), a special file ("+", "") or a
/// home folder ("~"). Every path in a gnuplot script goes through this.
std::string gnuplot_string(const std::string& path);

/// Starts the program `argv[0]` (a path, or a name looked up on PATH) with
/// the arguments `argv`, never through a shell. Its standard input, output
/// and error are the descriptors given (-1: /dev/null). The child dies with
/// the thread that started it (PR_SET_PDEATHSIG, SIGTERM) and is stopped by
/// the cleanup signals until wait_process() or forget_process(). Throws
/// Error when the program cannot be found or started.
pid_t start_process(const std::vector<std::string>& argv, int in = -1, int out = -1, int err = -1);
/// Waits for a child of start_process and returns its waitpid status.
int wait_process(pid_t pid);
/// Forgets a child of start_process that the caller has reaped itself.
void forget_process(pid_t pid);

/// Renders a PNG with gnuplot. `script` is gnuplot commands without the
/// terminal and output lines, which this adds; paths in it go through
/// gnuplot_string(). Gnuplot reads the script from a private temporary file
/// on its standard input. Throws Error when gnuplot is missing or fails.
void render_plot(const std::string& png_path, const std::string& script, int width = 1000, int height = 700);

/// Renders an animated GIF with gnuplot: every `plot` in `script` is a
/// frame, shown for `frame_seconds`. Throws Error as render_plot does.
void render_animation(const std::string& gif_path, const std::string& script, double frame_seconds, int width = 600,
                      int height = 600);

}  // namespace biodyn
