#include "biodyn/yaml_input.hpp"

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>

namespace biodyn {
namespace {

constexpr long kMaxNodes = 100000;

// Walks the tree: every key scalar and unique in its mapping.
void check_tree(const std::string& path, const YAML::Node& node, long& count) {
  if (++count > kMaxNodes)
    fail_at(path, node, "the file has more than " + std::to_string(kMaxNodes) + " entries (aliases counted each time)");
  if (node.IsSequence()) {
    for (const auto& item : node) check_tree(path, item, count);
  } else if (node.IsMap()) {
    std::map<std::string, YAML::Mark> seen;
    for (const auto& kv : node) {
      if (!kv.first.IsScalar()) fail_at(path, kv.first, "a key must be a plain name, not a list or a mapping");
      const std::string& key = kv.first.Scalar();
      const auto [it, fresh] = seen.emplace(key, kv.first.Mark());
      if (!fresh)
        fail_at(path, kv.first, "key " + quote(key) + " is given twice (first at line " +
                                    std::to_string(it->second.line + 1) + ")");
      check_tree(path, kv.second, count);
    }
  }
}

}  // namespace

void fail_at(const std::string& path, const YAML::Node& node, const std::string& message) {
  YAML::Mark m = YAML::Mark::null_mark();
  if (node.IsDefined()) m = node.Mark();
  if (m.is_null()) throw FileError(path, 1, 1, message);
  throw FileError(path, m.line + 1, m.column + 1, message);
}

void check_keys(const std::string& path, const YAML::Node& map, const std::string& what,
                const std::set<std::string>& allowed) {
  if (!map.IsMap()) fail_at(path, map, what + " must be a mapping KEY: value");
  for (const auto& kv : map) {
    const std::string& key = kv.first.Scalar();
    if (allowed.count(key)) continue;
    std::string list;
    for (const auto& a : allowed) list += (list.empty() ? "" : ", ") + a;
    fail_at(path, kv.first, "unknown key " + quote(key) + " in " + what + " (expected one of: " + list + ")");
  }
}

YAML::Node load_yaml_file(const std::string& path, const std::string& what) {
  namespace fs = std::filesystem;
  std::error_code ec;
  const fs::file_status st = fs::status(path, ec);
  if (!fs::exists(st)) throw FileError(path, 1, 1, "cannot read the " + what + ": no such file");
  if (fs::is_directory(st)) throw FileError(path, 1, 1, "cannot read the " + what + ": it is a directory");
  if (!fs::is_regular_file(st)) throw FileError(path, 1, 1, "cannot read the " + what + ": not a regular file");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw FileError(path, 1, 1, "cannot read the " + what + ": " + std::strerror(errno));
  std::ostringstream text;
  text << in.rdbuf();
  if (in.bad()) throw FileError(path, 1, 1, "cannot read the " + what + ": a read error");
  YAML::Node root;
  try {
    root = YAML::Load(text.str());
  } catch (const YAML::Exception& e) {
    const long line = e.mark.is_null() ? 1 : e.mark.line + 1, column = e.mark.is_null() ? 1 : e.mark.column + 1;
    throw FileError(path, line, column, "malformed YAML: " + escape_control(e.msg));
  }
  long count = 0;
  check_tree(path, root, count);
  return root;
}

}  // namespace biodyn
