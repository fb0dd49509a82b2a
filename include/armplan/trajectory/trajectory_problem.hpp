// The paper's trajectory-planning problem for one scenario, written once:
// decoding of the chromosome, the criteria and fitness of section 5, the
// smooth constrained form for gradient solvers, and dense verification.
#pragma once

#include <limits>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "armplan/core/capabilities.hpp"
#include "armplan/core/problem.hpp"
#include "armplan/trajectory/simd_arch.hpp"
#include "armplan/trajectory/scenario.hpp"
#include "armplan/trajectory/trajectory.hpp"

namespace armplan {

// The exact criteria of formulation.md on the b criteria samples.
struct Criteria {
  double f_ot = 0;   // excess torque
  double f_q = 0;    // joint travel [rad]
  double f_c = 0;    // end-effector path length (chords) [m]
  double t_T = 0;    // total time [s]
  double f_f = 0;    // weighted sum (eq. 26)
  bool collision = false;
  double penetration = 0;  // sum over samples and links of max(0, r - distance) [m]
  bool reachable = true;  // final posture within reach for this q_g
  double elbow_excess = 0;  // max(0, |cos q_elbow| - 1) of the final posture
  // Some |tau_i| > (1 + torque_tolerance) tau_i,max at a criteria sample.
  bool torque_over = false;
  double fitness = std::numeric_limits<double>::infinity();  // f = f_f / f_ob
};

// The same trajectory resampled densely.
struct Verification {
  int samples = 0;
  double peak_torque_ratio = std::numeric_limits<double>::infinity();  // max |tau|/tau_max
  int peak_joint = -1;                                // 0-based joint of the peak
  double min_clearance = std::numeric_limits<double>::infinity();  // +inf: no obstacle
  bool reachable = false;
  bool feasible = false;
};

// One dense sample, for trajectory.csv and plots.
struct Sample {
  double t = 0;
  std::vector<double> q, qd, qdd, tau;
  double x = 0, y = 0;
};

// The decoded chromosome in scalar type T: start and final postures, via
// angles and velocities, segment durations, and the final posture's elbow
// cosine (|.| <= 1 iff it is reachable).
template <typename T>
struct Decoded {
  std::vector<T> q_start, q_final, q_via, qd_via, durations;
  T elbow_cosine{};
};

// The decoded chromosome with its trajectory, for reports and plots.
struct Plan : Decoded<double> {
  bool reachable = false;
  std::optional<Trajectory<double>> trajectory;  // set iff reachable
};

// The smooth form's constraint rows by name (cf. ifopt's ConstraintSet):
// for each criteria sample, the torque block (one row per joint) and the
// clearance block (one row per obstacle and link), then the reach row, then
// (a scenario with a max_time) the deadline row t_T / max_time - 1.
struct ConstraintLayout {
  enum class Block { torque, clearance, reach, deadline };
  struct Row {
    Block block = Block::reach;
    int sample = -1, joint = -1, obstacle = -1, link = -1;  // -1: not this block's
  };
  int samples = 0, joints = 0, obstacles = 0;
  bool deadline = false;

  int per_sample() const { return joints * (1 + obstacles); }
  int torque(int sample, int joint) const { return sample * per_sample() + joint; }
  int clearance(int sample, int obstacle, int link) const {
    return sample * per_sample() + joints + obstacle * joints + link;
  }
  int reach() const { return samples * per_sample(); }
  int deadline_row() const { return reach() + 1; }  // when `deadline`
  int size() const { return reach() + 1 + (deadline ? 1 : 0); }
  Row describe(int row) const;
  // "torque, sample 12, joint 2" (1-based, as in the files).
  std::string describe_text(int row) const;
};
const char* to_string(ConstraintLayout::Block b);

// A point in time by its segment and its fraction u in [0, 1] of the
// segment's duration: the same instant of the trajectory for any durations.
// The exchange method adds the smooth form's torque and clearance rows at
// such points (TrajectoryProblem::exchange).
struct ConstraintPoint {
  int segment = 0;
  double u = 0;
  bool operator==(const ConstraintPoint&) const = default;
};

// The largest constraint value of the smooth form at a point and its row.
struct WorstConstraint {
  int row = -1;
  double value = -std::numeric_limits<double>::infinity();
};

class TrajectoryProblem final : public Problem,
                                public SemiInfinite,
                                public Retimable,
                                public Collapsible {
 public:
  // `scenario` must have passed validate().
  explicit TrajectoryProblem(Scenario scenario);

  std::string name() const override { return scenario_.name; }
  int dimension() const override { return layout_.dimension(); }
  const std::vector<double>& lower() const override { return lower_; }
  const std::vector<double>& upper() const override { return upper_; }
  // Torque: n per sample; clearance: links x obstacles per sample; reach: 1;
  // then, in a view made by exchange(), the same torque and clearance rows
  // for each added point (added_points(), in order).
  int num_constraints() const override;
  // The rows of the criteria samples and the reach row (a view's added rows
  // follow them: constraint_layout().size() is the first).
  ConstraintLayout constraint_layout() const;
  const std::vector<ConstraintPoint>& added_points() const { return points_; }

  // The exchange method (SemiInfinite::exchange): the instants where x is worst,
  // and a view of this problem with the smooth form's torque and clearance
  // rows added at them (and at the points this problem had), every
  // clearance row's margin raised by kExchangeClearanceMargin.
  // exchange_points(x): on every segment, for every torque row (joint) each
  // local maximum along the dense grid of |tau_i| / tau_i,max that fails the
  // check (> 1 + torque_tolerance or, `exact`, > 1 + min(torque_tolerance,
  // kExchangeTorqueSlack): the check's tolerance lets a peak of 1.0009
  // pass), at that grid sample; for every clearance row (obstacle and link)
  // each true local minimum (refined between the grid samples) below
  // clearance_tolerance by more than kContinuousClearanceSlack, on a lattice
  // of kInstantLattice steps per grid step, with the midpoints between it
  // and the constrained instants on either side; none at an instant the
  // smooth form constrains already; in order, duplicates merged. exchange()
  // returns null when there is none or after smooth.exchange_rounds views.
  std::vector<ConstraintPoint> exchange_points(const double* x, bool exact = false) const;
  std::unique_ptr<Problem> exchange(const double* x, bool exact) const override;
  std::unique_ptr<Problem> with_rows_of(const std::vector<const Problem*>& from,
                                        const std::vector<const double*>& near,
                                        double within) const override;
  // Retimable::within_limits: the peak torque ratio of verify() at most 1.
  Retimed within_limits(const double* x, double max_alpha) const override;
  // x's path traversed alpha times slower: every segment time times alpha,
  // every via velocity over it (the trajectory q(t / alpha): the scheme's
  // polynomials are fixed by positions, velocities and accelerations at
  // their ends, which scale alike). Empty if a gene leaves its bounds.
  std::vector<double> time_scaled(const double* x, double alpha) const;
  // SemiInfinite::tightened: the torque limits tightened by kTightenedTorqueMargin
  // (smooth.torque_margin m becomes 1 - (1 - m)(1 - kTightenedTorqueMargin)),
  // the same added points and round, and exchange_points measures |tau_i|
  // against the tightened limit; the same scenario otherwise.
  std::unique_ptr<Problem> tightened() const override;
  // Collapsible::collapsed_start: the first via point's angles (genes 0 .. n-1)
  // pinned at the start posture, the first segment time at its lower bound;
  // none if a start angle is outside the via angles' bounds.
  std::vector<Pin> collapsed_start() const override;
  // How many exchange() steps made this problem (0: not a view).
  int exchange_round() const { return round_; }

  const Scenario& scenario() const { return scenario_; }
  const Layout& layout() const { return layout_; }
  // Number of criteria samples b = S (m_p + 1) - m_p.
  int criteria_samples() const;

  // Uncounted evaluations for reporting.
  Criteria criteria(const double* x) const;
  Verification verify(const double* x) const;
  bool acceptable(const double* x) const override { return verify(x).feasible; }
  std::string gene_name(int i) const override;
  Plan plan(const double* x) const;
  std::vector<Sample> dense_samples(const double* x) const;  // verification grid
  // The smooth form's worst constraint at x (uncounted, for reports).
  WorstConstraint worst_constraint(const double* x) const;
  // The smooth form with its derivatives by forward-mode autodiff (Ceres'
  // Jets) through smooth_value: the reference the analytic derivatives that
  // evaluate_smooth computes are tested against (tests/gradient_test.cpp).
  // Uncounted; not what the solvers call (slower: 2.0x the AVX-512 kernel's
  // time on paper-obstacle, 1.3x the baseline kernel's; benchmarks/README.md).
  void smooth_autodiff(const double* x, double* objective, double* gradient,
                       double* constraints, double* jacobian) const;
  // What evaluate_smooth computes with derivatives, by the derivative kernel
  // of `arch` (src/trajectory/smooth_tangents.hpp; evaluate_smooth uses
  // simd::best_arch()): every kernel gives the same bits. width: the
  // directions per kernel pass, 9, 16 or 24 (0: the narrowest that holds
  // every gene, up to 24; what evaluate_smooth uses): every width gives the
  // same bits too. Uncounted.
  void smooth_derivatives(simd::Arch arch, const double* x, double* objective, double* gradient,
                          double* constraints, double* jacobian, int width = 0) const;

 protected:
  double evaluate_fitness(const double* x) const override;
  // Feasible by the criteria samples: finite fitness (no collision, final
  // posture reachable) and no torque over its limit (1 + torque_tolerance) there.
  Score evaluate_score(const double* x) const override;
  // Finite fitness as is; a collision: 1e3 + f_f + 1e3 x penetration; an
  // unreachable final posture: 1e4 (1 + elbow excess).
  double evaluate_penalized(const double* x, Score* score) const override;
  void evaluate_smooth(const double* x, double* objective, double* gradient,
                       double* constraints, double* jacobian) const override;
  // The SIMD kernel of src/trajectory/simd_fitness.hpp (the widest this CPU runs).
  int simd_lanes() const override;
  void evaluate_scores(const double* const* xs, int count, Score* out) const override;

 private:
  Score score_of(const Criteria& c) const;
  template <typename T>
  void smooth_value(const T* x, T* objective, T* constraints,
                    std::vector<double>* positions = nullptr) const;
  // The smooth form's gradient and (when jacobian is not null) constraint
  // Jacobian by the chain rule written out (trajectory_problem.cpp), from
  // the joint end points smooth_value recorded (positions).
  void smooth_tangents(simd::Arch arch, const double* x, const std::vector<double>& positions,
                       double* gradient, double* jacobian, int width) const;

  // A view of `base` with constraint rows at `points`, made by exchange
  // round `round` (with_rows_of: 0), charged to `charge`.
  TrajectoryProblem(const TrajectoryProblem& base, std::vector<ConstraintPoint> points, int round,
                    const Problem& charge);
  // The added points' rows (in the order of num_constraints()) at their
  // instants of `traj`: torque, then clearance rows, as for a sample.
  template <typename T>
  void point_rows(const Trajectory<T>& traj, T* out) const;

  Scenario scenario_;
  Layout layout_;
  std::vector<double> lower_, upper_;
  std::vector<ConstraintPoint> points_;
  int round_ = 0;
  // The factor on the torque limits of exchange_points' test: the product
  // of (1 - margin) of the tightened() views this one descends from.
  double limit_scale_ = 1.0;
  // Whether kExchangeClearanceMargin is in scenario_.clearance_margin (a
  // view of the exchange method and every view made from one).
  bool exchange_margin_ = false;
  void add_exchange_margin();
};

}  // namespace armplan
