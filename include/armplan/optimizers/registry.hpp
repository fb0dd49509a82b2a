// Solvers by name. An entry is a name ("ga") or a family prefix ending in ':'
// ("nlopt:") whose factory takes the full name ("nlopt:LN_COBYLA").
#pragma once

#include <functional>
#include <memory>
#include <shared_mutex>
#include <string>
#include <vector>

#include "armplan/optimizers/optimizer.hpp"

namespace armplan {

// Entries may be added while others look solvers up (a solver registered
// from Python or from a program that links armplan): lookups and additions
// are serialized by the registry's own lock.
class Registry {
 public:
  using Factory = std::function<std::unique_ptr<Optimizer>(const std::string& name)>;

  Registry() = default;
  Registry(const Registry&) = delete;
  Registry& operator=(const Registry&) = delete;

  // `names` lists every concrete name the entry answers to (for `armplan list`).
  // Throws InputError when `key` (or a name it lists) is taken, unless
  // `replace`: then the entry of that key is replaced.
  void add(const std::string& key, const std::string& description,
           std::vector<std::string> names, Factory factory, bool replace = false);
  // Whether `name` is answered by some entry.
  bool contains(const std::string& name) const;
  // Throws InputError listing the valid names when `name` is unknown.
  std::unique_ptr<Optimizer> create(const std::string& name) const;

  struct Listing {
    std::string name, description;
  };
  std::vector<Listing> list() const;

 private:
  struct Entry {
    std::string key, description;
    std::vector<std::string> names;
    Factory factory;
  };
  const Entry* find(const std::string& name) const;
  mutable std::shared_mutex mutex_;
  std::vector<Entry> entries_;
};

// Registers "random": uniform random sampling in the bounds, the baseline.
void register_random_search(Registry& registry);

}  // namespace armplan
