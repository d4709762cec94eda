// The unit rules of biodyn/units.hpp (docs/outputs.md) on the registered models.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "biodyn/registry.hpp"
#include "biodyn/units.hpp"

namespace biodyn {
namespace {

TEST(Units, DerivativesRatiosAndHeaderCells) {
  EXPECT_EQ(time_derivative_unit("rad", 0), "rad");
  EXPECT_EQ(time_derivative_unit("rad", 1), "rad/s");
  EXPECT_EQ(time_derivative_unit("m", 2), "m/s^2");
  EXPECT_EQ(time_derivative_unit("N m", 1), "N m/s");
  EXPECT_EQ(generalized_force_unit("rad"), "N m");
  EXPECT_EQ(generalized_force_unit("m"), "N");
  EXPECT_EQ(ratio_unit("rad", "rad"), "1");
  EXPECT_EQ(ratio_unit("m", "rad"), "m/rad");
  EXPECT_EQ(ratio_unit("N m", "rad/s^2"), "N m/(rad/s^2)");
  EXPECT_EQ(ratio_unit("J", "1"), "J");
  EXPECT_EQ(ratio_units({"N m", "N"}, {"rad/s^2", "m/s^2"}),
            (std::vector<std::vector<std::string>>{{"N m/(rad/s^2)", "N m/(m/s^2)"}, {"N/(rad/s^2)", "N/(m/s^2)"}}));
  EXPECT_EQ(header_cell("theta4", "rad"), "theta4 [rad]");
  EXPECT_EQ(header_cell("ratio", ""), "ratio [1]");
}

TEST(Units, ModelQuantitiesCarryTheModelFilesUnits) {
  const Model model(find_model("bicycle_3dof"));
  const int theta4 = model.coordinate_index("theta4");
  EXPECT_EQ(coordinate_unit(model, theta4), "rad");
  EXPECT_EQ(rate_unit(model, theta4), "rad/s");
  EXPECT_EQ(acceleration_unit(model, theta4), "rad/s^2");
  EXPECT_EQ(input_unit(model, model.input_index("u_hl")), "N m");
  EXPECT_EQ(output_unit(model, model.output_index("input_power")), "W");
  const auto cells = header_cells(model, Quantity::kCoordinate, "_d", 1);
  ASSERT_EQ(static_cast<int>(cells.size()), model.num_coordinates());
  EXPECT_EQ(cells[theta4], "theta4_d [rad/s]");
  EXPECT_THROW(unit_of(model, Quantity::kInput, model.num_inputs()), std::out_of_range);

  // A model with lengths among its coordinates (the rowing slider).
  const Model rowing(find_model("rowing_legs"));
  bool length = false;
  for (int i = 0; i < rowing.num_coordinates(); ++i) length = length || coordinate_unit(rowing, i) == "m";
  EXPECT_TRUE(length);
}

TEST(Units, JsonObjectKeepsOrderAndReplacesKeys) {
  const Model model(find_model("four_bar"));
  Units units;
  units.set("t_end", "s").set("work", "J").state(model, "", "q,u");
  units.set("work", "W");
  Units inner;
  inner.set("final_time", "s").set("m", std::vector<std::vector<std::string>>{{"1", "m"}});
  units.merge(inner, "optimum.");
  const auto j = units.json<nlohmann::ordered_json>();
  std::vector<std::string> keys;
  for (auto it = j.begin(); it != j.end(); ++it) keys.push_back(it.key());
  EXPECT_EQ(keys, (std::vector<std::string>{"t_end", "work", "q", "u", "optimum.final_time", "optimum.m"}));
  EXPECT_EQ(j["work"], "W");
  EXPECT_EQ(j["q"].size(), static_cast<size_t>(model.num_coordinates()));
  EXPECT_EQ(j["optimum.m"][0][1], "m");
  units.retain([](const std::string& key) { return key.rfind("optimum.", 0) != 0; });
  EXPECT_EQ(units.json<nlohmann::ordered_json>().size(), 4u);
  EXPECT_EQ(common_unit({"rad", "rad"}), "rad");
  EXPECT_EQ(common_unit({"rad", "m"}), "");
  const auto coords = quantities_json<nlohmann::ordered_json>(model, Quantity::kCoordinate);
  ASSERT_EQ(coords.size(), static_cast<size_t>(model.num_coordinates()));
  EXPECT_EQ(coords[0]["unit"], "rad");
  EXPECT_TRUE(coords[0].contains("name"));
}

}  // namespace
}  // namespace biodyn
