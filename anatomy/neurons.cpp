#include "anatomy/neurons.hpp"

#include <algorithm>
#include <cctype>
#include <cstring>

namespace lockworm::anatomy {

std::string neuron_class(std::string_view name) {
  // The motor circuit's units: DB_u3 and the like.
  if (const std::size_t underscore = name.find('_'); underscore != std::string_view::npos && underscore > 0)
    return std::string(name.substr(0, underscore));
  std::string n(name);
  // Numbered ventral-cord motor neurons: DA1, DA01, VB11, AS3, VC4.
  static const char* const kNumbered[] = {"AS", "DA", "DB", "DD", "VA", "VB", "VC", "VD"};
  for (const char* prefix : kNumbered) {
    const std::string_view p(prefix);
    const auto digit = [](char c) { return c >= '0' && c <= '9'; };
    if (n.size() > p.size() && n.starts_with(p) &&
        std::all_of(n.begin() + static_cast<std::ptrdiff_t>(p.size()), n.end(), digit))
      return std::string(p);
  }
  // Pharyngeal pairs are short: I1L, M2R, MCL.
  const bool left_or_right = !n.empty() && (n.back() == 'L' || n.back() == 'R');
  const bool pharyngeal =
      n.size() == 3 && (n[0] == 'I' || n[0] == 'M') && ((n[1] >= '0' && n[1] <= '9') || n[1] == 'C');
  if (left_or_right && pharyngeal) return n.substr(0, 2);
  // Somatic classes are three characters (AVA, RMD, IL1); the suffixes are
  // L/R (bilateral) and D/V (radial): AVAL, RMDDL, RMED, IL1VR, SABD.
  if (n.size() > 3 && (n.back() == 'L' || n.back() == 'R')) n.pop_back();
  if (n.size() > 3 && (n.back() == 'D' || n.back() == 'V')) n.pop_back();
  return n;
}

// A neuron belongs to a class when its name is the class followed only by
// side letters (L, R, D, V), digits or a motor-circuit unit tag (_u<k>).
bool in_class(const std::string& name, const std::string& cls) {
  if (name.size() < cls.size() || name.compare(0, cls.size(), cls) != 0) return false;
  std::string rest = name.substr(cls.size());
  if (rest.rfind("_u", 0) == 0) rest = rest.substr(2);
  return std::all_of(rest.begin(), rest.end(),
                     [](char ch) { return std::isdigit(static_cast<unsigned char>(ch)) || std::strchr("LRDV", ch); });
}

}  // namespace lockworm::anatomy
