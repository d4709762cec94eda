// libFuzzer target: biodyn-gen's front end on an arbitrary model file, and
// for the smallest models that parse (at most two coordinates and segments:
// pendulum_chain_1 and _2), the derivation, kernels and emission (without
// the optimal-control kernels, to keep each run fast). Every rejection must
// be one ModelError line "fuzz.yaml:LINE:COL: error: ..."; any other
// exception is a library's wording reaching the user and counts as a finding.
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <regex>
#include <string>

#include "derive.hpp"
#include "eliminate.hpp"
#include "emit.hpp"
#include "parse.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace biodyn::gen;
  static const std::regex contract(R"(^fuzz\.yaml:[0-9]+:[0-9]+: error: [^\n]+$)");
  const std::string text(reinterpret_cast<const char*>(data), size);
  try {
    ParseLimits limits;
    limits.max_expression_depth = 24;  // the derivation's time grows fast with nesting (see main.cpp)
    limits.max_yaml_nodes = 20000;     // an alias bomb at the default limit takes seconds under ASan
    const Model model = parse_model_text(text, "fuzz.yaml", limits);
    if (size <= 4096 && model.coordinates.size() <= 2 && model.segments.size() <= 2) {
      const Dynamics dynamics = derive(model, Derivation::kJacobian);
      const auto kernels = build_kernels(model, dynamics, OptimalControlKernels::kNo);
      (void)emit_model(model, kernels, "jacobian", sparsity_of(model, dynamics), kSplitAboveBytes);
    }
  } catch (const ModelError& e) {
    if (!std::regex_search(e.what(), contract)) {
      std::fprintf(stderr, "fuzz_model: message breaks the contract: %s\n", e.what());
      std::abort();
    }
  } catch (const NonFiniteConstant&) {  // reported by main.cpp as FILE:1:1
  } catch (const std::domain_error&) {  // GiNaC's pole_error, reported by main.cpp as FILE:1:1 (kSymbolicPole)
  } catch (const std::exception& e) {
    std::fprintf(stderr, "fuzz_model: a library's exception reached the user: %s\n", e.what());
    std::abort();
  }
  return 0;
}
