// Models at run time (biodyn::load_model): a model file's kernels, generated
// and compiled by the loader, against the same model built in; an edited file
// loads its new kernels; the cache is reused, rebuilt when corrupt; errors.
// (Concurrent loads in two processes: tests/cli/check_load_model.sh.)
#include <gtest/gtest.h>
#include <stdlib.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>
#include <string>

#include "biodyn/dynamics.hpp"
#include "biodyn/error.hpp"
#include "biodyn/load_model.hpp"
#include "biodyn/registry.hpp"

namespace {

namespace fs = std::filesystem;
using biodyn::Data;
using biodyn::Model;

// A fresh folder holding the cache and the model files of one test.
class LoadModel : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("biodyn_load_model_test_" + std::to_string(getpid()) + "_" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_ / "cache");
    setenv("BIODYN_CACHE_DIR", (dir_ / "cache").c_str(), 1);
  }
  void TearDown() override { fs::remove_all(dir_); }

  std::string copy_model(const std::string& name, const std::string& as) const {
    const fs::path to = dir_ / as;
    fs::copy_file(fs::path(BIODYN_SOURCE_DIR) / "models" / (name + ".yaml"), to);
    return to.string();
  }
  int cached_libraries() const {
    int n = 0;
    for (const auto& e : fs::directory_iterator(dir_ / "cache")) n += e.path().extension() == ".so";
    return n;
  }
  fs::path dir_;
};

std::string read(const std::string& path) {
  std::ifstream in(path);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

void expect_near(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b, const char* what) {
  ASSERT_EQ(a.rows(), b.rows()) << what;
  ASSERT_EQ(a.cols(), b.cols()) << what;
  if (a.size() == 0) return;
  const double scale = std::max(1.0, b.cwiseAbs().maxCoeff());
  EXPECT_LE((a - b).cwiseAbs().maxCoeff(), 1e-12 * scale) << what;
}

// Every quantity of the full and reduced dynamics, energies and outputs, at
// random states, from the two models' kernels.
void expect_same_kernels(const Model& loaded, const Model& built_in) {
  ASSERT_EQ(loaded.num_coordinates(), built_in.num_coordinates());
  std::mt19937 rng(12);
  std::uniform_real_distribution<double> r(-1.5, 1.5);
  Data a(loaded), b(built_in);
  for (int trial = 0; trial < 5; ++trial) {
    for (int i = 0; i < loaded.num_coordinates(); ++i) {
      a.q[i] = b.q[i] = r(rng);
      a.qd[i] = b.qd[i] = r(rng);
      a.qdd[i] = b.qdd[i] = r(rng);
    }
    for (int i = 0; i < loaded.num_inputs(); ++i) a.u[i] = b.u[i] = r(rng);
    for (Data* d : {&a, &b}) {
      const Model& m = d == &a ? loaded : built_in;
      biodyn::compute_full_dynamics(m, *d);
      biodyn::evaluate_reduced_dynamics(m, *d);
      biodyn::compute_energy(m, *d);
      biodyn::compute_outputs(m, *d);
    }
    expect_near(a.mass_matrix, b.mass_matrix, "mass matrix");
    expect_near(a.forcing, b.forcing, "forcing");
    expect_near(a.input_matrix, b.input_matrix, "input matrix");
    expect_near(a.constraints, b.constraints, "constraints");
    expect_near(a.constraint_jacobian, b.constraint_jacobian, "constraint Jacobian");
    expect_near(a.constraint_bias, b.constraint_bias, "constraint bias");
    expect_near(a.velocity_map, b.velocity_map, "velocity map");
    expect_near(a.acceleration_bias, b.acceleration_bias, "acceleration bias");
    expect_near(a.reduced_mass_matrix, b.reduced_mass_matrix, "reduced mass matrix");
    expect_near(a.reduced_forcing, b.reduced_forcing, "reduced forcing");
    expect_near(a.reduced_input_matrix, b.reduced_input_matrix, "reduced input matrix");
    expect_near(a.energy, b.energy, "energy");
    expect_near(a.outputs, b.outputs, "outputs");
  }
}

TEST_F(LoadModel, MatchesTheBuiltInModelAndIsCached) {
  const std::string path = copy_model("four_bar", "my_four_bar.yaml");
  const Model loaded = biodyn::load_model(path);
  const Model built_in(biodyn::find_model("four_bar"));
  EXPECT_NE(&loaded.info(), &built_in.info());
  EXPECT_EQ(loaded.info().abi_version, biodyn::kKernelAbiVersion);
  EXPECT_STREQ(loaded.info().source_hash, built_in.info().source_hash);
  expect_same_kernels(loaded, built_in);
  EXPECT_EQ(cached_libraries(), 1);
  // The same file again, and a file name through find_model: no new library.
  EXPECT_EQ(&biodyn::load_model_info(path), &loaded.info());
  EXPECT_EQ(&biodyn::find_model(path), &loaded.info());
  EXPECT_EQ(cached_libraries(), 1);
}

TEST_F(LoadModel, AnEditedFileLoadsItsNewKernels) {
  const std::string path = copy_model("pendulum_chain_2", "chain.yaml");
  const Model before = biodyn::load_model(path);
  std::string text = read(path);
  const std::string from = "m1: {value: 1.0,", to = "m1: {value: 3.0,";
  ASSERT_NE(text.find(from), std::string::npos);
  text.replace(text.find(from), from.size(), to);
  std::ofstream(path) << text;
  const Model after = biodyn::load_model(path);
  EXPECT_NE(&before.info(), &after.info());
  EXPECT_DOUBLE_EQ(before.info().parameters[before.parameter_index("m1")].default_value, 1.0);
  EXPECT_DOUBLE_EQ(after.info().parameters[after.parameter_index("m1")].default_value, 3.0);
  // The new kernels with m1 = 3 are the old kernels with the parameter set to 3.
  expect_same_kernels(after, before.with_parameter("m1", 3.0));
  const Model built_in = Model(biodyn::find_model("pendulum_chain_2")).with_parameter("m1", 3.0);
  expect_same_kernels(after, built_in);
  EXPECT_EQ(cached_libraries(), 2);
}

TEST_F(LoadModel, ACorruptCacheEntryIsRebuilt) {
  const std::string path = copy_model("pendulum_chain_1", "pendulum.yaml");
  biodyn::load_model(path);  // fills the cache; this process keeps it loaded
  ASSERT_EQ(cached_libraries(), 1);
  fs::path so;
  for (const auto& e : fs::directory_iterator(dir_ / "cache"))
    if (e.path().extension() == ".so") so = e.path();
  // A new file renamed over it: this process's mapping of the old one stays valid.
  std::ofstream(so.string() + ".tmp", std::ios::binary) << "not a shared library";
  fs::rename(so.string() + ".tmp", so);
  // A second process would meet the corrupt entry: one is started here.
  const std::string program = fs::read_symlink("/proc/self/exe").string();
  const std::string filter = "--gtest_filter=LoadModel.LoadsInAChildProcess";
  setenv("BIODYN_TEST_MODEL", path.c_str(), 1);
  ASSERT_EQ(system((program + " " + filter + " > " + (dir_ / "child.log").string() + " 2>&1").c_str()), 0)
      << read((dir_ / "child.log").string());
  unsetenv("BIODYN_TEST_MODEL");
  EXPECT_NE(read(so.string()), "not a shared library");
}

// Run by ACorruptCacheEntryIsRebuilt in a child process (passes alone).
TEST_F(LoadModel, LoadsInAChildProcess) {
  const char* path = std::getenv("BIODYN_TEST_MODEL");
  if (!path) GTEST_SKIP() << "run by ACorruptCacheEntryIsRebuilt";
  setenv("BIODYN_CACHE_DIR", (fs::path(path).parent_path() / "cache").c_str(), 1);
  const Model m = biodyn::load_model(path);
  expect_same_kernels(m, Model(biodyn::find_model("pendulum_chain_1")));
}

TEST_F(LoadModel, ErrorsAreOneLine) {
  auto message = [](const std::string& path) {
    try {
      biodyn::load_model(path);
    } catch (const biodyn::Error& e) {
      return std::string(e.what());
    }
    return std::string("(no error)");
  };
  EXPECT_EQ(message((dir_ / "none.yaml").string()), "model file '" + (dir_ / "none.yaml").string() + "' not found");
  EXPECT_EQ(message(dir_.string()), "'" + dir_.string() + "' is a folder, not a model file");
  std::ofstream(dir_ / "bad.yaml") << "name: bad\nplanar: true\nbogus: 1\n";
  const std::string bad = message((dir_ / "bad.yaml").string());
  EXPECT_EQ(bad.rfind((dir_ / "bad.yaml").string() + ":", 0), 0u) << bad;
  EXPECT_NE(bad.find(": error: "), std::string::npos) << bad;
  EXPECT_EQ(bad.find('\n'), std::string::npos) << bad;
  const std::string path = copy_model("pendulum_chain_1", "p.yaml");
  setenv("BIODYN_CXX", (dir_ / "no-such-compiler").c_str(), 1);
  const std::string compiler = message(path);
  unsetenv("BIODYN_CXX");
  EXPECT_EQ(compiler.rfind("cannot run the C++ compiler '" + (dir_ / "no-such-compiler").string() + "'", 0), 0u)
      << compiler;
}

TEST(KernelAbi, AMismatchNamesTheModelAndBothVersions) {
  biodyn::ModelInfo info = biodyn::find_model("four_bar");
  info.abi_version = biodyn::kKernelAbiVersion + 7;
  try {
    biodyn::check_kernel_abi(info);
    FAIL() << "no error";
  } catch (const biodyn::Error& e) {
    EXPECT_EQ(std::string(e.what()), "four_bar: the kernels were generated for kernel ABI version " +
                                         std::to_string(biodyn::kKernelAbiVersion + 7) +
                                         " but this runtime has version " +
                                         std::to_string(biodyn::kKernelAbiVersion) +
                                         " (regenerate them with this biodyn-gen)");
  }
  EXPECT_NO_THROW(biodyn::check_kernel_abi(biodyn::find_model("four_bar")));
}

}  // namespace
