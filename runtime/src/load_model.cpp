// Models at run time (biodyn/load_model.hpp): model file -> biodyn-gen ->
// the compiler of biodyn's build -> a shared library in the cache -> dlopen.
#include "biodyn/load_model.hpp"

#include <dlfcn.h>
#include <fcntl.h>
#include <spawn.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iostream>
#include <map>
#include <mutex>
#include <sstream>
#include <vector>

#include "biodyn/error.hpp"
#include "load_model_config.hpp"  // made by runtime/CMakeLists.txt: the build's generator, compiler, flags

extern char** environ;

namespace biodyn {
namespace fs = std::filesystem;
namespace {

// The symbol every loaded library exports (the wrapper below defines it).
constexpr const char* kEntry = "biodyn_loaded_model";

std::string env(const char* name) {
  const char* v = std::getenv(name);
  return v ? v : "";
}

bool is_file(const fs::path& p) {
  std::error_code ec;
  return fs::is_regular_file(p, ec);
}

/// The generator and the include folder of the kernels' header: beside the
/// running program when it is installed (PREFIX/bin), else the build tree
/// that made this library, else the configured install prefix.
struct Toolchain {
  std::string generator, include_dir, compiler;
  std::vector<std::string> flags;
};

Toolchain toolchain() {
  Toolchain t;
  std::error_code ec;
  const fs::path exe_dir = fs::read_symlink("/proc/self/exe", ec).parent_path();
  const std::vector<std::pair<std::string, std::string>> roots = {
      {(exe_dir / "biodyn-gen").string(), (exe_dir.parent_path() / "include").string()},
      {config::kBuiltGenerator, config::kBuiltIncludeDir},
      {config::kInstalledGenerator, config::kInstalledIncludeDir}};
  for (const auto& [gen, include] : roots) {
    if (!gen.empty() && is_file(gen) && is_file(fs::path(include) / "biodyn" / "model_info.hpp")) {
      t.generator = gen;
      t.include_dir = include;
      break;
    }
  }
  if (t.include_dir.empty()) t.include_dir = config::kInstalledIncludeDir;
  if (!env("BIODYN_GEN").empty()) t.generator = env("BIODYN_GEN");
  t.compiler = env("BIODYN_CXX").empty() ? config::kCompiler : env("BIODYN_CXX");
  std::istringstream flags(config::kFlags);
  for (std::string f; flags >> f;) t.flags.push_back(f);
  return t;
}

/// Runs `argv` (no shell) with stdout and stderr into `log`; returns the
/// exit status, or -1 with `error` set when the program could not start
/// (glibc's posix_spawnp reports a failed exec as its result).
int run(const std::vector<std::string>& argv, const fs::path& log, std::string& error) {
  std::vector<char*> args;
  for (const auto& a : argv) args.push_back(const_cast<char*>(a.c_str()));
  args.push_back(nullptr);
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, 1, log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  posix_spawn_file_actions_adddup2(&actions, 1, 2);
  pid_t pid = 0;
  const int rc = posix_spawnp(&pid, args[0], &actions, nullptr, args.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  if (rc != 0) {
    error = std::strerror(rc);
    return -1;
  }
  int status = 0;
  while (waitpid(pid, &status, 0) < 0 && errno == EINTR) {
  }
  return WIFEXITED(status) ? WEXITSTATUS(status) : 128;
}

std::string first_line(const fs::path& log, const char* prefer) {
  std::ifstream in(log);
  std::string line, first;
  while (std::getline(in, line)) {
    if (first.empty() && !line.empty()) first = line;
    if (line.find(prefer) != std::string::npos) return line;
  }
  return first.empty() ? "(no message)" : first;
}

/// The cache folder, made if missing; a temporary folder (with a note on
/// stderr) when it cannot be written.
fs::path cache_dir() {
  fs::path dir;
  if (!env("BIODYN_CACHE_DIR").empty()) dir = env("BIODYN_CACHE_DIR");
  else if (!env("XDG_CACHE_HOME").empty()) dir = fs::path(env("XDG_CACHE_HOME")) / "biodyn";
  else if (!env("HOME").empty()) dir = fs::path(env("HOME")) / ".cache" / "biodyn";
  std::error_code ec;
  if (!dir.empty()) {
    fs::create_directories(dir, ec);
    if (!ec && access(dir.c_str(), W_OK) == 0) return dir;
  }
  const fs::path fallback = fs::temp_directory_path(ec) / ("biodyn-cache-" + std::to_string(getuid()));
  fs::create_directories(fallback, ec);
  if (ec || access(fallback.c_str(), W_OK) != 0)
    throw Error("cannot write the model cache '" + dir.string() + "' nor '" + fallback.string() +
                "' (set BIODYN_CACHE_DIR to a writable folder)");
  static std::once_flag noted;
  std::call_once(noted, [&] {
    std::cerr << "biodyn: note: the model cache '" << dir.string() << "' is not writable; using '"
              << fallback.string() << "'\n";
  });
  return fallback;
}

std::string hex(std::uint64_t h) {
  std::ostringstream s;
  s << std::hex;
  s.width(16);
  s.fill('0');
  s << h;
  return s.str();
}

/// A cached library, opened: its model, or null (with `why`) when the entry
/// is not a library or has no entry point.
struct Entry {
  void* handle = nullptr;
  const ModelInfo* info = nullptr;
  std::string why;
  bool usable() const { return info && info->abi_version == kKernelAbiVersion; }
  void close() {  // an unusable entry; a usable one stays open: Models point into it
    if (handle) dlclose(handle);
    handle = nullptr;
    info = nullptr;
  }
};

Entry open_entry(const fs::path& so) {
  Entry e;
  if (!is_file(so)) return e;
  e.handle = dlopen(so.c_str(), RTLD_NOW | RTLD_LOCAL);
  if (!e.handle) {
    e.why = dlerror();
    return e;
  }
  auto entry = reinterpret_cast<const ModelInfo* (*)()>(dlsym(e.handle, kEntry));
  if (entry) e.info = entry();
  else e.why = "no entry point";
  return e;
}

/// Generates and compiles `source` into `so` (renamed into place last).
void build_entry(const fs::path& source, const fs::path& so, const Toolchain& t, const std::string& key,
                 Derivation derivation) {
  const fs::path work = so.parent_path() / ("build-" + key + "-" + std::to_string(getpid()));
  std::error_code ec;
  fs::remove_all(work, ec);
  fs::create_directories(work);
  struct Cleanup {
    fs::path dir;
    ~Cleanup() {
      std::error_code ignored;
      fs::remove_all(dir, ignored);
    }
  } cleanup{work};
  const fs::path log = work / "log.txt";
  std::string error;
  if (t.generator.empty())
    throw Error("cannot find biodyn-gen to generate the kernels of '" + source.string() +
                "' (set BIODYN_GEN to its path)");
  std::vector<std::string> gen_argv = {t.generator, source.string(), "--out", work.string(), "--quiet"};
  // The second derivation serves biodyn check only: M and F, no optimal control kernels.
  if (derivation == Derivation::kLagrange)
    gen_argv.insert(gen_argv.end(), {"--derivation", "lagrange", "--optimal-control", "no"});
  const int gen = run(gen_argv, log, error);
  if (gen < 0) throw Error("cannot run the generator '" + t.generator + "': " + error);
  if (gen != 0) {
    const std::string line = first_line(log, ": error:");
    if (line == "(no message)")
      throw Error("the generator '" + t.generator + "' failed (exit status " + std::to_string(gen) + ") with no message");
    // biodyn-gen's "FILE:LINE:COL: error: ..." is the user's message as it is.
    if (line.find(": error: ") != std::string::npos && line.rfind("biodyn-gen:", 0) != 0) throw FileError(line);
    throw Error(line);
  }
  std::string name;
  for (const auto& e : fs::directory_iterator(work))
    if (e.path().extension() == ".hpp") name = e.path().stem().string();
  if (name.empty()) throw Error("biodyn-gen wrote no kernels for '" + source.string() + "'");
  {
    std::ofstream wrapper(work / "entry.cpp");
    wrapper << "#include \"" << name << ".hpp\"\n"
            << "extern \"C\" __attribute__((visibility(\"default\"))) const biodyn::ModelInfo* " << kEntry
            << "() {\n  return &biodyn::generated::" << name << "::info();\n}\n";
    if (!wrapper) throw Error("cannot write in the model cache '" + work.string() + "'");
  }
  std::vector<std::string> argv = {t.compiler};
  argv.insert(argv.end(), t.flags.begin(), t.flags.end());
  const fs::path tmp_so = work / "model.so";
  for (const std::string& a : {"-I" + t.include_dir, (work / (name + ".cpp")).string(), (work / "entry.cpp").string(),
                               std::string("-o"), tmp_so.string()})
    argv.push_back(a);
  const int cc = run(argv, log, error);
  if (cc < 0) throw Error("cannot run the C++ compiler '" + t.compiler + "': " + error + " (set BIODYN_CXX)");
  if (cc != 0)
    throw Error("compiling the kernels of '" + source.string() + "' failed: " + first_line(log, "error"));
  fs::rename(tmp_so, so);  // atomic: a reader sees no library or a whole one
}

// The generator's hash of a model file (ModelInfo::source_hash).
std::string fnv1a64(const std::string& text) {
  std::uint64_t h = 14695981039346656037ull;
  for (unsigned char c : text) {
    h ^= c;
    h *= 1099511628211ull;
  }
  return hex(h);
}

std::string read_text(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

struct Loaded {
  std::mutex mutex;
  std::map<std::string, const ModelInfo*> by_key;
};

}  // namespace

bool is_model_file(std::string_view name) {
  auto ends = [&](std::string_view s) { return name.size() >= s.size() && name.substr(name.size() - s.size()) == s; };
  return ends(".yaml") || ends(".yml") || name.find('/') != std::string_view::npos;
}

std::string model_near(const std::string& name, const std::string& file) {
  const std::filesystem::path path(name);
  if (!is_model_file(name) || path.is_absolute()) return name;
  return (std::filesystem::path(file).parent_path() / path).lexically_normal().string();
}

void check_kernel_abi(const ModelInfo& info) {
  if (info.abi_version != kKernelAbiVersion)
    throw Error(std::string(info.name) + ": the kernels were generated for kernel ABI version " +
                std::to_string(info.abi_version) + " but this runtime has version " +
                std::to_string(kKernelAbiVersion) + " (regenerate them with this biodyn-gen)");
}

const ModelInfo& load_model_info(const std::string& path, Derivation derivation) {
  std::error_code ec;
  const fs::file_status status = fs::status(path, ec);
  if (!fs::exists(status)) throw Error("model file '" + path + "' not found");
  if (fs::is_directory(status)) throw Error("'" + path + "' is a folder, not a model file");
  std::ifstream in(path, std::ios::binary);
  std::stringstream text;
  text << in.rdbuf();
  if (!in) throw Error("cannot read the model file '" + path + "'");

  const Toolchain t = toolchain();
  struct stat gen {};
  if (!t.generator.empty()) stat(t.generator.c_str(), &gen);
  std::string identity = text.str();
  identity += '\0' + std::string(config::kVersion) + '\0' + std::to_string(kKernelAbiVersion) + '\0' + t.generator +
              '\0' + std::to_string(gen.st_size) + '\0' + std::to_string(gen.st_mtime) + '\0' + t.compiler + '\0' +
              config::kCompilerVersion + '\0' + config::kFlags + '\0' + t.include_dir;
  const bool lagrange = derivation == Derivation::kLagrange;
  if (lagrange) identity += "\0lagrange";
  const std::string key = hex(std::hash<std::string>{}(identity));

  static Loaded loaded;
  std::lock_guard<std::mutex> guard(loaded.mutex);
  if (auto it = loaded.by_key.find(key); it != loaded.by_key.end()) return *it->second;

  const fs::path dir = cache_dir();
  const fs::path so = dir / (fs::path(path).stem().string() + (lagrange ? "-lagrange-" : "-") + key + ".so");
  Entry entry = open_entry(so);
  if (!entry.usable()) {
    entry.close();
    // One process builds; the others wait on the lock, then find the library.
    const fs::path lock_path = dir / (key + ".lock");
    const int lock = open(lock_path.c_str(), O_CREAT | O_RDWR | O_CLOEXEC, 0644);
    if (lock < 0) throw Error("cannot create the lock file '" + lock_path.string() + "': " + std::strerror(errno));
    struct Unlock {
      int fd;
      ~Unlock() { close(fd); }  // closing releases the lock
    } unlock{lock};
    while (flock(lock, LOCK_EX) < 0 && errno == EINTR) {
    }
    entry = open_entry(so);
    if (!entry.usable()) {
      entry.close();
      fs::remove(so, ec);  // corrupt or stale: rebuilt
      build_entry(path, so, t, key, derivation);
      entry = open_entry(so);
      if (!entry.info) throw Error("the compiled kernels of '" + path + "' do not load: " + entry.why);
    }
  }
  check_kernel_abi(*entry.info);
  loaded.by_key[key] = entry.info;
  return *entry.info;
}

std::string built_in_model_file(const ModelInfo& info) {
  std::string tried;
  for (const char* dir : {config::kBuiltModelsDir, config::kInstalledModelsDir}) {
    const fs::path file = fs::path(dir) / (std::string(info.name) + ".yaml");
    if (!is_file(file)) continue;
    if (fnv1a64(read_text(file)) == info.source_hash) return file.string();
    tried += (tried.empty() ? "" : ", ") + ("'" + file.string() + "' (changed since the build)");
  }
  throw Error("cannot find the model file of the built-in model '" + std::string(info.name) + "' with fnv1a64 " +
              info.source_hash + (tried.empty() ? " (looked in '" + std::string(config::kBuiltModelsDir) + "' and '" +
                                                      config::kInstalledModelsDir + "')"
                                                : ": " + tried));
}

Model load_model(const std::string& path) { return Model(load_model_info(path)); }

}  // namespace biodyn
