// biodyn-gen: model file -> generated kernels.
//
//   biodyn-gen MODEL.yaml --out DIR [--derivation jacobian|lagrange] [--expect-name NAME] [--no-split] [--quiet]
//              [--optimal-control auto|yes|no]
//              [--max-expression-depth N] [--max-expression-length N] [--max-count N] [--time-limit SECONDS]
//   biodyn-gen chain N [--out FILE]      the pendulum_chain_N model file
//   biodyn-gen ladder N [--bodies] [--out FILE]   the loop_ladder_N (or loop_ladder_bodies_N) model file
//
// Writes DIR/<name>.hpp and DIR/<name>.cpp through temporary files and
// renames, so a failure never leaves a partial output. Prints the operation
// count of every kernel before and after CSE.
#include <cerrno>
#include <chrono>
#include <condition_variable>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <mutex>
#include <string>
#include <thread>

#include "biodyn/error.hpp"
#include "biodyn/input/suggest.hpp"
#include "chain.hpp"
#include "ladder.hpp"
#include "derive.hpp"
#include "eliminate.hpp"
#include "emit.hpp"
#include "parse.hpp"

namespace {

namespace fs = std::filesystem;

constexpr const char* kUsage =
    "usage: biodyn-gen MODEL.yaml --out DIR [OPTIONS]   derive a model file's equations, write DIR/NAME.hpp, .cpp\n"
    "       biodyn-gen chain N [--out FILE]             write the pendulum_chain_N model file\n"
    "       biodyn-gen ladder N [--bodies] [--out FILE] write the loop_ladder_N model file\n"
    "\noptions:\n"
    "  --out DIR                    the folder for the generated kernels (required)\n"
    "  --derivation jacobian|lagrange  the derivation of the equations (default jacobian)\n"
    "  --expect-name NAME           refuse a file whose name: differs\n"
    "  --optimal-control auto|yes|no   also emit the optimal-control derivative kernels (default auto)\n"
    "  --no-split                   one function per kernel (to measure what splitting saves)\n"
    "  --quiet                      print no operation counts\n"
    "  --max-expression-depth N     nesting allowed in an expression (default 64)\n"
    "  --max-expression-length N    characters allowed in an expression (default 4000)\n"
    "  --max-count N                entries allowed in one section (default 5000)\n"
    "  --time-limit SECONDS         the longest the derivation may take (default 600)\n"
    "  --version                    print the version and exit\n"
    "  --help                       print this help and exit\n"
    "\nexample:\n"
    "  biodyn-gen models/four_bar.yaml --out generated/four_bar\n";

[[noreturn]] void usage_error(const std::string& message) {
  std::cerr << "biodyn-gen: error: " << message << " (biodyn-gen --help shows the usage)\n";
  std::exit(2);
}

// A limit given on the command line: a whole number from 1 to `most`.
size_t limit_option(const std::string& flag, const std::string& text, size_t most) {
  char* end = nullptr;
  errno = 0;
  const long long n = std::strtoll(text.c_str(), &end, 10);
  if (text.empty() || *end != '\0' || errno != 0 || n < 1 || static_cast<unsigned long long>(n) > most)
    usage_error(flag + " must be a whole number from 1 to " + std::to_string(most) + ", got '" + text + "'");
  return static_cast<size_t>(n);
}

// Ends the generator with a one-line error when deriving and emitting take
// longer than `seconds`, so that every model file is read or refused in
// bounded time: differentiating nested functions of the coordinates (the
// optimal-control kernels hold second derivatives of the dynamics) grows the
// expressions about as the fourth power of the nesting, 250 s for sin nested
// 40 deep in one centre of mass. Nothing is written before it is disarmed.
class Deadline {
 public:
  Deadline(double seconds, std::string message)
      : thread_([this, seconds, message = std::move(message)] {
          std::unique_lock<std::mutex> lock(mutex_);
          if (!done_changed_.wait_for(lock, std::chrono::duration<double>(seconds), [this] { return done_; })) {
            std::cerr << message << std::endl;
            std::_Exit(1);
          }
        }) {}
  ~Deadline() { disarm(); }
  void disarm() {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      done_ = true;
    }
    done_changed_.notify_all();
    if (thread_.joinable()) thread_.join();
  }

 private:
  std::mutex mutex_;
  std::condition_variable done_changed_;
  bool done_ = false;
  std::thread thread_;  // last: starts once the members above exist
};

// Writes `text` to `path` atomically: a temporary file beside it, then rename.
void write_file(const fs::path& path, const std::string& text) {
  const fs::path tmp = path.string() + ".tmp";
  std::error_code ec;
  {
    std::ofstream out(tmp, std::ios::binary);
    if (!out) throw std::runtime_error(path.string() + ": error: cannot write (is the folder writable?)");
    out << text;
    if (!out.flush()) throw std::runtime_error(path.string() + ": error: write failed");
  }
  fs::rename(tmp, path, ec);
  if (ec) {
    fs::remove(tmp, ec);
    throw std::runtime_error("cannot write " + path.string() + " (is the folder writable?)");
  }
}

// Before anything is written: a folder where an output file goes would leave
// the outputs half replaced.
void check_not_folder(const fs::path& path) {
  std::error_code ec;
  for (const fs::path& p : {path, fs::path(path.string() + ".tmp")})
    if (fs::is_directory(p, ec)) throw std::runtime_error("cannot write " + p.string() + ": a folder of that name is in the way");
}

// Writes only when the bytes differ, so unchanged kernels are not recompiled.
void write_if_changed(const fs::path& path, const std::string& text) {
  std::error_code ec;
  std::ifstream in;
  if (fs::is_regular_file(path, ec)) in.open(path, std::ios::binary);
  if (in) {
    std::string old((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    if (old == text) return;
  }
  write_file(path, text);
}

// `biodyn-gen chain N` and `biodyn-gen ladder N`: a generated model file.
int run_model_file(int argc, char** argv) {
  const std::string kind = argv[1];
  const char* what = kind == "chain" ? "chain length" : "ladder length";
  if (argc < 3) usage_error("'" + kind + "' needs the number of " + (kind == "chain" ? "links" : "loops"));
  char* end = nullptr;
  const long n = std::strtol(argv[2], &end, 10);
  if (*end != '\0' || n < 1 || n > 1000) usage_error(std::string(what) + " must be 1 to 1000, got '" + argv[2] + "'");
  std::string out_path;
  bool bodies = false;
  for (int i = 3; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--out" && i + 1 < argc) out_path = argv[++i];
    else if (a == "--bodies" && kind == "ladder") bodies = true;
    else usage_error("unknown argument '" + a + "'");
  }
  const std::string text =
      kind == "chain" ? biodyn::gen::pendulum_chain_yaml(static_cast<int>(n))
                      : biodyn::gen::loop_ladder_yaml(static_cast<int>(n), bodies ? biodyn::gen::LadderCoordinates::kBodies
                                                                                   : biodyn::gen::LadderCoordinates::kAngles);
  if (out_path.empty()) std::cout << text;
  else write_if_changed(out_path, text);
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  using namespace biodyn::gen;
  std::string model_path;
  try {
    if (argc >= 2 && (std::string(argv[1]) == "chain" || std::string(argv[1]) == "ladder"))
      return run_model_file(argc, argv);
    if (argc >= 2 && std::string(argv[1]) == "--version") {
      std::cout << "biodyn-gen " << kGeneratorVersion << " (biodyn " << BIODYN_VERSION << ")\n";
      return 0;
    }
    if (argc >= 2 && (std::string(argv[1]) == "--help" || std::string(argv[1]) == "-h")) {
      std::cout << kUsage;
      return 0;
    }
    std::string out_dir, derivation_name = "jacobian", expect_name, optimal_control_name = "auto";
    bool quiet = false, split = true;
    ParseLimits limits;
    double time_limit = 600;
    for (int i = 1; i < argc; ++i) {
      const std::string a = argv[i];
      if (a == "--out" && i + 1 < argc) out_dir = argv[++i];
      else if (a == "--derivation" && i + 1 < argc) derivation_name = argv[++i];
      else if (a == "--expect-name" && i + 1 < argc) expect_name = argv[++i];
      else if (a == "--optimal-control" && i + 1 < argc) optimal_control_name = argv[++i];
      else if (a == "--max-expression-depth" && i + 1 < argc)
        limits.max_expression_depth = static_cast<int>(limit_option(a, argv[++i], 1000));  // deeper overflows the stack
      else if (a == "--max-expression-length" && i + 1 < argc)
        limits.max_expression_length = limit_option(a, argv[++i], 1000000);
      else if (a == "--max-count" && i + 1 < argc) limits.max_count = limit_option(a, argv[++i], 1000000);
      else if (a == "--time-limit" && i + 1 < argc) time_limit = static_cast<double>(limit_option(a, argv[++i], 86400 * 7));
      else if (a == "--quiet") quiet = true;
      else if (a == "--no-split") split = false;  // one function per kernel, for measuring what splitting saves
      else if (!a.empty() && a[0] == '-')
        usage_error("unknown option " + biodyn::quote(a) +
                    biodyn::input::hint(a, {"--out", "--derivation", "--expect-name", "--optimal-control", "--no-split",
                                            "--quiet", "--max-expression-depth", "--max-expression-length",
                                            "--max-count", "--time-limit", "--version", "--help"}));
      else if (model_path.empty()) model_path = a;
      else usage_error("more than one model file given ('" + model_path + "', '" + a + "')");
    }
    if (model_path.empty()) usage_error("no model file given");
    if (out_dir.empty()) usage_error("no output folder given (--out DIR)");
    if (derivation_name != "jacobian" && derivation_name != "lagrange")
      usage_error("--derivation must be 'jacobian' or 'lagrange', got '" + derivation_name + "'");
    const Derivation derivation = derivation_name == "lagrange" ? Derivation::kLagrange : Derivation::kJacobian;
    if (optimal_control_name != "auto" && optimal_control_name != "yes" && optimal_control_name != "no")
      usage_error("--optimal-control must be 'auto', 'yes' or 'no', got '" + optimal_control_name + "'");
    const OptimalControlKernels optimal_control = optimal_control_name == "yes"  ? OptimalControlKernels::kYes
                                                  : optimal_control_name == "no" ? OptimalControlKernels::kNo
                                                                                 : OptimalControlKernels::kAuto;

    const auto start = std::chrono::steady_clock::now();
    Deadline deadline(time_limit, model_path + ":1:1: error: deriving the model takes longer than " +
                                      std::to_string(static_cast<long long>(time_limit)) +
                                      " s (expressions nested deep in functions of the coordinates grow fast when "
                                      "differentiated); simplify them, try --optimal-control no, or raise --time-limit");
    const Model model = parse_model_file(model_path, limits);
    if (!expect_name.empty() && model.name != expect_name)
      throw ModelError(model_path + ":1:1: error: the model is named '" + model.name + "' but its file is " +
                       expect_name + ".yaml; the file name and 'name' must agree");
    const Dynamics dynamics = derive(model, derivation);
    const auto kernels = build_kernels(model, dynamics, optimal_control);
    const EmittedModel emitted = emit_model(model, kernels, derivation_name, sparsity_of(model, dynamics),
                                              split ? kSplitAboveBytes : static_cast<size_t>(-1));
    deadline.disarm();
    const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();

    std::error_code ec;
    fs::create_directories(out_dir, ec);
    if (!fs::is_directory(out_dir, ec))
      throw std::runtime_error("cannot create the output folder '" + out_dir + "'" +
                               (fs::exists(out_dir, ec) ? ": it exists and is not a folder" : ""));
    check_not_folder(fs::path(out_dir) / (model.name + ".hpp"));
    check_not_folder(fs::path(out_dir) / (model.name + ".cpp"));
    write_if_changed(fs::path(out_dir) / (model.name + ".hpp"), emitted.header);
    write_if_changed(fs::path(out_dir) / (model.name + ".cpp"), emitted.source);
    if (!quiet) {
      std::printf("biodyn-gen: %s: %zu coordinates (%zu independent), %zu inputs, derived and emitted in %.3f s\n",
                  model.name.c_str(), model.coordinates.size(), model.independent().size(), model.inputs.size(),
                  seconds);
      std::printf("  %-22s %14s %14s\n", "kernel", "ops (trees)", "ops (CSE)");
      for (const auto& k : emitted.kernels)
        std::printf("  %-22s %14.0f %14.0f\n", k.name.c_str(), k.ops_before_cse, k.ops_after_cse);
    }
    return 0;
  } catch (const ModelError& e) {
    std::cerr << e.what() << "\n";
    return 1;
  } catch (const NonFiniteConstant& e) {  // no finer location than the file
    std::cerr << model_path << ":1:1: error: " << e.what() << "\n";
    return 1;
  } catch (const std::domain_error&) {  // GiNaC's pole_error: 0^x, x/0, log(0) met in the derivation
    std::cerr << model_path << ":1:1: error: " << kSymbolicPole << "\n";
    return 1;
  } catch (const std::exception& e) {
    std::cerr << "biodyn-gen: error: " << e.what() << "\n";
    return 1;
  }
}
