// Input-schedule files (`biodyn simulate --inputs FILE`, format in
// docs/simulation.md), read into the ScheduledInputs they describe.
#pragma once

#include <string>

#include "biodyn/model.hpp"
#include "biodyn/simulate.hpp"

namespace biodyn {

/// Reads the schedule file at `path` for `model`; every error is one line
/// "FILE:LINE:COL: error: ..." (a FileError).
ScheduledInputs read_schedule_file(const std::string& path, const Model& model);

}  // namespace biodyn
