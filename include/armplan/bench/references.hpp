// Best-known reference values per problem instance (COCO's f_opt for this
// problem): the fitness, the point, how it was found, verified on the dense
// grid. Stored as JSON in the repo (suites/armplan-v1-references.json), made
// by `armplan references` (a long multi-seed run of the strongest methods),
// re-checked on load (x re-evaluated: the fitness must agree and the point
// pass verification, else an error), improved by `bench --update-references`
// when a verified run beats an entry.
#pragma once

#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "armplan/bench/bench.hpp"

namespace armplan::bench {

struct Reference {
  double fitness = 0;
  std::vector<double> x;
  std::string solver;
  std::uint64_t seed = 0;
  long budget = 0;
};
using References = std::map<std::string, Reference>;  // by scenario (instance id)

// Reads and re-checks every entry (the stored fitness re-evaluated, the
// point within the bounds and verified on the dense grid, no instance
// twice); throws InputError naming the file, the instance and what
// disagrees. A missing file is an error, or an empty set where the caller
// is to make it (`may_be_missing`: --update-references).
References load_references(const std::string& path, bool may_be_missing = false);
// The same from the file's text (`path` names it in messages).
References parse_references(const std::string& text, const std::string& path);
void save_references(const std::string& path, const References& refs);

// Entries of `refs` that a verified run of `runs` beats (strictly lower
// fitness), or that have none yet: the improved set and how many changed.
int improve_references(References& refs, const std::vector<RunRecord>& runs);

}  // namespace armplan::bench
