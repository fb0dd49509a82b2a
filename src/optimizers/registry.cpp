#include "armplan/optimizers/registry.hpp"

namespace armplan {

void Registry::add(const std::string& key, const std::string& description,
                   std::vector<std::string> names, Factory factory, bool replace) {
  if (key.empty() || key.find('>') != std::string::npos || key.find(',') != std::string::npos ||
      key.find_first_of(" \t\n") != std::string::npos)
    throw InputError("solver name '" + key + "': must be non-empty, without '>', ',' or spaces");
  if (!factory) throw InputError("solver '" + key + "': no factory given");
  std::unique_lock lock(mutex_);
  for (Entry& e : entries_) {
    if (e.key != key) continue;
    if (!replace) throw InputError("solver '" + key + "' is already registered");
    e = {key, description, std::move(names), std::move(factory)};
    return;
  }
  // A new exact name must not be answered already (by a family prefix).
  if (!replace && find(key))
    throw InputError("solver '" + key + "' is already answered by another registry entry");
  entries_.push_back({key, description, std::move(names), std::move(factory)});
}

const Registry::Entry* Registry::find(const std::string& name) const {
  for (const Entry& e : entries_) {
    const bool family = !e.key.empty() && e.key.back() == ':';
    if (e.key == name || (family && name.size() > e.key.size() && name.rfind(e.key, 0) == 0))
      return &e;
  }
  return nullptr;
}

bool Registry::contains(const std::string& name) const {
  std::shared_lock lock(mutex_);
  return find(name) != nullptr;
}

std::unique_ptr<Optimizer> Registry::create(const std::string& name) const {
  Factory factory;
  {
    std::shared_lock lock(mutex_);
    if (const Entry* e = find(name)) factory = e->factory;
  }
  if (factory) return factory(name);
  std::string valid;
  for (const Listing& l : list()) valid += (valid.empty() ? "" : ", ") + l.name;
  throw InputError("unknown solver '" + name + "'; valid solvers: " + valid);
}

std::vector<Registry::Listing> Registry::list() const {
  std::shared_lock lock(mutex_);
  std::vector<Listing> out;
  for (const Entry& e : entries_)
    for (const std::string& n : e.names) out.push_back({n, e.description});
  return out;
}

}  // namespace armplan
