// The runtime API where it can be misused: a Data used with another model,
// a Simulator made from a temporary Model, sizes carried with spans, and
// preset lists.
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "biodyn/dynamics.hpp"
#include "biodyn/error.hpp"
#include "biodyn/registry.hpp"
#include "biodyn/simulate.hpp"

namespace {

using biodyn::Data;
using biodyn::Model;

Model model(const char* name) { return Model(biodyn::find_model(name)); }

std::string message_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const biodyn::Error& e) {
    return e.what();
  }
  return "(no error)";
}

TEST(Api, DataMadeForAnotherModelIsRefusedNamingBoth) {
  const Model four_bar = model("four_bar"), rowing = model("rowing_legs");
  Data data(four_bar);
  for (auto call : {+[](const Model& m, Data& d) { biodyn::forward_dynamics(m, d); },
                    +[](const Model& m, Data& d) { biodyn::solve_positions(m, d); },
                    +[](const Model& m, Data& d) { biodyn::compute_energy(m, d); },
                    +[](const Model& m, Data& d) { biodyn::constraint_residual(m, d); }}) {
    const std::string message = message_of([&] { call(rowing, data); });
    EXPECT_NE(message.find("'four_bar'"), std::string::npos) << message;
    EXPECT_NE(message.find("'rowing_legs'"), std::string::npos) << message;
  }
  // The same model with other parameter values shares its Data.
  const Model damped = four_bar.with_parameter("c", 0.3);
  EXPECT_NO_THROW(biodyn::forward_dynamics(damped, data));
  EXPECT_NO_THROW(biodyn::forward_dynamics(four_bar, data));
  // A copy of the registry entry is another model, even with the same name.
  const biodyn::ModelInfo copy = four_bar.info();
  const std::string message = message_of([&] { biodyn::compute_energy(Model(copy), data); });
  EXPECT_NE(message.find("another build of it"), std::string::npos) << message;
}

// The simulator keeps its own copy of the model: made from a temporary, it
// runs with that temporary's parameters, as the same model held by name does.
TEST(Api, SimulatorFromTemporaryModel) {
  const biodyn::ConstantInputs inputs(Eigen::VectorXd::Constant(1, 0.5));
  const double q0[] = {1.0}, qd0[] = {0.5};
  biodyn::Simulator from_temporary(model("four_bar").with_parameter("c", 0.2), inputs);
  const Model named = model("four_bar").with_parameter("c", 0.2);
  biodyn::Simulator from_named(named, inputs);
  EXPECT_EQ(from_temporary.model().parameters()[named.parameter_index("c")], 0.2);
  from_temporary.reset(0.0, q0, qd0);
  from_named.reset(0.0, q0, qd0);
  from_temporary.run(0.5, 0.0, {});
  from_named.run(0.5, 0.0, {});
  EXPECT_EQ(from_temporary.data().q, from_named.data().q);
  EXPECT_EQ(from_temporary.work(), from_named.work());
  // The damping mattered: the undamped model ends elsewhere.
  biodyn::Simulator undamped(model("four_bar"), inputs);
  undamped.reset(0.0, q0, qd0);
  undamped.run(0.5, 0.0, {});
  EXPECT_NE(undamped.data().q, from_named.data().q);
}

TEST(Api, SpansCarryTheirSizes) {
  const Model m = model("four_bar");
  Data data(m);
  const std::vector<double> q(m.num_coordinates(), 0.1), short_q(2, 0.1), u(m.num_inputs(), 1.0);
  const biodyn::KernelArgs a = m.args(std::span<const double>(q), {}, {}, std::span<const double>(u));
  EXPECT_EQ(a.q, q.data());
  EXPECT_EQ(a.qd, nullptr);
  EXPECT_EQ(a.u, u.data());
  EXPECT_EQ(a.p, m.parameters().data());
  EXPECT_NE(message_of([&] { m.args(std::span<const double>(short_q)); }).find("q has 2 values, expected 3"),
            std::string::npos);
  const std::vector<double> qi = {1.2}, two = {1.2, 0.3};
  biodyn::assemble(m, data, std::span<const double>(qi));
  Data reference(m);
  biodyn::assemble(m, reference, qi.data());
  EXPECT_EQ(data.q, reference.q);
  EXPECT_NE(message_of([&] { biodyn::assemble(m, data, std::span<const double>(two)); }).find("got 2"),
            std::string::npos);
  const biodyn::ConstantInputs inputs(Eigen::VectorXd::Constant(1, 0.5));
  std::vector<double> out(1), wrong(2);
  inputs.evaluate(0.0, m, data, std::span<double>(out));
  EXPECT_EQ(out[0], 0.5);
  EXPECT_THROW(inputs.evaluate(0.0, m, data, std::span<double>(wrong)), biodyn::Error);
  biodyn::Simulator sim(m, inputs);
  EXPECT_THROW(sim.reset(0.0, std::span<const double>(two), std::span<const double>(qi)), biodyn::Error);
  EXPECT_NO_THROW(sim.reset(0.0, std::span<const double>(qi), std::span<const double>(qi)));
}

TEST(Api, PresetListsApplyInOrder) {
  const Model m = model("bicycle_3dof");
  const Model chained = m.with_preset("recumbent").with_preset("seed_compatible");
  EXPECT_EQ(m.with_presets(std::string_view("recumbent,seed_compatible")).parameters(), chained.parameters());
  EXPECT_EQ(m.with_presets(std::vector<std::string>{"recumbent", "seed_compatible"}).parameters(),
            chained.parameters());
  // A later preset's values win.
  EXPECT_EQ(m.with_presets(std::string_view("recumbent,upright")).parameters(), m.with_preset("upright").parameters());
  EXPECT_NE(message_of([&] { m.with_presets(std::string_view("recumbent,sideways")); }).find("'sideways'"),
            std::string::npos);
  EXPECT_THROW(m.with_presets(std::string_view("recumbent,")), biodyn::Error);
}

}  // namespace
