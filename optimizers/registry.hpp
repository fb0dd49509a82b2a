// Solvers by name. An entry is a name ("ga") or a family prefix ending in ':'
// ("nlopt:") whose factory takes the full name ("nlopt:LN_COBYLA").
#pragma once

#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "optimizers/optimizer.hpp"

namespace armplan {

class Registry {
 public:
  using Factory = std::function<std::unique_ptr<Optimizer>(const std::string& name)>;

  // `names` lists every concrete name the entry answers to (for `armplan list`).
  void add(const std::string& key, const std::string& description,
           std::vector<std::string> names, Factory factory);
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
  std::vector<Entry> entries_;
};

// Registers "random": uniform random sampling in the bounds, the baseline.
void register_random_search(Registry& registry);

}  // namespace armplan
