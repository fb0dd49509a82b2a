// What a problem may offer beyond Problem's generic contract, each an
// interface of its own: a problem implements it beside Problem, and a solver
// that uses it asks for it (capability<T>(problem): null when the problem
// has none). The trajectory problem has all three.
#pragma once

#include <memory>
#include <vector>

#include "armplan/core/problem.hpp"

namespace armplan {

// Constraints meant to hold at every instant, sampled at finitely many: the
// exchange method (Optimizer::minimize) adds rows where a point is worst
// between the samples.
class SemiInfinite {
 public:
  virtual ~SemiInfinite() = default;

  // A smooth form whose constraints sample a condition meant to hold
  // everywhere (the trajectory problem: torque and clearance at every
  // instant, sampled at the criteria samples) can be satisfied at its
  // samples and violated between them. exchange(x, exact) returns this
  // problem with constraint rows added where x is worst between the samples
  // (and the rows this problem had added before), or null when there is
  // nothing to add (x passes, or the rounds are used up). Where x fails
  // acceptable() (exact false) or, stricter, where it breaks the conditions
  // themselves by more than a solver's precision (exact true: a point may
  // pass acceptable(), whose tolerance lets a limit be exceeded slightly,
  // and still have rows to add). The returned problem is a view: every
  // evaluation of it is counted and logged as one of the problem the first
  // view was made from too, so a run's budget and log see it. Uncounted (a
  // dense scan, like acceptable()).
  virtual std::unique_ptr<Problem> exchange(const double* x, bool exact) const = 0;
  // The rows the views `from` added (each made by exchange() from this
  // problem or from a view of it) on one fresh view of this problem: the
  // union of their points, its exchange rounds counted from 0 again; with
  // `near` points, only the points where some row is within `within` of its
  // limit (value >= -within) at one of them (the exchange method's drop of
  // inactive rows: without it the rows of many runs pile up, each point as
  // dear as a sample). For a run that shares what earlier runs found between
  // the samples (the hybrid's screening runs). Uncounted. Null when no point
  // is left beyond this problem's own.
  virtual std::unique_ptr<Problem> with_rows_of(const std::vector<const Problem*>& from,
                                                const std::vector<const double*>& near,
                                                double within) const = 0;
  // A view of this problem whose smooth form keeps its limits with a
  // relative margin to spare that the problem chooses just beyond its
  // exchange rounds' precision, at its samples, at the rows it has and at
  // the rows its rounds add, and whose rounds add a row wherever a point is
  // over the tightened limit. Its fitness, acceptable() and verification are
  // this problem's. For a last solve where a solver's precision leaves the
  // answer over a limit and no retiming keeps it (Retimable). Charged to
  // this problem like an exchange() view; null if it has no such view.
  virtual std::unique_ptr<Problem> tightened() const = 0;
};

// Limits that a slower traversal of the same answer may keep.
class Retimable {
 public:
  struct Retimed {
    std::vector<double> x;
    double alpha = 1;
  };
  virtual ~Retimable() = default;

  // x slowed down just enough to keep its limits themselves on the dense
  // grid of acceptable(), not only within that check's tolerance: the same
  // path in time scaled by the smallest factor alpha >= 1 found (to 1e-9
  // relative) at which it keeps them, with alpha, or x itself with alpha 1
  // if it keeps them already. A slower traversal of the same path keeps its
  // positions (and so its clearance) and scales its velocities by 1/alpha,
  // its accelerations by 1/alpha^2 and the torque's dynamic part with them
  // (Hollerbach's dynamic time scaling). Empty x when no alpha up to
  // max_alpha keeps them (the peak is held by gravity, or a bound or a
  // deadline comes first). Uncounted (dense scans, like acceptable()).
  virtual Retimed within_limits(const double* x, double max_alpha) const = 0;
};

// A subspace the problem suggests a global search try on its own
// (PinnedGenes is the view that searches it).
class Collapsible {
 public:
  // A gene pinned to a value.
  struct Pin {
    int gene = 0;
    double value = 0;
  };
  virtual ~Collapsible() = default;

  // For the trajectory problem the first segment collapsed: the first via
  // posture pinned at the start posture and the first segment time at its
  // lower bound, so the rest of the motion starts, almost at once, with the
  // first via point's velocity. The best known answers of the obstacle
  // instances lie next to it, where the global stages rarely land
  // (docs/hybrid.md).
  virtual std::vector<Pin> collapsed_start() const = 0;
};

// The capability C of `problem`, null if it has none.
template <typename C>
const C* capability(const Problem& problem) {
  return dynamic_cast<const C*>(&problem);
}

}  // namespace armplan
