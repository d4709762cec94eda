#include "biodyn/input/suggest.hpp"

#include <algorithm>
#include <cctype>

namespace biodyn::input {
namespace {

// Optimal string alignment distance (insert, delete, substitute, swap two
// neighbours), ignoring case.
size_t distance(std::string_view a, std::string_view b) {
  const auto lower = [](char c) { return static_cast<char>(std::tolower(static_cast<unsigned char>(c))); };
  const size_t n = a.size(), m = b.size();
  std::vector<std::vector<size_t>> d(n + 1, std::vector<size_t>(m + 1));
  for (size_t i = 0; i <= n; ++i) d[i][0] = i;
  for (size_t j = 0; j <= m; ++j) d[0][j] = j;
  for (size_t i = 1; i <= n; ++i)
    for (size_t j = 1; j <= m; ++j) {
      const size_t cost = lower(a[i - 1]) == lower(b[j - 1]) ? 0 : 1;
      d[i][j] = std::min({d[i - 1][j] + 1, d[i][j - 1] + 1, d[i - 1][j - 1] + cost});
      if (i > 1 && j > 1 && lower(a[i - 1]) == lower(b[j - 2]) && lower(a[i - 2]) == lower(b[j - 1]))
        d[i][j] = std::min(d[i][j], d[i - 2][j - 2] + 1);
    }
  return d[n][m];
}

}  // namespace

std::vector<std::string> suggest(std::string_view name, const std::vector<std::string>& candidates, size_t max) {
  if (name.empty() || name.size() > 200) return {};
  // Near enough: a third of the name's letters wrong (at least 1, 2 from 5
  // letters), or the name is the start of a candidate ("rowing" -> rowing_legs).
  const size_t allowed = std::max<size_t>(name.size() >= 5 ? 2 : 1, name.size() / 3);
  std::vector<std::pair<size_t, std::string>> scored;
  for (const auto& c : candidates) {
    if (c == name) continue;
    size_t d = distance(name, c);
    const bool prefix = name.size() >= 3 && c.size() > name.size() && c.compare(0, name.size(), name) == 0;
    if (prefix) d = std::min(d, allowed);
    if (d <= allowed && std::none_of(scored.begin(), scored.end(), [&](const auto& s) { return s.second == c; }))
      scored.emplace_back(d, c);
  }
  std::stable_sort(scored.begin(), scored.end(), [](const auto& x, const auto& y) { return x.first < y.first; });
  // Only the closest: thet4 is theta4, not also theta1.
  std::vector<std::string> out;
  for (const auto& s : scored) {
    if (out.size() >= max || s.first > scored.front().first) break;
    out.push_back(s.second);
  }
  return out;
}

std::string hint(std::string_view name, const std::vector<std::string>& candidates) {
  const std::vector<std::string> close = suggest(name, candidates);
  if (!close.empty()) {
    std::string out = " (did you mean ";
    for (size_t i = 0; i < close.size(); ++i)
      out += (i == 0 ? "" : i + 1 == close.size() ? " or " : ", ") + close[i];
    return out + "?)";
  }
  if (candidates.empty()) return "; there are none";
  std::string out = "; expected one of: ";
  for (size_t i = 0; i < candidates.size() && i < 12; ++i) out += (i ? ", " : "") + candidates[i];
  if (candidates.size() > 12) out += ", ... (" + std::to_string(candidates.size()) + " in all)";
  return out;
}

}  // namespace biodyn::input
