// Results are written through temporary files: a reader never sees half a
// file, a failed run never replaces a complete one, signals remove the
// temporaries and stop the children, and no path can make gnuplot run a
// command.
#include <gtest/gtest.h>

#include <csignal>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <fcntl.h>
#include <sys/wait.h>
#include <unistd.h>

#include "biodyn/error.hpp"
#include "biodyn/io.hpp"

namespace fs = std::filesystem;

namespace {

std::string read(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

class IoTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("biodyn_io_test_" + std::to_string(::getpid()));
    fs::remove_all(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  fs::path dir_;
};

TEST_F(IoTest, CsvAppearsOnlyWhenClosed) {
  const fs::path path = dir_ / "sub" / "table.csv";
  {
    biodyn::CsvWriter csv(path.string(), {"t", "x"});
    csv.row({0.0, 1.5});
    EXPECT_FALSE(fs::exists(path)) << "visible before close";
    csv.row({0.1, 0.1});
    csv.close();
  }
  EXPECT_EQ(read(path), "t,x\n0,1.5\n0.10000000000000001,0.10000000000000001\n");
  EXPECT_FALSE(fs::exists(path.string() + ".tmp" + std::to_string(::getpid())));
}

// Names in `dir` that look like temporaries (NAME.tmpPID-N).
std::vector<std::string> temporaries(const fs::path& dir) {
  std::vector<std::string> found;
  if (!fs::exists(dir)) return found;
  for (const auto& e : fs::recursive_directory_iterator(dir))
    if (e.path().filename().string().find(".tmp") != std::string::npos) found.push_back(e.path().string());
  return found;
}

void write(const fs::path& p, const std::string& text) {
  fs::create_directories(p.parent_path());
  std::ofstream(p) << text;
}

TEST_F(IoTest, CsvLeftByAnErrorLeavesTheEarlierTable) {
  const fs::path path = dir_ / "table.csv";
  write(path, "t,x\n0,7\n");
  try {
    biodyn::CsvWriter csv(path.string(), {"t", "x"});
    csv.row({0.0, 1.0});
    csv.row({1.0});  // wrong width: throws; the half-written table is removed
  } catch (const biodyn::Error&) {
  }
  EXPECT_EQ(read(path), "t,x\n0,7\n");
  EXPECT_TRUE(temporaries(dir_).empty());
}

TEST_F(IoTest, OutputSetAppearsOnlyWhenCommitted) {
  const fs::path csv = dir_ / "run.csv", json = dir_ / "run.json", png = dir_ / "run.png";
  write(dir_ / "run.partial.csv", "left by an earlier failed run\n");
  {
    biodyn::OutputSet set;
    {
      biodyn::CsvWriter table(set.add(csv.string()), {"t"});
      table.row({1.0});
    }
    biodyn::write_file_atomic(set.add_summary(json.string()), "{}\n");
    set.add(png.string());  // never written: skipped
    EXPECT_FALSE(fs::exists(csv));
    EXPECT_FALSE(fs::exists(json));
    set.commit();
  }
  EXPECT_EQ(read(csv), "t\n1\n");
  EXPECT_EQ(read(json), "{}\n");
  EXPECT_FALSE(fs::exists(png));
  EXPECT_FALSE(fs::exists(dir_ / "run.partial.csv")) << "a stale partial file beside a complete result";
  EXPECT_TRUE(temporaries(dir_).empty());
}

TEST_F(IoTest, FailedSetKeepsTheEarlierResultAndWritesPartialFiles) {
  const fs::path csv = dir_ / "run.csv", json = dir_ / "run.json";
  write(csv, "complete\n");
  write(json, "{\"complete\": true}\n");
  {
    biodyn::OutputSet set;
    biodyn::write_file_atomic(set.add(csv.string()), "partial rows\n");
    biodyn::write_file_atomic(set.add_summary(json.string()), "{}\n");
    const auto written = set.commit_partial();
    EXPECT_EQ(written, (std::vector<std::string>{(dir_ / "run.partial.csv").string(),
                                                 (dir_ / "run.partial.json").string()}));
  }
  EXPECT_EQ(read(csv), "complete\n");
  EXPECT_EQ(read(json), "{\"complete\": true}\n");
  EXPECT_EQ(read(dir_ / "run.partial.csv"), "partial rows\n");
  EXPECT_EQ(biodyn::partial_path("a/b.c/run"), "a/b.c/run.partial");
}

TEST_F(IoTest, AbandonedSetRemovesItsTemporaries) {
  const fs::path csv = dir_ / "run.csv";
  write(csv, "complete\n");
  try {
    biodyn::OutputSet set;
    biodyn::write_file_atomic(set.add(csv.string()), "new\n");
    EXPECT_EQ(temporaries(dir_).size(), 1u);
    throw biodyn::Error("the run failed");
  } catch (const biodyn::Error&) {
  }
  EXPECT_EQ(read(csv), "complete\n");
  EXPECT_TRUE(temporaries(dir_).empty());
}

TEST(OutsideFolder, NamesThatLeaveTheirFolderAreRefused) {
  using biodyn::outside_folder_problem;
  EXPECT_EQ(outside_folder_problem("cyclist_seat", true), "");
  EXPECT_EQ(outside_folder_problem("results/run", false), "");
  EXPECT_EQ(outside_folder_problem("o'brien `x` $(y)", true), "");  // odd, but stays in its folder
  for (const char* bad : {"../../x", "..", "a/../../b", "/etc/x", "", "a\nb"}) {
    EXPECT_NE(outside_folder_problem(bad, false), "") << bad;
    EXPECT_NE(outside_folder_problem(bad, true), "") << bad;
  }
  EXPECT_NE(outside_folder_problem("a/b", true), "");
  EXPECT_NE(outside_folder_problem(".", true), "");
}

TEST(GnuplotString, QuotesEveryCharacter) {
  EXPECT_EQ(biodyn::gnuplot_string("/a/b.csv"), "'/a/b.csv'");
  EXPECT_EQ(biodyn::gnuplot_string("o'brien.csv"), "'./o''brien.csv'");
  EXPECT_EQ(biodyn::gnuplot_string("|x"), "'./|x'");
  EXPECT_EQ(biodyn::gnuplot_string("a\nb"), "'./a'.\"\\012\".'b'");
}

// gnuplot plots from and writes to files with hostile names, and runs
// nothing: no file appears but the plot.
TEST_F(IoTest, GnuplotRunsNothingFromAPath) {
  const fs::path work = dir_ / "work";
  fs::create_directories(work);
  const fs::path old = fs::current_path();
  fs::current_path(work);
  const std::vector<std::string> names = {"o'brien",  "a`touch PWNED`b", "$(touch PWNED)", "x\"y",
                                          "new\nline", "|touch PWNED",    "<touch PWNED",   "-",
                                          "~", "@x", "a\\b"};
  for (const std::string& name : names) {
    write(work / (name + ".csv"), "0,1\n1,2\n");
    EXPECT_NO_THROW(biodyn::render_plot(name + ".png", "set datafile separator ','\nplot " +
                                                          biodyn::gnuplot_string(name + ".csv") +
                                                          " using 1:2 with lines title 'x'\n",
                                        200, 150))
        << name;
    EXPECT_GT(fs::file_size(work / (name + ".png")), 100u) << name;
  }
  fs::current_path(old);
  for (const auto& e : fs::directory_iterator(work)) {
    const std::string f = e.path().filename().string();
    EXPECT_TRUE(f.size() > 4 && (f.substr(f.size() - 4) == ".csv" || f.substr(f.size() - 4) == ".png")) << f;
  }
  EXPECT_EQ(std::distance(fs::directory_iterator(work), fs::directory_iterator()), 2 * static_cast<long>(names.size()));
}

TEST_F(IoTest, GnuplotErrorIsOneLine) {
  try {
    biodyn::render_plot((dir_ / "bad.png").string(), "plot nosuch(x)\n");
    FAIL() << "no error";
  } catch (const biodyn::Error& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("undefined function: nosuch"), std::string::npos) << what;
    EXPECT_EQ(what.find('\n'), std::string::npos) << what;
  }
  EXPECT_FALSE(fs::exists(dir_ / "bad.png"));
  EXPECT_TRUE(temporaries(dir_).empty());
}

TEST_F(IoTest, ProcessesGetTheirArgumentsVerbatim) {
  fs::create_directories(dir_);
  const std::string out = (dir_ / "out").string();
  const int fd = ::open(out.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  ASSERT_GE(fd, 0);
  const pid_t pid = biodyn::start_process({"printf", "%s|", "a'b", "`touch PWNED`", "$(x) \"y\""}, -1, fd, -1);
  ::close(fd);
  const int status = biodyn::wait_process(pid);
  EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0);
  EXPECT_EQ(read(out), "a'b|`touch PWNED`|$(x) \"y\"|");
  EXPECT_THROW(biodyn::start_process({"no-such-program-biodyn"}), biodyn::Error);
}

bool process_gone(pid_t pid) {
  // Gone, or a zombie waiting for a reaper other than us.
  std::ifstream stat("/proc/" + std::to_string(pid) + "/stat");
  std::string text((std::istreambuf_iterator<char>(stat)), std::istreambuf_iterator<char>());
  if (text.empty()) return true;
  const size_t paren = text.rfind(')');
  return paren != std::string::npos && paren + 2 < text.size() && text[paren + 2] == 'Z';
}

// A process with a temporary file and a child, killed by `sig`: SIGTERM
// runs the cleanup (temporary removed, child stopped and reaped); SIGKILL
// cannot, but the child still dies with its parent (PR_SET_PDEATHSIG).
void kill_a_writer(const fs::path& dir, int sig, bool* temporary_left, bool* child_left) {
  int pipe_fd[2];
  ASSERT_EQ(::pipe(pipe_fd), 0);
  const pid_t writer = ::fork();
  ASSERT_GE(writer, 0);
  if (writer == 0) {
    ::close(pipe_fd[0]);
    biodyn::TemporaryFile tmp((dir / "result.csv").string());
    std::ofstream(tmp.path()) << "rows\n";
    const pid_t child = biodyn::start_process({"sleep", "30"});
    if (::write(pipe_fd[1], &child, sizeof child) != sizeof child) _exit(3);
    ::kill(::getpid(), sig);
    ::pause();
    _exit(4);
  }
  ::close(pipe_fd[1]);
  pid_t child = 0;
  ASSERT_EQ(::read(pipe_fd[0], &child, sizeof child), static_cast<ssize_t>(sizeof child));
  ::close(pipe_fd[0]);
  int status = 0;
  ASSERT_EQ(::waitpid(writer, &status, 0), writer);
  EXPECT_TRUE(WIFSIGNALED(status) && WTERMSIG(status) == sig) << status;
  for (int k = 0; k < 300 && !process_gone(child); ++k) ::usleep(10000);
  *child_left = !process_gone(child);
  *temporary_left = !temporaries(dir).empty();
  if (*child_left) ::kill(child, SIGKILL);
}

TEST_F(IoTest, SigtermRemovesTemporariesAndStopsChildren) {
  fs::create_directories(dir_);
  bool temporary_left = true, child_left = true;
  kill_a_writer(dir_, SIGTERM, &temporary_left, &child_left);
  EXPECT_FALSE(temporary_left);
  EXPECT_FALSE(child_left);
}

TEST_F(IoTest, SigkilledParentTakesItsChildAlong) {
  fs::create_directories(dir_);
  bool temporary_left = false, child_left = true;
  kill_a_writer(dir_, SIGKILL, &temporary_left, &child_left);
  EXPECT_FALSE(child_left);
  EXPECT_TRUE(temporary_left) << "SIGKILL cannot be handled; the test's premise is wrong";
}

TEST_F(IoTest, AtomicWriteReplacesWholeFile) {
  const fs::path path = dir_ / "a.json";
  biodyn::write_file_atomic(path.string(), "{\"a\": 1}\n");
  biodyn::write_file_atomic(path.string(), "{}\n");
  EXPECT_EQ(read(path), "{}\n");
}

TEST_F(IoTest, UnwritablePathIsAnError) {
  EXPECT_THROW(biodyn::write_file_atomic("/proc/biodyn/x.csv", "x"), biodyn::Error);
}

}  // namespace
