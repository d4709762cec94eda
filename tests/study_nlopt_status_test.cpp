// How an NLopt search stopped is read, not assumed (common/nlopt_status.hpp,
// used by the g_rank and learning studies): a search cut short by its
// evaluation limit is MAXEVAL_REACHED, not convergence.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "biodyn/analysis/nlopt_status.hpp"

#if BIODYN_HAVE_NLOPT
namespace {

double bowl(unsigned n, const double* x, double*, void*) {
  double f = 0;
  for (unsigned k = 0; k < n; ++k) f += (k + 1.0) * (x[k] - 0.3) * (x[k] - 0.3);
  return f;
}

std::string run(nlopt::algorithm algorithm, int max_evaluations, std::vector<double>& x) {
  nlopt::opt opt(algorithm, 3);
  opt.set_min_objective(bowl, nullptr);
  opt.set_initial_step(0.5);
  opt.set_xtol_abs(1e-10);
  opt.set_maxeval(max_evaluations);
  x = {2, -1, 1};
  double value = 0;
  return biodyn::studies::run_nlopt(opt, x, value);
}

TEST(NloptStatus, AnEvaluationLimitIsNotConvergence) {
  std::vector<double> x;
  const std::string status = run(nlopt::LN_NELDERMEAD, 8, x);
  EXPECT_EQ(status, "MAXEVAL_REACHED");
  EXPECT_FALSE(biodyn::studies::nlopt_converged(status));
  EXPECT_GT(std::abs(x[0] - 0.3), 1e-3);  // and indeed far from the minimum
}

TEST(NloptStatus, AToleranceReachedIsConvergence) {
  std::vector<double> x;
  const std::string status = run(nlopt::LN_BOBYQA, 100000, x);
  EXPECT_EQ(status, "XTOL_REACHED");
  EXPECT_TRUE(biodyn::studies::nlopt_converged(status));
  for (double v : x) EXPECT_NEAR(v, 0.3, 1e-6);
}

}  // namespace
#endif
