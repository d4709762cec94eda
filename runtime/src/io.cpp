#include "biodyn/io.hpp"

#include <fcntl.h>
#include <signal.h>
#include <sys/prctl.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <exception>
#include <filesystem>
#include <mutex>

#include "biodyn/error.hpp"
#include "biodyn/finite.hpp"

namespace biodyn {
namespace fs = std::filesystem;

// ---------------------------------------------------------------------------
// What the cleanup signals undo: temporaries to remove, children to stop.
// Fixed tables of atomics, so that the signal handler reads them without
// locks or allocation.
namespace {

constexpr int kCleanupSignals[] = {SIGINT, SIGTERM, SIGHUP, SIGPIPE};
constexpr size_t kMaxTemporaries = 4096, kMaxChildren = 4096;
std::atomic<char*> g_temporaries[kMaxTemporaries];
std::atomic<pid_t> g_children[kMaxChildren];

sigset_t cleanup_set() {
  sigset_t set;
  sigemptyset(&set);
  for (int sig : kCleanupSignals) sigaddset(&set, sig);
  return set;
}

// Stops the children (SIGTERM, so that they clean up in turn; SIGKILL after
// 5 s), removes the temporaries, then dies of the signal.
void on_cleanup_signal(int sig) {
  for (auto& c : g_children)
    if (const pid_t p = c.load(); p > 0) kill(p, SIGTERM);
  timespec start{}, now{};
  clock_gettime(CLOCK_MONOTONIC, &start);
  for (auto& c : g_children) {
    const pid_t p = c.load();
    if (p <= 0) continue;
    for (;;) {
      const pid_t r = waitpid(p, nullptr, WNOHANG);
      if (r == p || (r < 0 && errno != EINTR)) break;
      clock_gettime(CLOCK_MONOTONIC, &now);
      if (now.tv_sec - start.tv_sec >= 5) {
        kill(p, SIGKILL);
        while (waitpid(p, nullptr, 0) < 0 && errno == EINTR) {
        }
        break;
      }
      const timespec pause{0, 10'000'000};
      nanosleep(&pause, nullptr);
    }
  }
  for (auto& t : g_temporaries)
    if (const char* p = t.load()) unlink(p);
  struct sigaction dfl {};
  dfl.sa_handler = SIG_DFL;
  sigemptyset(&dfl.sa_mask);
  sigaction(sig, &dfl, nullptr);
  sigset_t self;
  sigemptyset(&self);
  sigaddset(&self, sig);
  sigprocmask(SIG_UNBLOCK, &self, nullptr);
  raise(sig);
  _exit(128 + sig);
}

// Installs the handler on the first registration; a signal the process
// ignores (nohup) stays ignored.
void install_cleanup_handlers() {
  static std::once_flag once;
  std::call_once(once, [] {
    for (int sig : kCleanupSignals) {
      struct sigaction old {};
      sigaction(sig, nullptr, &old);
      if (old.sa_handler == SIG_IGN) continue;
      struct sigaction sa {};
      sa.sa_handler = on_cleanup_signal;
      sa.sa_mask = cleanup_set();  // one cleanup at a time
      sigaction(sig, &sa, nullptr);
    }
  });
}

// Holds the cleanup signals off in a scope (renaming a set, forking).
class SignalsHeld {
 public:
  SignalsHeld() {
    const sigset_t set = cleanup_set();
    pthread_sigmask(SIG_BLOCK, &set, &old_);
  }
  ~SignalsHeld() { pthread_sigmask(SIG_SETMASK, &old_, nullptr); }
  const sigset_t& old() const { return old_; }

 private:
  sigset_t old_;
};

void register_temporary(const std::string& path) {
  install_cleanup_handlers();
  char* copy = strdup(path.c_str());
  if (!copy) throw Error(path + ": out of memory");
  for (auto& t : g_temporaries) {
    char* expected = nullptr;
    if (t.compare_exchange_strong(expected, copy)) return;
  }
  std::free(copy);
  throw Error(path + ": more than " + std::to_string(kMaxTemporaries) + " temporary files at once");
}

void forget_temporary(const std::string& path) {
  for (auto& t : g_temporaries) {
    char* p = t.load();
    if (p && path == p && t.compare_exchange_strong(p, nullptr)) {
      std::free(p);
      return;
    }
  }
}

void register_child(pid_t pid) {
  for (auto& c : g_children) {
    pid_t expected = 0;
    if (c.compare_exchange_strong(expected, pid)) return;
  }
  kill(pid, SIGKILL);
  waitpid(pid, nullptr, 0);
  throw Error("more than " + std::to_string(kMaxChildren) + " child processes at once");
}

std::atomic<unsigned long> g_temporary_count{0};

void make_parent(const std::string& path) {
  const fs::path parent = fs::path(path).parent_path();
  std::error_code ec;
  if (!parent.empty()) fs::create_directories(parent, ec);
}

}  // namespace

// ---------------------------------------------------------------------------
TemporaryFile::TemporaryFile(const std::string& path)
    : path_(path + ".tmp" + std::to_string(::getpid()) + "-" + std::to_string(++g_temporary_count)) {
  register_temporary(path_);
  registered_ = true;
}

TemporaryFile::~TemporaryFile() { discard(); }

void TemporaryFile::commit_to(const std::string& destination) {
  if (::rename(path_.c_str(), destination.c_str()) != 0)
    throw Error(destination + ": cannot rename the temporary file: " + std::strerror(errno));
  if (registered_) forget_temporary(path_);
  registered_ = false;
}

void TemporaryFile::discard() {
  if (!registered_) return;
  ::unlink(path_.c_str());
  forget_temporary(path_);
  registered_ = false;
}

void write_file_atomic(const std::string& path, const std::string& text) {
  make_parent(path);
  TemporaryFile tmp(path);
  {
    std::ofstream out(tmp.path(), std::ios::binary);
    if (!out) throw Error(path + ": cannot write the file (is the folder writable?)");
    out << text;
    if (!out.flush()) throw Error(path + ": write failed");
  }
  tmp.commit_to(path);
}

CsvWriter::CsvWriter(std::string path, const std::vector<std::string>& columns)
    : path_(std::move(path)), tmp_(path_), columns_(columns.size()), uncaught_(std::uncaught_exceptions()) {
  make_parent(path_);
  out_.open(tmp_.path(), std::ios::binary);
  if (!out_) throw Error(path_ + ": cannot write the file (is the folder writable?)");
  open_ = true;
  for (size_t i = 0; i < columns.size(); ++i) out_ << (i ? "," : "") << columns[i];
  out_ << "\n";
}

CsvWriter::~CsvWriter() {
  if (std::uncaught_exceptions() > uncaught_) return;  // left by an error: tmp_ removes the rows
  try {
    close();
  } catch (...) {  // a destructor must not throw; close() reports errors when called directly
  }
}

void CsvWriter::row(const std::vector<double>& values) { write(values, false); }

void CsvWriter::row_with_gaps(const std::vector<double>& values) { write(values, true); }

void CsvWriter::write(const std::vector<double>& values, bool gaps) {
  if (values.size() != columns_) throw Error(path_ + ": internal error: row has the wrong number of columns");
  for (size_t i = 0; i < values.size(); ++i)
    if (!std::isfinite(values[i]) && !(gaps && std::isnan(values[i])))
      throw Error(path_ + ": refusing to write a non-finite value (" + non_finite_text(values[i]) + ") in column " +
                  std::to_string(i + 1) + " of a row");
  char buf[32];
  for (size_t i = 0; i < values.size(); ++i) {
    if (i) out_ << ",";
    if (std::isnan(values[i])) continue;  // a gap: an empty cell
    std::snprintf(buf, sizeof buf, "%.17g", values[i]);
    out_ << buf;
  }
  out_ << "\n";
}

void CsvWriter::close() {
  if (!open_) return;
  open_ = false;
  out_.close();
  if (!out_) throw Error(path_ + ": write failed");
  tmp_.commit_to(path_);
}

// ---------------------------------------------------------------------------
std::string partial_path(const std::string& path) {
  const fs::path p(path);
  const std::string extension = p.extension().string();
  return (p.parent_path() / (p.stem().string() + ".partial" + extension)).string();
}

OutputSet::~OutputSet() = default;  // the temporaries remove themselves

std::string OutputSet::add(const std::string& path) {
  for (const Entry& e : entries_)
    if (e.path == path) return e.tmp->path();
  make_parent(path);
  entries_.push_back({path, std::make_unique<TemporaryFile>(path)});
  return entries_.back().tmp->path();
}

std::string OutputSet::add_summary(const std::string& path) {
  const std::string tmp = add(path);
  for (size_t i = 0; i < entries_.size(); ++i)
    if (entries_[i].path == path) summary_ = static_cast<int>(i);
  return tmp;
}

std::vector<std::string> OutputSet::rename_all(bool partial) {
  const SignalsHeld held;  // a SIGTERM now takes effect once the set is renamed
  std::vector<std::string> written;
  std::vector<size_t> order;
  for (size_t i = 0; i < entries_.size(); ++i)
    if (static_cast<int>(i) != summary_) order.push_back(i);
  if (summary_ >= 0) order.push_back(static_cast<size_t>(summary_));
  for (size_t i : order) {
    Entry& e = entries_[i];
    const std::string destination = partial ? partial_path(e.path) : e.path;
    std::error_code ec;
    if (!fs::exists(e.tmp->path(), ec)) {
      e.tmp->discard();
      continue;
    }
    e.tmp->commit_to(destination);
    if (!partial) fs::remove(partial_path(e.path), ec);
    written.push_back(destination);
  }
  entries_.clear();
  summary_ = -1;
  return written;
}

void OutputSet::commit() { rename_all(false); }

std::vector<std::string> OutputSet::commit_partial() { return rename_all(true); }

// ---------------------------------------------------------------------------
std::string outside_folder_problem(const std::string& path, bool single_name) {
  if (path.empty()) return "is empty";
  for (unsigned char c : path)
    if (c < 0x20 || c == 0x7f) return "contains a control character";
  if (path.front() == '/') return "is an absolute path";
  size_t start = 0;
  while (start <= path.size()) {
    const size_t slash = path.find('/', start);
    const std::string part = path.substr(start, slash == std::string::npos ? std::string::npos : slash - start);
    if (part == "..") return "has a '..' component";
    if (single_name && part == ".") return "is '.' (expected a plain name)";
    if (slash == std::string::npos) break;
    start = slash + 1;
  }
  if (single_name && path.find('/') != std::string::npos) return "contains '/' (expected a plain name)";
  return "";
}

std::string gnuplot_string(const std::string& path) {
  if (path.empty()) throw Error("internal error: an empty path in a gnuplot script");
  if (path.find('\0') != std::string::npos) throw Error("a path contains a NUL character");
  const std::string name = path.front() == '/' ? path : "./" + path;
  std::string out;
  bool quoted = false;  // inside a '...' piece
  for (unsigned char c : name) {
    if (c < 0x20 || c == 0x7f) {
      if (quoted) out += "'";
      char escape[8];
      std::snprintf(escape, sizeof escape, "\"\\%03o\"", c);
      if (!out.empty()) out += ".";
      out += escape;
      quoted = false;
      continue;
    }
    if (!quoted) out += out.empty() ? "'" : ".'";
    quoted = true;
    out += c == '\'' ? std::string("''") : std::string(1, static_cast<char>(c));
  }
  if (quoted) out += "'";
  return out;
}

// ---------------------------------------------------------------------------
namespace {

// argv[0] as an executable path: as given when it has a '/', else the first
// match on PATH; "" when there is none.
std::string find_program(const std::string& name) {
  if (name.find('/') != std::string::npos) return ::access(name.c_str(), X_OK) == 0 ? name : "";
  const char* env = std::getenv("PATH");
  const std::string path = env && *env ? env : "/usr/local/bin:/usr/bin:/bin";
  size_t start = 0;
  while (start <= path.size()) {
    const size_t colon = path.find(':', start);
    std::string candidate = path.substr(start, colon == std::string::npos ? std::string::npos : colon - start);
    if (candidate.empty()) candidate.push_back('.');  // (not = ".": GCC 12 warns falsely, -Wrestrict)
    candidate.append("/").append(name);
    struct stat st {};
    if (::stat(candidate.c_str(), &st) == 0 && S_ISREG(st.st_mode) && ::access(candidate.c_str(), X_OK) == 0)
      return candidate;
    if (colon == std::string::npos) break;
    start = colon + 1;
  }
  return "";
}

}  // namespace

pid_t start_process(const std::vector<std::string>& argv, int in, int out, int err) {
  if (argv.empty()) throw Error("internal error: start_process without a program");
  const std::string program = find_program(argv[0]);
  if (program.empty()) throw Error("cannot find the program '" + argv[0] + "'");
  install_cleanup_handlers();
  std::vector<char*> args;
  for (const auto& a : argv) args.push_back(const_cast<char*>(a.c_str()));
  args.push_back(nullptr);
  const int null_fd = ::open("/dev/null", O_RDWR | O_CLOEXEC);
  const int fds[3] = {in >= 0 ? in : null_fd, out >= 0 ? out : null_fd, err >= 0 ? err : null_fd};
  const pid_t parent = ::getpid();
  pid_t pid;
  {
    // Held off across fork: the child must not run this process's cleanup
    // (it would remove the parent's temporaries) before it resets the
    // handlers, and the parent registers the child before a signal can act.
    const SignalsHeld held;
    pid = ::fork();
    if (pid == 0) {
      struct sigaction dfl {};
      dfl.sa_handler = SIG_DFL;
      for (int sig : kCleanupSignals) sigaction(sig, &dfl, nullptr);
      prctl(PR_SET_PDEATHSIG, SIGTERM);
      if (::getppid() != parent) _exit(127);  // the parent died before prctl
      for (int k = 0; k < 3; ++k) {
        if (fds[k] < 0 || ::dup2(fds[k], k) < 0) _exit(126);
        if (fds[k] == k) ::fcntl(k, F_SETFD, 0);  // dup2 to itself keeps close-on-exec
      }
      pthread_sigmask(SIG_SETMASK, &held.old(), nullptr);
      ::execv(program.c_str(), args.data());
      _exit(127);
    }
    const int fork_errno = errno;
    if (null_fd >= 0) ::close(null_fd);
    if (pid < 0) throw Error("cannot start " + argv[0] + ": " + std::strerror(fork_errno));
    register_child(pid);
  }
  return pid;
}

void forget_process(pid_t pid) {
  for (auto& c : g_children) {
    pid_t expected = pid;
    if (c.compare_exchange_strong(expected, 0)) return;
  }
}

int wait_process(pid_t pid) {
  int status = 0;
  while (::waitpid(pid, &status, 0) < 0) {
    if (errno != EINTR) {
      forget_process(pid);
      throw Error(std::string("waiting for a child process: ") + std::strerror(errno));
    }
  }
  forget_process(pid);
  return status;
}

// ---------------------------------------------------------------------------
namespace {

// An unlinked temporary file (nothing to remove, even after SIGKILL).
int anonymous_file() {
  const char* env = std::getenv("TMPDIR");
  std::string name = std::string(env && *env ? env : "/tmp") + "/biodyn-XXXXXX";
  const int fd = ::mkostemp(name.data(), O_CLOEXEC);
  if (fd < 0) throw Error(name + ": cannot create a temporary file: " + std::strerror(errno));
  ::unlink(name.c_str());
  return fd;
}

void write_all(int fd, const std::string& text) {
  size_t done = 0;
  while (done < text.size()) {
    const ssize_t n = ::write(fd, text.data() + done, text.size() - done);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) throw Error(std::string("cannot write a temporary file: ") + std::strerror(errno));
    done += static_cast<size_t>(n);
  }
}

std::string read_all(int fd) {
  std::string text;
  ::lseek(fd, 0, SEEK_SET);
  char buf[4096];
  for (;;) {
    const ssize_t n = ::read(fd, buf, sizeof buf);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) break;
    text.append(buf, static_cast<size_t>(n));
  }
  return text;
}

// gnuplot's messages as one line.
std::string one_line(const std::string& text) {
  std::string out;
  size_t start = 0;
  while (start < text.size()) {
    size_t end = text.find('\n', start);
    if (end == std::string::npos) end = text.size();
    std::string line = text.substr(start, end - start);
    const size_t first = line.find_first_not_of(" \t\r^");
    if (const size_t at = line.find("\"/dev/stdin\" "); at != std::string::npos) line.replace(at, 13, "script ");
    if (first != std::string::npos) out += (out.empty() ? "" : "; ") + line.substr(line.find_first_not_of(" \t\r^"));
    start = end + 1;
  }
  return out;
}

class Descriptor {
 public:
  explicit Descriptor(int fd) : fd_(fd) {}
  ~Descriptor() { ::close(fd_); }
  Descriptor(const Descriptor&) = delete;
  Descriptor& operator=(const Descriptor&) = delete;
  int get() const { return fd_; }

 private:
  int fd_;
};

// Runs gnuplot on `script` with the terminal line `terminal`, writing a
// temporary image beside `image_path` that is renamed when gnuplot succeeds.
// gnuplot reads the script as the file /dev/stdin, so it stops at the first
// error (as it does for a script file, unlike commands piped to it).
void run_gnuplot(const std::string& image_path, const std::string& terminal, const std::string& script) {
  if (find_program("gnuplot").empty())
    throw Error("gnuplot is not installed (apt-get install gnuplot-nox); needed for " + image_path);
  make_parent(image_path);
  TemporaryFile image(image_path);
  const Descriptor script_file(anonymous_file()), messages(anonymous_file());
  write_all(script_file.get(), terminal + "\nset output " + gnuplot_string(image.path()) + "\n" + script +
                                   "\nset output\n");
  ::lseek(script_file.get(), 0, SEEK_SET);
  const pid_t pid = start_process({"gnuplot", "/dev/stdin"}, script_file.get(), messages.get(), messages.get());
  const int status = wait_process(pid);
  if (!WIFEXITED(status) || WEXITSTATUS(status) != 0) {
    const std::string text = one_line(read_all(messages.get()));
    throw Error("gnuplot failed on " + image_path + ": " +
                (text.empty() ? WIFSIGNALED(status) ? std::string("killed by signal ") + strsignal(WTERMSIG(status))
                                                    : "exit status " + std::to_string(WEXITSTATUS(status))
                              : text));
  }
  image.commit_to(image_path);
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
