// Lists of names a user gives (scenarios, solvers): the first one given twice.
#pragma once

#include <set>
#include <string>
#include <vector>

namespace armplan {

// The first name that appears a second time in `names`, or "" if none does.
inline std::string first_duplicate(const std::vector<std::string>& names) {
  std::set<std::string> seen;
  for (const std::string& n : names)
    if (!seen.insert(n).second) return n;
  return "";
}

}  // namespace armplan
