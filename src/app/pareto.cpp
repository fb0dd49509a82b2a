#include "app/pareto.hpp"

#include "app/plot.hpp"
#include "util/outputs.hpp"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <iomanip>
#include <memory>
#include <sstream>

#include <nlohmann/json.hpp>

#include "armplan/solvers/solvers.hpp"
#include "app/plot.hpp"
#include "armplan/solution/solution.hpp"
#include "armplan/optimizers/chain.hpp"
#include "armplan/trajectory/trajectory_problem.hpp"

namespace armplan {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
// The augmented epsilon-constraint (cf. AUGMECON): the sweep minimizes
// P + rho t_T, so that of two paths of equal cost the faster is taken (no
// weakly efficient points) and Ipopt's problem is not degenerate in the
// durations where the deadline does not bind (with rho = 0 or 1e-3 its
// path-optimal run from paper-obstacle's optimum ended at the budget
// without a verified improvement; with 1e-2 it converged).
constexpr double rho = 1e-2;

// The scenario with other weights (f_ot, f_q, f_c, t_T) and a deadline.
Scenario variant(const Scenario& base, std::array<double, 4> weights, double max_time = kInf) {
  Scenario s = base;
  for (int k = 0; k < 4; ++k) s.weights[k] = weights[k];
  s.max_time = max_time;
  validate(s, "pareto: scenario '" + base.name + "'");
  return s;
}

// A point as the front sees it: its criteria and paper fitness on `paper`
// (the scenario's own weights), the dense check on `check` (the problem it
// was found on: its deadline, if any, included).
FrontPoint measured(const TrajectoryProblem& paper, const TrajectoryProblem& check,
                    const std::vector<double>& x, const std::string& method, long calls) {
  FrontPoint p;
  p.method = method;
  p.deadline = check.scenario().max_time;
  p.x = x;
  p.calls = calls;
  const Criteria c = paper.criteria(x.data());
  p.t_T = c.t_T;
  p.f_q = c.f_q;
  p.f_c = c.f_c;
  p.path_cost = c.f_q + c.f_c;
  p.fitness = c.fitness;
  const Verification v = check.verify(x.data());
  p.peak_torque_ratio = v.peak_torque_ratio;
  p.min_clearance = v.min_clearance;
  p.verified = v.feasible && std::isfinite(c.fitness);
  return p;
}

// x with its segment durations scaled by `a` (and the via velocities by
// 1 / a, the same path in space), clamped into the bounds.
std::vector<double> rescaled(const TrajectoryProblem& p, std::vector<double> x, double a) {
  const Layout& L = p.layout();
  for (int i = L.times(); i < L.times() + L.via_points + 1; ++i) x[i] *= a;
  for (int i = L.velocities(); i < L.velocities() + L.joints * L.via_points; ++i) x[i] /= a;
  for (int i = 0; i < p.dimension(); ++i) x[i] = std::clamp(x[i], p.lower()[i], p.upper()[i]);
  return x;
}

std::vector<FrontPoint> front_of(std::vector<FrontPoint> points) {
  std::vector<FrontPoint> ok;
  for (FrontPoint& p : points)
    if (p.verified) ok.push_back(std::move(p));
  std::vector<std::array<double, 2>> v;
  for (const FrontPoint& p : ok) v.push_back({p.t_T, p.path_cost});
  std::vector<FrontPoint> out;
  for (size_t i : non_dominated(v)) out.push_back(ok[i]);
  std::sort(out.begin(), out.end(), [](const auto& a, const auto& b) { return a.t_T < b.t_T; });
  return out;
}

double hv(const std::vector<FrontPoint>& f, const std::array<double, 2>& ref) {
  std::vector<std::array<double, 2>> v;
  for (const FrontPoint& p : f) v.push_back({p.t_T, p.path_cost});
  return hypervolume_2d(v, ref);
}

}  // namespace

std::vector<size_t> non_dominated(const std::vector<std::array<double, 2>>& pts) {
  std::vector<size_t> out;
  for (size_t i = 0; i < pts.size(); ++i) {
    bool dominated = false;
    for (size_t j = 0; j < pts.size() && !dominated; ++j) {
      if (j == i) continue;
      const bool no_worse = pts[j][0] <= pts[i][0] && pts[j][1] <= pts[i][1];
      const bool better = pts[j][0] < pts[i][0] || pts[j][1] < pts[i][1];
      dominated = no_worse && (better || j < i);  // of equal points the first stays
    }
    if (!dominated) out.push_back(i);
  }
  return out;
}

double hypervolume_2d(std::vector<std::array<double, 2>> pts, const std::array<double, 2>& ref) {
  std::vector<std::array<double, 2>> in;
  for (const auto& p : pts)
    if (p[0] < ref[0] && p[1] < ref[1]) in.push_back(p);
  std::sort(in.begin(), in.end());
  double area = 0, ceiling = ref[1];  // sweep by the first objective
  for (const auto& p : in) {
    if (p[1] >= ceiling) continue;  // dominated
    area += (ref[0] - p[0]) * (ceiling - p[1]);
    ceiling = p[1];
  }
  return area;
}

ParetoResult pareto_front(const Scenario& base, const ParetoOptions& o) {
  if (o.points < 2) throw InputError("--points: at least 2 (the two ends), got " + std::to_string(o.points));
  const Registry& reg = default_registry();
  if (!reg.contains("hybrid") || !reg.contains("ipopt"))
    throw InputError("pareto: needs the solvers 'hybrid' and 'ipopt' (this armplan was built without NLopt or Ipopt)");
  ParetoResult res;
  const TrajectoryProblem paper(base);
  auto ipopt = [&](const TrajectoryProblem& p, const std::vector<double>& x0) {
    RunOptions ro;
    ro.x0 = x0;
    ro.seed = o.seed;
    const Result r = make_solver(reg, "ipopt")->minimize(p, ro);
    res.epsilon_calls += r.calls.total();
    return r;
  };

  // The paper weights' optimum: the start of everything.
  RunOptions ro;
  ro.seed = o.seed;
  const Result w = make_solver(reg, "hybrid")->minimize(paper, ro);
  res.epsilon_calls += w.calls.total();
  res.weighted = measured(paper, paper, w.x, "paper-weights", w.calls.total());

  std::vector<FrontPoint> sweep;
  // The time-optimal end: minimize t_T subject to the torque limits and
  // clearance (f = f_ot + t_T for the keep-start rule).
  const TrajectoryProblem fastest(variant(base, {1, 0, 0, 1}));
  const Result tr = ipopt(fastest, w.x);
  sweep.push_back(measured(paper, paper, tr.x, "time-optimal", tr.calls.total()));
  // The path-optimal end: minimize P, no deadline.
  const TrajectoryProblem shortest(variant(base, {1, 1, 1, rho}));
  const Result pr = ipopt(shortest, w.x);
  FrontPoint path_end = measured(paper, paper, pr.x, "path-optimal", pr.calls.total());
  const double t_lo = sweep.front().t_T, t_hi = path_end.t_T;
  // The weighted-sum optimum is a point of the front (the scalarization's
  // minimum), found by the sweep's start.
  sweep.push_back(res.weighted);
  // The ladder, from the longest deadline down, each from its neighbour;
  // spaced quadratically: denser near the time-optimal end, where the front
  // is steep (the path cost is flat once the torque limits stop binding).
  std::vector<double> x = pr.x;
  for (int k = o.points - 2; k >= 1 && t_hi > t_lo; --k) {
    const double u = static_cast<double>(k) / (o.points - 1);
    const double T = t_lo + (t_hi - t_lo) * u * u;
    const TrajectoryProblem eps(variant(base, {1, 1, 1, rho}, T));
    const double t_now = paper.criteria(x.data()).t_T;
    const std::vector<double> x0 = t_now > T ? rescaled(eps, x, T / t_now * (1 - 1e-9)) : x;
    const Result r = ipopt(eps, x0);
    FrontPoint p = measured(paper, eps, r.x, "epsilon", r.calls.total());
    if (p.verified) x = r.x;
    sweep.push_back(std::move(p));
  }
  sweep.push_back(std::move(path_end));
  res.epsilon = front_of(sweep);

  if (o.evolutionary) {
    // (t_T, P + penalties): f_ot (excess torque at the criteria samples)
    // and a collision or an unreachable final posture priced far above any
    // feasible path.
    const std::function<std::array<double, 2>(const double*)> objectives = [&](const double* y) {
      const Criteria c = paper.criteria(y);
      if (!c.reachable) return std::array<double, 2>{c.t_T, 1e4 * (1 + c.elbow_excess)};
      double p = c.f_q + c.f_c + 100 * c.f_ot;
      if (c.collision) p += 1e3 + 1e3 * c.penetration;
      return std::array<double, 2>{c.t_T, p};
    };
    res.evolutionary_evaluations = res.epsilon_calls;
    for (const char* algo : {"nsga2", "moead"}) {
      std::vector<FrontPoint> pts;
      for (const auto& y : evolve_two_objectives(algo, paper.lower(), paper.upper(), objectives,
                                                 res.epsilon_calls, o.population, o.seed))
        pts.push_back(measured(paper, paper, y, algo, 0));
      (std::string(algo) == "nsga2" ? res.nsga2 : res.moead) = front_of(pts);
    }
  }
  // One reference point for every set: 10% beyond the sweep's extremes.
  double t_max = 0, p_max = 0;
  for (const FrontPoint& p : res.epsilon) {
    t_max = std::max(t_max, p.t_T);
    p_max = std::max(p_max, p.path_cost);
  }
  res.reference = {1.1 * t_max, 1.1 * p_max};
  res.hv_epsilon = hv(res.epsilon, res.reference);
  res.hv_nsga2 = hv(res.nsga2, res.reference);
  res.hv_moead = hv(res.moead, res.reference);
  return res;
}

std::vector<std::string> write_pareto(const ParetoResult& r, const std::string& scenario,
                                      OutputDir& out) {
  std::vector<std::string> written;
  const std::string dir = out.path().string();
  std::string dat_text, gp_text;  // the figure's data and script
  {
    std::ostringstream csv;
    csv << std::setprecision(10)
        << "method,deadline,t_T,path_cost,f_q,f_c,fitness,peak_torque_ratio,min_clearance,"
           "verified,calls,x\n";
    auto row = [&](const FrontPoint& p) {
      csv << p.method << "," << (std::isfinite(p.deadline) ? std::to_string(p.deadline) : "")
          << "," << p.t_T << "," << p.path_cost << "," << p.f_q << "," << p.f_c << ","
          << p.fitness << "," << p.peak_torque_ratio << "," << p.min_clearance << ","
          << (p.verified ? 1 : 0) << "," << p.calls << ",\"";
      for (size_t i = 0; i < p.x.size(); ++i) csv << (i ? " " : "") << p.x[i];
      csv << "\"\n";
    };
    row(r.weighted);
    for (const auto* set : {&r.epsilon, &r.nsga2, &r.moead})
      for (const FrontPoint& p : *set) row(p);
    out.stage("front.csv", csv.str());

    auto point_json = [](const FrontPoint& p) {
      nlohmann::ordered_json j;
      j["method"] = p.method;
      if (std::isfinite(p.deadline)) j["deadline"] = p.deadline;
      j["t_T"] = p.t_T;
      j["path_cost"] = p.path_cost;
      j["f_q"] = p.f_q;
      j["f_c"] = p.f_c;
      j["fitness"] = p.fitness;
      j["peak_torque_ratio"] = p.peak_torque_ratio;
      j["min_clearance"] = std::isfinite(p.min_clearance) ? nlohmann::ordered_json(p.min_clearance)
                                                          : nlohmann::ordered_json(nullptr);
      j["verified"] = p.verified;
      j["calls"] = p.calls;
      j["x"] = p.x;
      return j;
    };
    nlohmann::ordered_json j;
    j["scenario"] = scenario;
    j["objectives"] = {"t_T [s]", "path cost f_q + f_c"};
    j["paper_weights_optimum"] = point_json(r.weighted);
    j["reference_point"] = r.reference;
    j["epsilon_calls"] = r.epsilon_calls;
    j["evolutionary_evaluations"] = r.evolutionary_evaluations;
    j["hypervolume"] = {{"epsilon", r.hv_epsilon}, {"nsga2", r.hv_nsga2}, {"moead", r.hv_moead}};
    for (const auto& [name, set] :
         {std::pair{"epsilon", &r.epsilon}, std::pair{"nsga2", &r.nsga2}, std::pair{"moead", &r.moead}}) {
      nlohmann::ordered_json a = nlohmann::ordered_json::array();
      for (const FrontPoint& p : *set) a.push_back(point_json(p));
      j["fronts"][name] = a;
    }
    out.stage("front.json", j.dump(2) + "\n");

    std::ostringstream dat;
    dat << std::setprecision(10);
    auto block = [&](const std::vector<FrontPoint>& set) {
      for (const FrontPoint& p : set) dat << p.t_T << " " << p.path_cost << "\n";
      dat << "\n\n";
    };
    block(r.epsilon);
    block(r.nsga2);
    block(r.moead);
    block({r.weighted});
    dat_text = dat.str();
    out.stage("front.dat", dat_text);
    std::ostringstream gp;
    gp << "# Written by armplan pareto; run with: gnuplot front.gp\n"
       << "reset\nset terminal svg size 800,560 dynamic enhanced font 'Sans,12'\n"
       << "set output 'front.svg'\n"
       << "set title " << gnuplot_string("Trade-off front: " + scenario) << " noenhanced\n"
       << "set xlabel 't_T [s]'\nset ylabel 'path cost f_q + f_c'\nset key top right\nset grid\n"
       << "plot 'front.dat' index 0 with linespoints lw 2 pt 7 lc rgb '#1f77b4' title "
          "'epsilon-constraint (Ipopt)', \\\n"
       << "     '' index 1 with points pt 6 lc rgb '#d62728' title 'NSGA-II', \\\n"
       << "     '' index 2 with points pt 4 lc rgb '#2ca02c' title 'MOEA/D', \\\n"
       << "     '' index 3 with points pt 5 ps 1.8 lc rgb 'black' title 'paper weights (1, 2, 2, 1)'\n"
       << "set terminal pngcairo size 800,560 enhanced font 'Sans,11'\nset output 'front.png'\nreplot\n"
       << "unset output\n";
    gp_text = gp.str();
    out.stage("front.gp", gp_text);
    out.commit();
    for (const char* f : {"front.csv", "front.json", "front.dat", "front.gp"})
      written.push_back((out.path() / f).string());
  }
  if (have_gnuplot()) {
    // Drawn in a staging folder from copies of the data and script, the
    // figures checked whole, then renamed into place.
    StagedOutputs figures(dir, "--out", "armplan pareto");
    figures.scratch("front.dat", dat_text);
    figures.scratch("front.gp", gp_text);
    PlotReport rep;
    rep.scripts = {"front.gp"};
    rep.figures = {"front.svg", "front.png"};
    render(figures, rep);
    for (const std::string& f : figures.commit()) written.push_back(dir + "/" + f);
  }
  return written;
}

}  // namespace armplan
