#include "split.hpp"

#include <cctype>
#include <sstream>
#include <stdexcept>
#include <unordered_map>
#include <vector>

namespace biodyn::gen {
namespace {

struct Statement {
  std::string name;  // defined value; empty for out[k] = ...
  std::string lhs;   // "out[3]" for outputs
  std::string value;
  int part = 0;
  bool verbatim = false;  // the loop that zeroes the outputs
};

Statement parse_statement(const std::string& line) {
  static const std::string decl = "  const double ";
  Statement st;
  if (line.compare(0, 7, "  for (") == 0) {
    st.verbatim = true;
    st.value = line;
    return st;
  }
  const size_t eq = line.find(" = ");
  if (eq == std::string::npos || line.back() != ';') throw std::logic_error("split_kernel: unexpected line: " + line);
  if (line.compare(0, decl.size(), decl) == 0) st.name = line.substr(decl.size(), eq - decl.size());
  else st.lhs = line.substr(2, eq - 2);
  st.value = line.substr(eq + 3, line.size() - eq - 4);
  return st;
}

// Calls f(begin, end) for each identifier of `text` that is not a member of
// a namespace (std::sin) and not part of a number (1e-05).
template <typename F>
void for_each_identifier(const std::string& text, F f) {
  for (size_t i = 0; i < text.size();) {
    const unsigned char c = text[i];
    if (std::isdigit(c) || c == '.') {
      while (i < text.size() && (std::isalnum(static_cast<unsigned char>(text[i])) || text[i] == '.' ||
                                 ((text[i] == '-' || text[i] == '+') && (text[i - 1] == 'e' || text[i - 1] == 'E'))))
        ++i;
      continue;
    }
    if (std::isalpha(c) || c == '_') {
      const size_t begin = i;
      while (i < text.size() && (std::isalnum(static_cast<unsigned char>(text[i])) || text[i] == '_')) ++i;
      const bool qualified = begin >= 2 && text[begin - 1] == ':' && text[begin - 2] == ':';
      if (!qualified) f(begin, i);
      continue;
    }
    ++i;
  }
}

bool reads(const std::string& text, const char* array) {
  const std::string a = array;
  for (size_t at = text.find(a + "["); at != std::string::npos; at = text.find(a + "[", at + 1))
    if (at == 0 || !(std::isalnum(static_cast<unsigned char>(text[at - 1])) || text[at - 1] == '_')) return true;
  return false;
}

}  // namespace

std::string split_kernel(const std::string& name, const std::string& body, size_t part_bytes) {
  std::vector<Statement> statements;
  {
    std::istringstream in(body);
    std::string line;
    size_t bytes = 0;
    int part = 0;
    while (std::getline(in, line)) {
      if (line.empty()) continue;
      if (bytes > part_bytes) {
        ++part;
        bytes = 0;
      }
      statements.push_back(parse_statement(line));
      statements.back().part = part;
      bytes += line.size() + 1;
    }
  }
  const int parts = statements.empty() ? 0 : statements.back().part + 1;

  // Values defined in one part and used in a later one go to the workspace.
  std::unordered_map<std::string, int> defined_in;  // name -> statement
  std::unordered_map<std::string, int> slot;        // name -> workspace index
  for (size_t k = 0; k < statements.size(); ++k) {
    const Statement& st = statements[k];
    for_each_identifier(st.value, [&](size_t b, size_t e) {
      const std::string id = st.value.substr(b, e - b);
      auto it = defined_in.find(id);
      if (it != defined_in.end() && statements[it->second].part != st.part && !slot.count(id)) {
        const int index = static_cast<int>(slot.size());
        slot.emplace(id, index);
      }
    });
    if (!st.name.empty()) defined_in.emplace(st.name, static_cast<int>(k));
  }

  std::ostringstream s;
  s << "// " << name << " in " << parts << " parts; " << slot.size() << " values pass between parts.\n";
  s << "namespace {\n";
  if (!slot.empty()) s << "thread_local double " << name << "_values[" << slot.size() << "];\n";
  size_t k = 0;
  for (int part = 0; part < parts; ++part) {
    std::ostringstream code;
    bool uses_values = false, writes_out = false;
    for (; k < statements.size() && statements[k].part == part; ++k) {
      const Statement& st = statements[k];
      if (st.verbatim) {
        code << st.value << "\n";
        writes_out = true;
        continue;
      }
      std::string value;
      size_t last = 0;
      for_each_identifier(st.value, [&](size_t b, size_t e) {
        auto it = slot.find(st.value.substr(b, e - b));
        if (it == slot.end()) return;
        value += st.value.substr(last, b - last) + "t[" + std::to_string(it->second) + "]";
        last = e;
        uses_values = true;
      });
      value += st.value.substr(last);
      if (st.name.empty()) {
        code << "  " << st.lhs << " = " << value << ";\n";
        writes_out = true;
      } else if (auto it = slot.find(st.name); it != slot.end()) {
        code << "  t[" << it->second << "] = " << value << ";  // " << st.name << "\n";
        uses_values = true;
      } else {
        code << "  const double " << st.name << " = " << value << ";\n";
      }
    }
    const std::string text = code.str();
    const bool any_arg = reads(text, "q") || reads(text, "qd") || reads(text, "qdd") || reads(text, "u") || reads(text, "p") ||
                         reads(text, "lambda");
    s << "[[gnu::noinline]] void " << name << "_part" << part << "(const biodyn::KernelArgs&" << (any_arg ? " args" : "")
      << ", double*" << (uses_values ? " t" : "") << ", double*" << (writes_out ? " out" : "") << ") {\n";
    for (const char* a : {"q", "qd", "qdd", "u", "p", "lambda"})
      if (reads(text, a)) s << "  const double* " << a << " = args." << a << ";\n";
    s << text << "}\n";
  }
  s << "}  // namespace\n\n";
  s << "void " << name << "(const biodyn::KernelArgs& args, double* out) {\n";
  s << "  double* t = " << (slot.empty() ? "nullptr" : name + "_values") << ";\n";
  for (int part = 0; part < parts; ++part) s << "  " << name << "_part" << part << "(args, t, out);\n";
  s << "}\n\n";
  return s.str();
}

}  // namespace biodyn::gen
