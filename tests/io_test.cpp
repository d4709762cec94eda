// Results are written through temporary files: a reader never sees half a
// file, and an interrupted table keeps the rows written so far.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>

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

TEST_F(IoTest, CsvInterruptedByErrorKeepsCompleteRows) {
  const fs::path path = dir_ / "partial.csv";
  try {
    biodyn::CsvWriter csv(path.string(), {"t", "x"});
    csv.row({0.0, 1.0});
    csv.row({1.0});  // wrong width: throws, the destructor commits what is complete
  } catch (const biodyn::Error&) {
  }
  EXPECT_EQ(read(path), "t,x\n0,1\n");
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
