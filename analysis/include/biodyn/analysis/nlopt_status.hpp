// NLopt's result of a run, read rather than assumed: a search stopped by its
// evaluation limit or by roundoff has not converged, and the studies that use
// NLopt report which (in their JSON summaries, "search_status").
#pragma once

#if BIODYN_HAVE_NLOPT
#include <nlopt.hpp>

#include <string>
#include <vector>

namespace biodyn::studies {

/// Runs `opt` from `x` (the result in x, value); returns NLopt's name of how
/// it stopped: XTOL_REACHED, FTOL_REACHED, STOPVAL_REACHED, SUCCESS,
/// MAXEVAL_REACHED, MAXTIME_REACHED or ROUNDOFF_LIMITED (NLopt throws that
/// one). Forced stops and failures propagate as NLopt's exceptions.
inline std::string run_nlopt(nlopt::opt& opt, std::vector<double>& x, double& value) {
  try {
    return nlopt_result_to_string(static_cast<nlopt_result>(opt.optimize(x, value)));
  } catch (const nlopt::roundoff_limited&) {
    return nlopt_result_to_string(NLOPT_ROUNDOFF_LIMITED);
  }
}

/// Whether `status` (from run_nlopt) is convergence: a tolerance or the stop value reached.
inline bool nlopt_converged(const std::string& status) {
  return status == "SUCCESS" || status == "XTOL_REACHED" || status == "FTOL_REACHED" || status == "STOPVAL_REACHED";
}

}  // namespace biodyn::studies
#endif
