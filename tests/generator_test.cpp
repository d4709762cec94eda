// The generator's stages: parsing features, the agreement of the two
// derivations (literal Lagrange and the Jacobian form), CSE, and emission.
#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <random>
#include <set>
#include <sstream>
#include <string>

#include "chain.hpp"
#include "cse.hpp"
#include "derive.hpp"
#include "eliminate.hpp"
#include "ladder.hpp"
#include "emit.hpp"
#include "numeric_eval.hpp"
#include "parse.hpp"

namespace {

using namespace biodyn::gen;

std::string model_path(const std::string& name) { return std::string(BIODYN_SOURCE_DIR) + "/models/" + name + ".yaml"; }

const char* const kModelFiles[] = {"rowing_legs",       "four_bar",     "pendulum_chain_1", "pendulum_chain_2",
                                   "pendulum_chain_10", "bicycle_1dof", "bicycle_3dof"};

// Random values for every coordinate and rate, parameters at defaults.
GiNaC::exmap random_values(const Model& model, std::mt19937& rng) {
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  GiNaC::exmap values = model.parameter_defaults();
  for (const auto& c : model.coordinates) {
    values[c.q] = c.guess + 0.5 * unit(rng);
    values[c.qd] = 2.0 * unit(rng);
  }
  return values;
}

double value(const GiNaC::ex& e, const GiNaC::exmap& values) {
  const auto v = numeric_value(e, values);
  EXPECT_TRUE(v.has_value());
  return v.value_or(NAN);
}

class EveryModelFile : public ::testing::TestWithParam<const char*> {};

// Literal Lagrange (differentiate T twice) and the Jacobian form
// (M = sum m Jc^T Jc + I Jw^T Jw, velocity products from dJ/dt qd) are two
// derivations of the same equations; they must agree numerically.
TEST_P(EveryModelFile, LagrangeAndJacobianDerivationsAgree) {
  const Model model = parse_model_file(model_path(GetParam()));
  const Dynamics lagrange = derive(model, Derivation::kLagrange);
  const Dynamics jacobian = derive(model, Derivation::kJacobian);
  std::mt19937 rng(1);
  const size_t n = model.coordinates.size();
  for (int trial = 0; trial < 5; ++trial) {
    const GiNaC::exmap values = random_values(model, rng);
    double scale_m = 0, scale_f = 0, error_m = 0, error_f = 0;
    for (size_t i = 0; i < n; ++i) {
      for (size_t j = 0; j < n; ++j) {
        const double a = value(lagrange.mass_matrix(i, j), values);
        const double b = value(inline_lets(jacobian, jacobian.mass_matrix(i, j)), values);
        error_m = std::max(error_m, std::abs(a - b));
        scale_m = std::max(scale_m, std::abs(b));
      }
      const double a = value(lagrange.forcing(i, 0), values);
      const double b = value(inline_lets(jacobian, jacobian.forcing(i, 0)), values);
      error_f = std::max(error_f, std::abs(a - b));
      scale_f = std::max(scale_f, std::abs(b));
    }
    EXPECT_LT(error_m, 1e-12 * std::max(1.0, scale_m)) << "mass matrix, trial " << trial;
    EXPECT_LT(error_f, 1e-12 * std::max(1.0, scale_f)) << "forcing, trial " << trial;
  }
}

// T from the segments equals 1/2 qd^T M qd for the Jacobian-form M.
TEST_P(EveryModelFile, KineticEnergyIsQuadraticFormOfMassMatrix) {
  const Model model = parse_model_file(model_path(GetParam()));
  const Dynamics d = derive(model, Derivation::kJacobian);
  std::mt19937 rng(2);
  const GiNaC::exmap values = random_values(model, rng);
  double kinetic = 0, quadratic = 0;
  for (const auto& t : d.kinetic) kinetic += value(inline_lets(d, t), values);
  for (size_t i = 0; i < model.coordinates.size(); ++i)
    for (size_t j = 0; j < model.coordinates.size(); ++j)
      quadratic += 0.5 * value(inline_lets(d, d.mass_matrix(i, j)), values) * value(model.coordinates[i].qd, values) *
                   value(model.coordinates[j].qd, values);
  EXPECT_NEAR(kinetic, quadratic, 1e-12 * std::max(1.0, kinetic));
}

// The same parsed model emits the same bytes; CSE never increases work.
TEST_P(EveryModelFile, EmissionIsDeterministicAndCseReducesOperations) {
  const Model model = parse_model_file(model_path(GetParam()));
  const Dynamics dynamics = derive(model, Derivation::kJacobian);
  const auto kernels = build_kernels(model, dynamics);
  const EmittedModel a = emit_model(model, kernels, "jacobian", sparsity_of(model, dynamics));
  const EmittedModel b = emit_model(model, kernels, "jacobian", sparsity_of(model, dynamics));
  EXPECT_EQ(a.source, b.source);
  EXPECT_EQ(a.header, b.header);
  for (const auto& k : a.kernels) EXPECT_LE(k.ops_after_cse, k.ops_before_cse) << k.name;
  EXPECT_NE(a.source.find("DO NOT EDIT"), std::string::npos);
  EXPECT_NE(a.source.find("fnv1a64 " + fnv1a64(model.source_text)), std::string::npos);
  EXPECT_NE(a.source.find("Regenerate: biodyn-gen models/"), std::string::npos);
}

INSTANTIATE_TEST_SUITE_P(Models, EveryModelFile, ::testing::ValuesIn(kModelFiles),
                         [](const auto& info) { return std::string(info.param); });

TEST(Parse, RefinesDependentGuessesToCloseTheLoops) {
  const Model model = parse_model_file(model_path("rowing_legs"));
  // The file says q2 = 26.57 deg; Newton closes the loop at 26.5703 deg.
  EXPECT_NEAR(model.coordinates[1].guess * 180 / M_PI, 26.5703, 1e-4);
  EXPECT_NEAR(model.coordinates[2].guess, 0.360431, 1e-6);
  // Rounded to 12 digits, so that every run emits the same bytes.
  EXPECT_NEAR(0.421 * std::sin(model.coordinates[0].guess) - 0.432 * std::cos(model.coordinates[1].guess), 0.0, 1e-11);
  EXPECT_TRUE(model.coordinates[0].independent);
  EXPECT_EQ(model.constraints.size(), 2u);
}

TEST(Parse, DegreesRatesPointsAndPresets) {
  const std::string text = R"(name: probe
planar: true
gravity: [0, -g]
parameters:
  g: 9.81
  L: {value: 2, unit: m}
  xi: {value: 85 deg, unit: rad}
presets:
  low: {xi: 20 deg}
coordinates:
  a: {independent: true, guess: 30 deg}
points:
  tip: [L*cos(a), L*sin(a)]
segments:
  bob: {mass: 1, com: tip}
inputs:
  tau: {conjugate: a}
outputs:
  speed: tip.x * a' + a'' + tau
)";
  const Model m = parse_model_text(text, "probe.yaml");
  EXPECT_NEAR(m.parameters[2].value, 85 * M_PI / 180, 1e-15);
  EXPECT_NEAR(m.coordinates[0].guess, M_PI / 6, 1e-15);
  ASSERT_EQ(m.presets.size(), 1u);
  EXPECT_EQ(m.presets[0].values[0].first, 2);
  EXPECT_NEAR(m.presets[0].values[0].second, 20 * M_PI / 180, 1e-15);
  EXPECT_TRUE(m.outputs[0].expr.has(m.coordinates[0].qd));
  EXPECT_TRUE(m.outputs[0].expr.has(m.coordinates[0].qdd));
  EXPECT_TRUE(m.outputs[0].expr.has(m.inputs[0].symbol));
  // A point mass on a rod of length L: M = m L^2.
  const Dynamics d = derive(m, Derivation::kJacobian);
  GiNaC::exmap values = m.parameter_defaults();
  values[m.coordinates[0].q] = 0.3;
  EXPECT_NEAR(*numeric_value(d.mass_matrix(0, 0), values), 4.0, 1e-14);
}

TEST(Parse, ErrorsCarryFileLineAndColumn) {
  try {
    parse_model_text("name: x\nplanar: true\ncoordinates:\n  a: {independent: true}\nsegments:\n  s: {mass: m, com: [a, 0]}\n",
                     "x.yaml");
    FAIL() << "expected ModelError";
  } catch (const ModelError& e) {
    EXPECT_EQ(std::string(e.what()).rfind("x.yaml:6:13: error: unknown symbol 'm'", 0), 0u) << e.what();
  }
}

TEST(Cse, SharedSubexpressionsBecomeOneTemporary) {
  GiNaC::symbol x("x"), y("y");
  Program p;
  const GiNaC::ex s = GiNaC::sin(x);
  p.outputs = {s * s + s * y, GiNaC::cos(s * y)};
  const std::map<GiNaC::ex, std::string, GiNaC::ex_is_less> names = {{x, "q[0]"}, {y, "q[1]"}};
  const EmittedBody body = emit_body(p, names);
  size_t count = 0;
  for (size_t at = body.code.find("std::sin"); at != std::string::npos; at = body.code.find("std::sin", at + 1))
    ++count;
  EXPECT_EQ(count, 1u) << body.code;
  EXPECT_LT(body.ops_after_cse, body.ops_before_cse) << body.code;
  EXPECT_NE(body.code.find("out[1] = std::cos("), std::string::npos) << body.code;
}

TEST(Chain, ModelFileHasOneCoordinateInputAndSegmentPerLink) {
  const Model m = parse_model_text(pendulum_chain_yaml(7), "chain7.yaml");
  EXPECT_EQ(m.name, "pendulum_chain_7");
  EXPECT_EQ(m.coordinates.size(), 7u);
  EXPECT_EQ(m.inputs.size(), 7u);
  EXPECT_EQ(m.segments.size(), 7u);
  EXPECT_TRUE(m.constraints.empty());
}

// Issue 14: the Jacobian form's running sums. Doubling a chain multiplies the
// mass matrix's operations after CSE by about 4 (N^2 entries of a few
// operations each; the plain sum over segments made it 8) and the forcing's
// by about 2 (O(N) running sums; it was N^2 to N^3). The energy's kinetic part
// is O(N) too, its potential reads the centres of mass as the model writes
// them (sums of up to N terms), so it grows by less than 4 (was 4).
TEST(Chain, KernelOperationsGrowNoFasterThanTheEntries) {
  auto ops = [](int n) {
    const Model m = parse_model_text(pendulum_chain_yaml(n), "chain.yaml");
    const Dynamics d = derive(m, Derivation::kJacobian);
    const EmittedModel e = emit_model(m, build_kernels(m, d, OptimalControlKernels::kNo), "jacobian", sparsity_of(m, d));
    std::map<std::string, double> out;
    for (const auto& k : e.kernels) out[k.name] = k.ops_after_cse;
    return out;
  };
  auto small = ops(16), large = ops(32);
  EXPECT_LT(large["mass_matrix"] / small["mass_matrix"], 4.4);
  EXPECT_LT(large["forcing"] / small["forcing"], 2.3);
  EXPECT_LT(large["energy"] / small["energy"], 3.2);
  EXPECT_LT(large["reduced_dynamics"] / small["reduced_dynamics"], 4.4);
}

// The two derivations agree on a chain of unequal links at a folded state
// (the grouping by directions and their rational factors r is exercised by
// the half-length centres of mass; unequal parameters catch an index slip).
TEST(Chain, JacobianFormWithRunningSumsMatchesLagrangeOnUnequalLinks) {
  const Model model = parse_model_text(pendulum_chain_yaml(7), "chain7.yaml");
  const Dynamics lagrange = derive(model, Derivation::kLagrange);
  const Dynamics jacobian = derive(model, Derivation::kJacobian);
  EXPECT_FALSE(jacobian.lets.empty());
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  GiNaC::exmap values;
  for (const auto& p : model.parameters) values[p.symbol] = p.value * (1.0 + 0.5 * unit(rng));
  for (const auto& c : model.coordinates) {
    values[c.q] = 2.0 * unit(rng);
    values[c.qd] = 3.0 * unit(rng);
  }
  const size_t n = model.coordinates.size();
  for (size_t i = 0; i < n; ++i) {
    for (size_t j = 0; j < n; ++j) {
      const double a = value(lagrange.mass_matrix(i, j), values);
      EXPECT_NEAR(value(inline_lets(jacobian, jacobian.mass_matrix(i, j)), values), a, 1e-12 * std::max(1.0, std::abs(a)));
    }
    const double f = value(lagrange.forcing(i, 0), values);
    EXPECT_NEAR(value(inline_lets(jacobian, jacobian.forcing(i, 0)), values), f, 1e-12 * std::max(1.0, std::abs(f)));
  }
}

// ----- issue 6: ladders, patterns, splitting ----------------------------------

size_t count_of(const std::string& text, const std::string& what) {
  size_t n = 0;
  for (size_t at = text.find(what); at != std::string::npos; at = text.find(what, at + 1)) ++n;
  return n;
}

TEST(Ladder, ModelFilesParseWithOneCoupledBlock) {
  for (const auto coordinates : {LadderCoordinates::kAngles, LadderCoordinates::kBodies}) {
    const bool bodies = coordinates == LadderCoordinates::kBodies;
    const Model m = parse_model_text(loop_ladder_yaml(5, coordinates), "ladder5.yaml");
    EXPECT_EQ(m.name, bodies ? "loop_ladder_bodies_5" : "loop_ladder_5");
    EXPECT_EQ(m.coordinates.size(), bodies ? 45u : 15u);
    EXPECT_EQ(m.independent().size(), 5u);
    EXPECT_EQ(m.segments.size(), 15u);
    const Dynamics d = derive(m, Derivation::kJacobian);
    const Sparsity sp = sparsity_of(m, d);
    EXPECT_EQ(sp.largest_dependent_block, static_cast<int>(m.dependent().size()));
    // Too large to invert symbolically: no reduced kernels (the five and the
    // fused reduced_dynamics), null in ModelInfo.
    const auto kernels = build_kernels(m, d);
    int absent = 0;
    for (const auto& k : kernels) absent += k.absent;
    EXPECT_EQ(absent, 6);
    const EmittedModel e = emit_model(m, kernels, "jacobian", sp);
    EXPECT_EQ(e.source.find("void reduced_mass_matrix("), std::string::npos);
    for (const char* field : {".velocity_map = nullptr,", ".reduced_mass_matrix = nullptr,",
                              ".reduced_dynamics = nullptr,", ".sparsity = &kSparsity,"})
      EXPECT_NE(e.source.find(field), std::string::npos) << field;
    // Body coordinates: M is diagonal (m, m, I per body).
    if (bodies) {
      for (int i = 0; i < sp.mass_matrix.rows; ++i)
        for (int j = 0; j < sp.mass_matrix.cols; ++j) EXPECT_EQ(sp.mass_matrix.at(i, j), i == j);
    }
  }
}

// Patterns are exactly the entries that are not identically zero, and the
// reduced patterns cover the numerically nonzero entries of A and M_r.
TEST(Sparsity, PatternsMatchTheSymbolicMatrices) {
  const Model m = parse_model_file(model_path("bicycle_3dof"));
  const Dynamics d = derive(m, Derivation::kJacobian);
  const Sparsity sp = sparsity_of(m, d);
  EXPECT_EQ(sp.largest_dependent_block, 2);  // one 2x2 block per leg
  for (unsigned i = 0; i < d.mass_matrix.rows(); ++i)
    for (unsigned j = 0; j < d.mass_matrix.cols(); ++j) EXPECT_EQ(sp.mass_matrix.at(i, j), !d.mass_matrix(i, j).is_zero());
  for (unsigned i = 0; i < d.constraint_jacobian.rows(); ++i)
    for (unsigned j = 0; j < d.constraint_jacobian.cols(); ++j)
      EXPECT_EQ(sp.constraint_jacobian.at(i, j), !d.constraint_jacobian(i, j).is_zero());
  // Each leg's dependent angles depend on that leg's foot angle and the crank only.
  int zeros = 0;
  for (bool b : sp.velocity_map.nonzero) zeros += !b;
  EXPECT_EQ(zeros, 4);
}

// A kernel split into parts computes what the whole one does: every value
// passed between parts is written before it is read, and every output is
// written once.
TEST(Split, PartsPassValuesForwardAndWriteEveryOutputOnce) {
  const Model m = parse_model_text(pendulum_chain_yaml(6), "chain6.yaml");
  const Dynamics d = derive(m, Derivation::kJacobian);
  const auto kernels = build_kernels(m, d);
  const EmittedModel whole = emit_model(m, kernels, "jacobian", sparsity_of(m, d));
  const EmittedModel split = emit_model(m, kernels, "jacobian", sparsity_of(m, d), 2000);
  EXPECT_EQ(whole.source.find("_part"), std::string::npos);
  // The large mass matrix of a model without constraints is a view of the
  // fused kernel (M_r = M at offset 0), compiled once.
  EXPECT_NE(split.source.find("  reduced_dynamics(args, all);\n  for (int k = 0; k < 36; ++k) out[k] = all[0 + k];"),
            std::string::npos);
  EXPECT_EQ(whole.source.find("(a view of"), std::string::npos);
  const size_t begin = split.source.find("// reduced_dynamics in ");
  ASSERT_NE(begin, std::string::npos);
  const std::string code = split.source.substr(begin, split.source.find("\nvoid reduced_dynamics(", begin) - begin);
  EXPECT_GT(count_of(code, "[[gnu::noinline]] void reduced_dynamics_part"), 2u);
  std::set<std::string> written;
  std::istringstream lines(code);
  for (std::string line; std::getline(lines, line);) {
    for (size_t at = line.find("t["); at != std::string::npos; at = line.find("t[", at + 1)) {
      if (at > 0 && (std::isalnum(static_cast<unsigned char>(line[at - 1])) || line[at - 1] == '_')) continue;
      const std::string ref = line.substr(at, line.find(']', at) - at + 1);
      if (at == 2 && line.find(" = ") == line.find(']', at) + 1) written.insert(ref);
      else EXPECT_TRUE(written.count(ref)) << ref << " read before written: " << line;
    }
  }
  for (int k = 0; k < 36; ++k) EXPECT_EQ(count_of(code, "  out[" + std::to_string(k) + "] = "), 1u) << k;
}

}  // namespace
