// The reading layer of every input file (input/): numbers with deg and pi,
// suggestions, key checks and the positions of errors.
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "biodyn/error.hpp"
#include "biodyn/input/number.hpp"
#include "biodyn/input/suggest.hpp"
#include "biodyn/input/yaml.hpp"

namespace biodyn::input {
namespace {

double value(const std::string& text) {
  const NumberResult r = evaluate_number(text);
  EXPECT_FALSE(r.problem) << text << ": " << (r.problem ? r.problem->reason : "");
  return r.value;
}

std::string problem(const std::string& text) {
  const NumberResult r = evaluate_number(text);
  EXPECT_TRUE(r.problem) << text << " was read as " << r.value;
  return r.problem ? r.problem->reason : "";
}

TEST(InputNumber, PlainNumbers) {
  EXPECT_EQ(value("1.5"), 1.5);
  EXPECT_EQ(value("-2e-3"), -2e-3);
  EXPECT_EQ(value(" 42 "), 42.0);
  EXPECT_EQ(value(".5"), 0.5);
  EXPECT_EQ(value("0.1"), 0.1);  // the literal's own rounding, not 1/10 computed
}

TEST(InputNumber, DegreesAndPiAreTheRadianValue) {
  EXPECT_EQ(value("90 deg"), M_PI / 2);
  EXPECT_EQ(value("90deg"), M_PI / 2);
  EXPECT_EQ(value("90*deg"), M_PI / 2);
  EXPECT_EQ(value("pi/2"), M_PI / 2);
  EXPECT_EQ(value("180 deg"), M_PI);
  EXPECT_EQ(value("2 pi"), 2 * M_PI);
  EXPECT_EQ(value("2*pi"), 2 * M_PI);
  EXPECT_EQ(value("-45 deg"), -M_PI / 4);
  EXPECT_EQ(value("360 deg"), 2 * M_PI);
  EXPECT_DOUBLE_EQ(value("pi/4 deg"), M_PI / 4 * M_PI / 180);
  EXPECT_NEAR(value("(30 + 60) deg"), M_PI / 2, 1e-16);
  EXPECT_TRUE(evaluate_number("90 deg").unit);
  EXPECT_TRUE(evaluate_number("pi/2").unit);
  EXPECT_FALSE(evaluate_number("1.5").unit);
}

TEST(InputNumber, ArithmeticAndFunctionsAsModelFiles) {
  EXPECT_NEAR(value("sqrt(2)/2"), std::sqrt(2.0) / 2, 1e-16);
  EXPECT_EQ(value("2^10"), 1024.0);
  EXPECT_EQ(value("-2^2"), -4.0);  // the sign applies to the power
  EXPECT_EQ(value("1 + 2*3"), 7.0);
  EXPECT_EQ(value("(1 + 2)*3"), 9.0);
  EXPECT_NEAR(value("atan2(1, 1)"), M_PI / 4, 1e-16);
  EXPECT_NEAR(value("cos(60 deg)"), 0.5, 1e-15);
}

TEST(InputNumber, RefusesWithAReason) {
  EXPECT_NE(problem("abc").find("unknown name 'abc'"), std::string::npos);
  EXPECT_NE(problem("1/0").find("division by zero"), std::string::npos);
  EXPECT_NE(problem("1e400").find("too large"), std::string::npos);
  EXPECT_NE(problem("sqrt(-1)").find("not a real number"), std::string::npos);
  problem("");
  problem("nan");
  problem("inf");
  problem(".nan");
  problem("1 +");
  problem("(1");
  problem("1 2");
  problem("xdeg");
  problem(std::string(200, '(') + "1" + std::string(200, ')'));  // bounded recursion
  EXPECT_EQ(evaluate_number("2 * abc").problem->offset, 4u);
}

TEST(InputNumber, OneMessage) {
  try {
    parse_number("12x", "--t-end");
    FAIL() << "12x was accepted";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("--t-end: '12x' is not a finite number ("), std::string::npos) << e.what();
  }
}

TEST(InputNumber, StripDegrees) {
  std::string t = "theta + 90 deg";
  EXPECT_TRUE(strip_degrees(t));
  EXPECT_EQ(t, "theta + 90");
  t = "xdeg";
  EXPECT_FALSE(strip_degrees(t));
  t = "(a+b)deg  ";
  EXPECT_TRUE(strip_degrees(t));
  EXPECT_EQ(t, "(a+b)");
}

TEST(InputSuggest, ClosestNames) {
  const std::vector<std::string> coordinates = {"theta1", "theta2", "theta4", "phi_l", "phi_r"};
  EXPECT_EQ(suggest("thet4", coordinates), std::vector<std::string>{"theta4"});
  EXPECT_EQ(suggest("Theta4", coordinates), std::vector<std::string>{"theta4"});  // case
  EXPECT_EQ(suggest("tehta4", coordinates).front(), "theta4");                   // a swap
  EXPECT_TRUE(suggest("zzzzzz", coordinates).empty());
  EXPECT_LE(suggest("theta", coordinates).size(), 3u);
  EXPECT_EQ(suggest("rowing", {"rowing_legs", "four_bar"}), std::vector<std::string>{"rowing_legs"});
  EXPECT_EQ(hint("thet4", coordinates), " (did you mean theta4?)");
  EXPECT_EQ(hint("phi", {"phi_l", "phi_r"}), " (did you mean phi_l or phi_r?)");
  EXPECT_EQ(hint("zzzz", {"a", "b"}), "; expected one of: a, b");
  EXPECT_EQ(hint("zzzz", {}), "; there are none");
}

std::string error_of(const std::string& text, const std::function<void(const Document&)>& check = {}) {
  try {
    const Document doc("f.yaml", text, "test file");
    if (check) check(doc);
  } catch (const FileError& e) {
    return e.what();
  }
  return "";
}

TEST(InputYaml, ErrorsAtTheirPlace) {
  EXPECT_EQ(error_of("a: 1\nb: [1, 2\n").rfind("f.yaml:2:4: error: malformed YAML: this bracket is never closed", 0), 0u)
      << error_of("a: 1\nb: [1, 2\n");
  EXPECT_EQ(error_of("a: 1\na: 2\n"), "f.yaml:2:1: error: key 'a' is given twice (first at line 1)");
  EXPECT_EQ(error_of("? [1]\n: 2\n").rfind("f.yaml:1:3: error: a key must be a plain name", 0), 0u)
      << error_of("? [1]\n: 2\n");
  std::string deep;
  for (int i = 0; i < 40; ++i) deep += "[";
  EXPECT_NE(error_of(deep + "1" + std::string(40, ']')).find("nest"), std::string::npos);
}

TEST(InputYaml, KeyChecksWithSuggestions) {
  const auto keys = [](const Document& d) { d.check_keys(d.root(), "the problem", {"model", "duration", "mesh"}, {"model"}); };
  EXPECT_EQ(error_of("model: x\nduraton: 2\n", keys),
            "f.yaml:2:1: error: unknown key 'duraton' in the problem (did you mean duration?)");
  EXPECT_EQ(error_of("mesh: 3\n", keys), "f.yaml:1:1: error: the problem has no 'model'");
  EXPECT_EQ(error_of("model: x\nmesh: 3\n", keys), "");
  EXPECT_EQ(error_of("- 1\n", keys), "f.yaml:1:1: error: the problem must be a mapping (KEY: value)");
}

TEST(InputYaml, NumbersAtTheirColumn) {
  const auto num = [](const Document& d) { d.number(d.root()["t"], "t"); };
  EXPECT_EQ(error_of("t: 2 * abc\n", num).rfind("f.yaml:1:8: error: t: '2 * abc' is not a finite number", 0), 0u)
      << error_of("t: 2 * abc\n", num);
  EXPECT_EQ(error_of("t: \"2 * abc\"\n", num).rfind("f.yaml:1:9:", 0), 0u) << error_of("t: \"2 * abc\"\n", num);
  double v = 0;
  error_of("t: 90 deg\n", [&](const Document& d) { v = d.number(d.root()["t"], "t"); });
  EXPECT_EQ(v, M_PI / 2);
}

TEST(InputYaml, Limits) {
  Limits l;
  l.max_nodes = 20;
  try {
    Document("f.yaml", "a: &x [1, 2, 3, 4, 5]\nb: [*x, *x, *x, *x]\n", "test file", l);
    FAIL() << "the alias bomb was read";
  } catch (const FileError& e) {
    EXPECT_NE(std::string(e.what()).find("more than 20 YAML values"), std::string::npos) << e.what();
  }
  try {
    Document::load("/nonexistent/x.yaml", "test file");
    FAIL();
  } catch (const FileError& e) {
    EXPECT_EQ(std::string(e.what()), "/nonexistent/x.yaml:1:1: error: cannot read the test file: no such file");
  }
  try {
    Document::load("/tmp", "test file");
    FAIL();
  } catch (const FileError& e) {
    EXPECT_NE(std::string(e.what()).find("it is a directory"), std::string::npos);
  }
}

}  // namespace
}  // namespace biodyn::input
