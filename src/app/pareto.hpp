// `armplan pareto`: the trade-off front between the time t_T and the path
// cost P = f_q + f_c (the paper's effort terms, joint travel plus Cartesian
// length), every point feasible on the dense grid (torque limits, clearance).
//
//  - epsilon-constraint sweep: the time-optimal end (minimize t_T, Ipopt from
//    the weighted-sum optimum), the path-optimal end (minimize P + 0.01 t_T,
//    no deadline), and between them a ladder of deadlines T: minimize
//    P + 0.01 t_T subject to t_T <= T (Scenario::max_time; the small time
//    term is the augmented epsilon-constraint's: no weakly efficient
//    points), from the longest T down, each
//    warm-started from its neighbour's point (durations scaled into the
//    deadline) and polished by Ipopt, with the exchange method;
//  - beside it, pagmo's NSGA-II and MOEA/D on (t_T, P + penalties) with as
//    many calls as the sweep made (its start included);
//  - the paper's weights' optimum (f = f_ot + 2 P + t_T; `hybrid`), marked.
// Each set is filtered to its verified, non-dominated points; its
// hypervolume is taken against one reference point for all.
#pragma once

#include <array>
#include <cstdint>
#include <limits>
#include <string>
#include <vector>

#include "armplan/trajectory/scenario.hpp"

namespace armplan {

struct FrontPoint {
  std::string method;  // time-optimal, epsilon, path-optimal, nsga2, moead, paper-weights
  double deadline = std::numeric_limits<double>::infinity();  // epsilon: its T
  double t_T = 0, path_cost = 0, f_q = 0, f_c = 0;
  double fitness = 0;  // the paper fitness with the scenario's own weights
  double peak_torque_ratio = 0, min_clearance = 0;
  bool verified = false;
  long calls = 0;  // what finding it cost (problem calls)
  std::vector<double> x;
};

struct ParetoOptions {
  int points = 12;        // of the epsilon-constraint sweep, both ends included
  std::uint64_t seed = 1;
  int population = 52;    // NSGA-II and MOEA/D
  bool evolutionary = true;  // run NSGA-II and MOEA/D beside the sweep
};

struct ParetoResult {
  FrontPoint weighted;                  // the paper weights' optimum
  std::vector<FrontPoint> epsilon;      // verified, non-dominated, by t_T
  std::vector<FrontPoint> nsga2, moead;  // likewise
  long epsilon_calls = 0;               // the sweep's calls, its start included
  long evolutionary_evaluations = 0;    // each of NSGA-II and MOEA/D
  std::array<double, 2> reference{};    // hypervolume reference (t_T, P)
  double hv_epsilon = 0, hv_nsga2 = 0, hv_moead = 0;
};

// Throws InputError when a solver it needs (hybrid, ipopt; pagmo for the
// evolutionary sets) is not built.
ParetoResult pareto_front(const Scenario& scenario, const ParetoOptions& options);

// The indices of the points no other point dominates (minimization of both;
// of equal points the first), in input order.
std::vector<size_t> non_dominated(const std::vector<std::array<double, 2>>& points);

// The area dominated by `points` and bounded by `reference` (minimization;
// points not below the reference in both count for nothing).
double hypervolume_2d(std::vector<std::array<double, 2>> points, const std::array<double, 2>& reference);

class OutputDir;

// front.csv, front.json, front.dat and front.gp of a result, committed to
// `out` together; then front.svg / .png by gnuplot when it is there.
// Returns the files written.
std::vector<std::string> write_pareto(const ParetoResult& result, const std::string& scenario_name,
                                      OutputDir& out);

}  // namespace armplan
