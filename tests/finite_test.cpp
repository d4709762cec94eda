// Finite in, finite out (issue 10, item 3): parameter overrides are checked
// exactly as the generator checks the defaults (the parameter-check kernel
// now carries the positive masses and inertias), a non-finite result of the
// dynamics, the energies, the outputs or the simulator's right-hand side
// stops with an Error naming the quantity, the state and (in the simulator)
// the time, and the writers refuse a non-finite value.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>

#include "biodyn/dynamics.hpp"
#include "biodyn/error.hpp"
#include "biodyn/finite.hpp"
#include "biodyn/io.hpp"
#include "biodyn/registry.hpp"
#include "biodyn/simulate.hpp"

namespace {

using biodyn::Data;
using biodyn::Model;

// The message of the Error that `f` throws ("" when it throws none).
template <typename F>
std::string error_of(F f) {
  try {
    f();
  } catch (const biodyn::Error& e) {
    return e.what();
  }
  return "";
}

bool contains(const std::string& text, const std::string& part) { return text.find(part) != std::string::npos; }

TEST(ParameterChecks, MassesInertiasAndLengthsOfOverrides) {
  const Model model(biodyn::find_model("rowing_legs"));
  for (double bad : {0.0, -1.0, -1e-300}) {
    const std::string e = error_of([&] { model.with_parameter("m1", bad); });
    EXPECT_TRUE(contains(e, "segment 'shank' mass (m1) must be positive")) << bad << ": " << e;
    EXPECT_TRUE(contains(e, "m1 = ")) << e;  // the parameter and its value
  }
  EXPECT_TRUE(contains(error_of([&] { model.with_parameter("m3", 0); }), "segment 'torso' mass (m3)"));
  EXPECT_TRUE(contains(error_of([&] { model.with_parameter("I1", 0); }), "segment 'shank' inertia (I1) must be positive"));
  EXPECT_TRUE(contains(error_of([&] { model.with_parameter("L1", 0); }), "the shank length L1 must be positive"));
  EXPECT_TRUE(contains(error_of([&] { model.with_parameter("L2", -0.4); }), "the thigh length L2 must be positive"));
  // Values that pass, and the check of several at once.
  EXPECT_EQ(error_of([&] { model.with_parameters({{"m1", 7}, {"I1", 0.2}, {"L1", 0.45}}); }), "");
  EXPECT_NE(error_of([&] { model.with_parameters({{"m1", 7}, {"I2", -1}}); }), "");
}

// Every model's defaults pass its checks, and each segment mass that is a
// parameter (m1, m2, ...) set to zero fails one: the same rule the generator
// applies to the defaults (the cyclists' masses enter their inertias too).
TEST(ParameterChecks, EveryModelRefusesAZeroMassParameter) {
  int refused = 0;
  for (const biodyn::ModelInfo* info : biodyn::registered_models()) {
    const Model model(*info);
    EXPECT_EQ(error_of([&] { model.check_parameters(); }), "") << info->name;
    for (int i = 0; i < info->num_parameters; ++i) {
      const std::string unit = info->parameters[i].unit;
      if (unit != "kg") continue;
      const std::string e = error_of([&] { model.with_parameter(info->parameters[i].name, 0.0); });
      EXPECT_TRUE(contains(e, "must be positive")) << info->name << " " << info->parameters[i].name << ": " << e;
      ++refused;
    }
  }
  EXPECT_GT(refused, 10);
}

TEST(NonFinite, ForwardDynamicsNamesTheQuantityAndState) {
  const Model model(biodyn::find_model("bicycle_1dof"));
  Data data(model);
  const double q0 = 1.0;
  biodyn::assemble(model, data, &q0);
  data.qd[model.coordinate_index("theta4")] = 1e308;
  biodyn::solve_velocities(model, data);
  const std::string e = error_of([&] { biodyn::forward_dynamics(model, data); });
  EXPECT_TRUE(contains(e, "is not finite")) << e;
  EXPECT_TRUE(contains(e, "theta4' = 1e+308")) << e;  // the state
  EXPECT_TRUE(contains(e, "theta4 = 1 rad")) << e;

  Data ok(model);
  biodyn::assemble(model, ok, &q0);
  ok.u[model.input_index("u_hl")] = INFINITY;
  EXPECT_TRUE(contains(error_of([&] { biodyn::forward_dynamics(model, ok); }), "the input u_hl is not finite (+infinite)"));

  const Model heavy = model.with_parameter("g", 1e308);
  Data h(heavy);
  biodyn::assemble(heavy, h, &q0);
  EXPECT_NE(error_of([&] {
              biodyn::forward_dynamics(heavy, h);
              biodyn::compute_energy(heavy, h);
            }),
            "");
}

TEST(NonFinite, SimulatorStopsWithTheTime) {
  const Model model(biodyn::find_model("bicycle_1dof"));
  Eigen::VectorXd u = Eigen::VectorXd::Zero(model.num_inputs());
  u[model.input_index("u_hl")] = 1e308;
  const biodyn::ConstantInputs inputs(u);
  biodyn::Simulator sim(model, inputs);
  const double q0 = 1.0, qd0 = 0.0;
  int rows = 0;
  const std::string e = error_of([&] {
    sim.reset(0.0, &q0, &qd0);
    sim.run(1.0, 0.01, [&](double, Data& d) {
      ++rows;
      for (int i = 0; i < d.qdd.size(); ++i) ASSERT_TRUE(std::isfinite(d.qdd[i]));
    });
  });
  EXPECT_TRUE(contains(e, "not finite")) << e;
  EXPECT_TRUE(contains(e, "at t = ")) << e;
}

TEST(NonFinite, CsvWriterRefusesAndKeepsTheRowsBefore) {
  const std::string path =
      (std::filesystem::temp_directory_path() / ("biodyn_finite_" + std::to_string(::getpid()) + ".csv")).string();
  {
    biodyn::CsvWriter csv(path, {"a", "b"});
    csv.row({1, 2});
    EXPECT_TRUE(contains(error_of([&] { csv.row({3, NAN}); }), "column 2"));
    EXPECT_THROW(csv.row({-INFINITY, 0}), biodyn::Error);
    csv.close();
  }
  std::ifstream in(path);
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  EXPECT_EQ(text, "a,b\n1,2\n");
  std::filesystem::remove(path);
}

TEST(NonFinite, JsonGuardNamesTheKey) {
  nlohmann::ordered_json j = {{"a", 1.5}, {"b", {{"c", {1.0, 2.0}}}}};
  EXPECT_EQ(error_of([&] { biodyn::check_finite_json(j, "out.json"); }), "");
  j["b"]["c"][1] = NAN;
  EXPECT_TRUE(contains(error_of([&] { biodyn::check_finite_json(j, "out.json"); }), "'b.c[1]'"));
  j["b"]["c"][1] = 2.0;
  j["d"] = -INFINITY;
  EXPECT_TRUE(contains(error_of([&] { biodyn::check_finite_json(j, "out.json"); }), "(-infinite) as 'd'"));
}

}  // namespace
