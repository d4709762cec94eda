// Independent pieces of a study's work (the starts of a search) on every
// core: std::thread, each piece run once by whichever thread is free. The
// pieces must be functions of their inputs only (each makes its own
// workspace, such as a Revolver), so the results do not depend on the
// number of threads or on which thread ran what.
#pragma once

#include <cstddef>
#include <functional>
#include <string>

#include "biodyn/analysis/study.hpp"

namespace biodyn::studies {

/// The option `threads` of a study: 0 (the default) for every core
/// (std::thread::hardware_concurrency()), else that many; checked (a whole
/// number from 0 to 1024).
int threads_option(const StudyArgs& args, const std::string& study);

/// The threads parallel_for uses for `threads` (0: every core) and n pieces.
int threads_used(int threads, size_t n);

/// Runs task(k) for every k in [0, n) on threads_used(threads, n) threads and
/// returns when all are done; `done(k, finished)`, if given, is called after
/// each piece, one call at a time (for progress lines). Every piece runs even
/// when one throws; then the exception of the lowest k is rethrown here.
void parallel_for(size_t n, int threads, const std::function<void(size_t k)>& task,
                  const std::function<void(size_t k, size_t finished)>& done = {});

}  // namespace biodyn::studies
