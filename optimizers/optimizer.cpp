#include "optimizers/optimizer.hpp"

#include <omp.h>

#include <cmath>
#include <exception>
#include <thread>

#include "optimizers/parallel.hpp"
#include "optimizers/registry.hpp"
#include "problem/scenario.hpp"

namespace armplan {

const char* to_string(Status s) {
  switch (s) {
    case Status::converged: return "converged";
    case Status::budget_exhausted: return "budget_exhausted";
    case Status::stalled: return "stalled";
    case Status::infeasible: return "infeasible";
    case Status::failed: return "failed";
  }
  return "unknown";
}

std::string param_text(const RunOptions& o, const std::string& key,
                       const std::string& fallback) {
  auto it = o.params.find(key);
  return it == o.params.end() ? fallback : it->second;
}

double param_number(const RunOptions& o, const std::string& key, double fallback) {
  auto it = o.params.find(key);
  if (it == o.params.end()) return fallback;
  try {
    size_t used = 0;
    const double v = std::stod(it->second, &used);
    if (used == it->second.size() && std::isfinite(v)) return v;
  } catch (...) {
  }
  throw InputError("solver parameter '" + key + "': expected a number, got '" + it->second + "'");
}

long param_integer(const RunOptions& o, const std::string& key, long fallback) {
  auto it = o.params.find(key);
  if (it == o.params.end()) return fallback;
  try {
    size_t used = 0;
    const long v = std::stol(it->second, &used);
    if (used == it->second.size()) return v;
  } catch (...) {
  }
  throw InputError("solver parameter '" + key + "': expected a whole number, got '" +
                   it->second + "'");
}

void Registry::add(const std::string& key, const std::string& description,
                   std::vector<std::string> names, Factory factory) {
  entries_.push_back({key, description, std::move(names), std::move(factory)});
}

std::unique_ptr<Optimizer> Registry::create(const std::string& name) const {
  for (const Entry& e : entries_) {
    const bool family = !e.key.empty() && e.key.back() == ':';
    if (e.key == name || (family && name.size() > e.key.size() && name.rfind(e.key, 0) == 0))
      return e.factory(name);
  }
  std::string valid;
  for (const Listing& l : list()) valid += (valid.empty() ? "" : ", ") + l.name;
  throw InputError("unknown solver '" + name + "'; valid solvers: " + valid);
}

std::vector<Registry::Listing> Registry::list() const {
  std::vector<Listing> out;
  for (const Entry& e : entries_)
    for (const std::string& n : e.names) out.push_back({n, e.description});
  return out;
}

size_t pick_best(const Problem& problem, const std::vector<Candidate>& candidates) {
  size_t best = 0;
  bool best_ok = false;
  for (size_t k = 0; k < candidates.size(); ++k) {
    const Candidate& c = candidates[k];
    if (!c.x || c.x->empty()) continue;
    const bool ok = std::isfinite(c.f) && problem.acceptable(c.x->data());
    const Candidate& b = candidates[best];
    const bool b_empty = !b.x || b.x->empty();
    if (b_empty || (ok && !best_ok) || (ok == best_ok && c.f < b.f)) {
      best = k;
      best_ok = ok;
    }
  }
  return best;
}

int hardware_threads() {
  const unsigned n = std::thread::hardware_concurrency();
  return n == 0 ? 1 : static_cast<int>(n);
}

std::vector<double> evaluate_fitness_batch(const Problem& problem,
                                           const std::vector<std::vector<double>>& xs,
                                           int threads) {
  std::vector<double> f(xs.size());
  const long count = static_cast<long>(xs.size());
  if (threads <= 1) {
    for (long i = 0; i < count; ++i) f[i] = problem.fitness(xs[i].data());
    return f;
  }
  // An exception may not leave an OpenMP region: keep the first, rethrow after.
  std::exception_ptr error;
#pragma omp parallel for num_threads(threads) schedule(dynamic, 4)
  for (long i = 0; i < count; ++i) {
    try {
      f[i] = problem.fitness(xs[i].data());
    } catch (...) {
#pragma omp critical(armplan_batch_error)
      if (!error) error = std::current_exception();
    }
  }
  if (error) std::rethrow_exception(error);
  return f;
}

}  // namespace armplan
