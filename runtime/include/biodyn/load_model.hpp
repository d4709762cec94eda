// Models at run time: a model file is generated (biodyn-gen), compiled into a
// shared library with the compiler and flags of biodyn's own build, cached
// and loaded. The result is the same Model as a built-in one.
#pragma once

#include <string>
#include <string_view>

#include "biodyn/model.hpp"
#include "biodyn/model_info.hpp"

namespace biodyn {

/// How biodyn-gen derives the equations: the Jacobian form (every model's
/// kernels) or literal Lagrange (differentiating T twice), the second
/// derivation that biodyn check compares with the first.
enum class Derivation { kJacobian, kLagrange };

/// The model of the model file `path` (YAML). The first call on a file's
/// content generates and compiles its kernels into the cache; later calls
/// (in any process) load the cached library and compile nothing. The cache
/// is $BIODYN_CACHE_DIR, else $XDG_CACHE_HOME/biodyn, else ~/.cache/biodyn;
/// entries are keyed by the file's content, the generator, the kernel ABI
/// version and the compiler with its flags. $BIODYN_GEN and $BIODYN_CXX
/// replace the generator and the compiler. Concurrent loads of one new file
/// compile it once (a lock file, then an atomic rename). Throws biodyn::Error
/// with one line: a missing file, a folder, a model file with errors (the
/// generator's FILE:LINE:COL line), a missing generator or compiler.
Model load_model(const std::string& path);

/// The registry entry of the model file `path` (load_model without the
/// Model); it lives until the program ends. With Derivation::kLagrange the
/// kernels come from the second derivation (cached apart; the optimal-control
/// kernels are then null).
const ModelInfo& load_model_info(const std::string& path, Derivation derivation = Derivation::kJacobian);

/// The model file a built-in model was generated from: models/NAME.yaml of
/// the source tree that built this library, or of the installed
/// share/biodyn/models, whichever has the same content (source_hash). Throws
/// Error when neither exists or matches.
std::string built_in_model_file(const ModelInfo& info);

/// True when `name` names a model file rather than a built-in model: it
/// ends in .yaml or .yml or contains a '/'.
bool is_model_file(std::string_view name);

/// A model name written in the file `file` (a problem or sweep file): a
/// relative path to a model file is taken relative to that file's folder.
std::string model_near(const std::string& name, const std::string& file);

/// Throws biodyn::Error unless `info` was generated for this runtime's
/// kernel ABI (kKernelAbiVersion), naming the model and both versions.
void check_kernel_abi(const ModelInfo& info);

}  // namespace biodyn
