// biodyn check (biodyn/check.hpp) fails where a kernel is wrong: each case
// runs check_model on the four-bar linkage with one kernel replaced by a
// perturbed one (a ModelInfo copy, the rest untouched) and expects exactly
// the check that compares that kernel with an independent computation to
// fail. The untampered model passes every check.
#include <gtest/gtest.h>

#include <string>

#include "biodyn/check.hpp"
#include "biodyn/error.hpp"
#include "biodyn/registry.hpp"

namespace {

using biodyn::CheckOptions;
using biodyn::CheckReport;
using biodyn::Kernel;
using biodyn::KernelArgs;
using biodyn::Model;
using biodyn::ModelInfo;

const ModelInfo& four_bar() { return biodyn::find_model("four_bar"); }

const biodyn::CheckFigure& figure(const CheckReport& report, const std::string& name) {
  for (const auto& f : report.checks)
    if (f.name == name) return f;
  throw std::runtime_error("no check " + name);
}

// The original kernel of the case being run (a Kernel is a plain function pointer).
Kernel original = nullptr;

CheckReport check(const ModelInfo& info) {
  CheckOptions options;
  options.samples = 8;
  options.second_derivation = &four_bar();  // the untampered kernels stand for the second derivation
  return biodyn::check_model(Model(info), options);
}

TEST(Check, UntamperedModelPassesEveryCheck) {
  const CheckReport report = check(four_bar());
  EXPECT_TRUE(report.passed()) << report.failed();
  ASSERT_EQ(report.checks.size(), 6u);
  for (const auto& f : report.checks) {
    EXPECT_EQ(f.status, "ok") << f.name;
    EXPECT_EQ(f.samples, f.name.find("motion") != std::string::npos ? 3 : 8) << f.name;
  }
  EXPECT_EQ(report.states_valid, 8);
  EXPECT_EQ(report.failed(), "");
}

TEST(Check, SameSeedSameFiguresOtherSeedOthers) {
  const CheckReport a = check(four_bar()), b = check(four_bar());
  CheckOptions other;
  other.seed = 5;
  other.samples = 8;
  other.second_derivation = &four_bar();
  const CheckReport c = biodyn::check_model(Model(four_bar()), other);
  for (size_t k = 0; k < a.checks.size(); ++k) EXPECT_EQ(a.checks[k].value, b.checks[k].value) << a.checks[k].name;
  EXPECT_NE(figure(a, "velocity_map").value, figure(c, "velocity_map").value);
}

// A mass matrix 1e-6 off in one entry: the second derivation and the
// augmented system (which uses the full M) see it; the reduced kernels, the
// energy and the loops are untouched.
TEST(Check, PerturbedMassMatrixFailsTheDerivationsCheck) {
  ModelInfo info = four_bar();
  original = info.mass_matrix;
  info.mass_matrix = [](const KernelArgs& a, double* out) {
    original(a, out);
    out[0] += 1e-6;
  };
  const CheckReport report = check(info);
  EXPECT_EQ(report.failed(), "derivations, augmented_system");
  EXPECT_GT(figure(report, "derivations").value, 1e-7);
}

// The reduced forcing F_r (in the fused reduced_dynamics kernel, layout
// [A, qd_dep, b, M_r, F_r, ...]: F_r at nd ni + 2 nd + ni ni) off by 1e-4 N m:
// the reduced accelerations leave the augmented system's, and the energy
// rate leaves the power.
TEST(Check, PerturbedReducedForcingFailsTheAugmentedSystemCheck) {
  ModelInfo info = four_bar();
  ASSERT_EQ(info.num_independent, 1);
  ASSERT_EQ(info.num_dependent, 2);
  original = info.reduced_dynamics;
  info.reduced_dynamics = [](const KernelArgs& a, double* out) {
    original(a, out);
    out[2 + 2 + 2 + 1] += 1e-4;
  };
  const CheckReport report = check(info);
  EXPECT_FALSE(figure(report, "augmented_system").passed);
  EXPECT_FALSE(figure(report, "energy_rate").passed);
  EXPECT_TRUE(figure(report, "velocity_map").passed);
}

// A velocity map 1e-5 off: only the finite differences of the position solve see it.
TEST(Check, PerturbedVelocityMapFailsTheVelocityMapCheck) {
  ModelInfo info = four_bar();
  original = info.velocity_map;
  info.velocity_map = [](const KernelArgs& a, double* out) {
    original(a, out);
    out[1] *= 1 + 1e-5;
  };
  const CheckReport report = check(info);
  EXPECT_EQ(report.failed(), "velocity_map");
  EXPECT_GT(figure(report, "velocity_map").value, 1e-7);
}

// An energy that drifts with the crank angle (0.01 J/rad): dE/dt no longer
// equals the power of the inputs and the damper.
TEST(Check, PerturbedEnergyFailsTheEnergyRateCheck) {
  ModelInfo info = four_bar();
  original = info.energy;
  info.energy = [](const KernelArgs& a, double* out) {
    original(a, out);
    out[2 * 3 + 2] += 0.01 * a.q[0];
  };
  const CheckReport report = check(info);
  EXPECT_EQ(report.failed(), "energy_rate");
}

// A branch condition that fails everywhere: no random state is valid, and
// every check fails saying why.
TEST(Check, BranchThatNeverHoldsLeavesNoValidState) {
  ModelInfo info = four_bar();
  original = info.branch_values;
  info.branch_values = [](const KernelArgs& a, double* out) {
    original(a, out);
    out[0] -= 100.0;
  };
  const CheckReport report = check(info);
  EXPECT_EQ(report.states_valid, 0);
  EXPECT_EQ(report.states_drawn, 40);
  EXPECT_FALSE(report.passed());
  for (const auto& f : report.checks) {
    EXPECT_FALSE(f.passed) << f.name;
    EXPECT_NE(f.detail.find("no valid random state in 40 tries"), std::string::npos) << f.detail;
  }
}

// Without a second derivation, that check is unavailable and fails.
TEST(Check, MissingSecondDerivationFails) {
  CheckOptions options;
  options.samples = 4;
  options.second_derivation_missing = "no generator";
  const CheckReport report = biodyn::check_model(Model(four_bar()), options);
  EXPECT_EQ(report.failed(), "derivations");
  EXPECT_EQ(figure(report, "derivations").status, "unavailable");
  EXPECT_EQ(figure(report, "derivations").detail, "no generator");
}

TEST(Check, BadOptionsThrow) {
  CheckOptions options;
  options.samples = 0;
  EXPECT_THROW(biodyn::check_model(Model(four_bar()), options), biodyn::Error);
}

}  // namespace
