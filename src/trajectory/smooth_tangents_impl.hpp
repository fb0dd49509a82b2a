// The kernel of smooth_tangents.hpp, included only by smooth_tangents.cpp
// (baseline), smooth_tangents_avx2.cpp and smooth_tangents_avx512.cpp, each
// compiled with its instruction set's flags and -ffp-contract=off.
//
// Each defines ARMPLAN_TANGENTS_TU (the namespace of its copy),
// ARMPLAN_TANGENTS_LANES (a pass of 9 directions padded to whole registers)
// and ARMPLAN_TANGENTS_VECTOR (the bytes of its widest register), then
// includes this file. A tangent is an array of GCC vector-extension
// registers, and every lane loop is a loop over them, fully unrolled: the
// code is what the arithmetic needs, without depending on the vectorizer
// (which GCC 12 left partly scalar on the passes of 24). Each lane's
// operations and their order are those of the scalar code, contraction off:
// the same bits in every file. An inline function two files compiled with
// different flags both emit is one symbol to the linker, which keeps one
// copy for every caller (an AVX-512 copy could run on a CPU without it;
// tests/simd_symbols.sh). So everything here is in that namespace or a
// plain C call (sqrt, memcpy), and the types the templates it uses (the
// standard library's, Trajectory::joint_polynomial) are instantiated with
// are its own.
//
// The chain rule of TrajectoryProblem::smooth_value, per sample:
// - polynomials: q = sum c_k t^k with t = frac * duration, so
//   dq = sum dc_k t^k + qd frac d(duration) (likewise qd with qdd, qdd with
//   the jerk);
// - kinematics: phi_k = q_1 + .. + q_k, r_k = l_k (cos, sin) phi_k (from
//   the joint end points the value code recorded: p_k - p_{k-1}), so
//   dr_k = (-r_k.y, r_k.x) dphi_k and dp_k = dp_{k-1} + dr_k;
// - dynamics (arm_kernel.hpp's arm_state_from_angles): a_k = a_{k-1} +
//   alpha_k (-r.y, r.x) - w_k^2 r_k differentiated in w, alpha and phi;
//   F_k = F_{k+1} + m_k a_k; tau_k = tau_{k+1} + r_k x F_k;
// - the rows (tau_i / limit_i)^2 - 1 and 1 - d^2 / R^2, d^2 = |b + u (p - b)
//   - o|^2 at the closest point u of the link [b, p]: u is stationary there
//   (or clamped to an end), so d(d^2) = 2 w . ((1 - u) db + u dp) with
//   w = b + u (p - b) - o;
// - the objective: b2 sum sabs(dq) + b3 sum chord + b4 t_T.
// No include guard: each file includes it in a namespace of its own.

#if !defined(ARMPLAN_TANGENTS_TU) || !defined(ARMPLAN_TANGENTS_LANES) || \
    !defined(ARMPLAN_TANGENTS_VECTOR)
#error "define ARMPLAN_TANGENTS_TU, ARMPLAN_TANGENTS_LANES and ARMPLAN_TANGENTS_VECTOR before including smooth_tangents_impl.hpp"
#endif

#include <cmath>
#include <cstddef>
#include <cstring>
#include <vector>

#include "trajectory/smooth_tangents.hpp"
#include "armplan/trajectory/trajectory.hpp"

namespace armplan::tangents::ARMPLAN_TANGENTS_TU {
namespace {

// A tangent's W directions (the chunk's width, smooth_tangents.hpp's
// kWidths) in L lanes: W padded to whole registers. For 9,
// ARMPLAN_TANGENTS_LANES (10 = 5 SSE2 registers, 12 = 3 AVX2 ones, 16 = 2
// AVX-512 ones); 16 and 24 are whole registers of every set. The padding
// lanes start at 0 and are never read out; every lane is computed on its
// own, in the same order in every file and every width: the same bits.
template <int W>
inline constexpr int kLanes = W == 9 ? ARMPLAN_TANGENTS_LANES : W;
static_assert(kLanes<9> >= 9);

typedef double V2 __attribute__((vector_size(16)));
typedef double V4 __attribute__((vector_size(32)));
typedef double V8 __attribute__((vector_size(64)));
// The widest register of the file's set that divides L.
template <int L>
inline constexpr int kPerRegister = ARMPLAN_TANGENTS_VECTOR >= 64 && L % 8 == 0   ? 8
                                    : ARMPLAN_TANGENTS_VECTOR >= 32 && L % 4 == 0 ? 4
                                                                                  : 2;
template <int VL>
struct Register;
template <>
struct Register<2> {
  using type = V2;
};
template <>
struct Register<4> {
  using type = V4;
};
template <>
struct Register<8> {
  using type = V8;
};

template <int L>
struct Tangent {
  static constexpr int VL = kPerRegister<L>, R = L / VL;
  static_assert(L % VL == 0);
  using V = typename Register<VL>::type;
  V r[R];
};

#define ARMPLAN_REGISTERS(T) _Pragma("GCC unroll 16") for (int rg = 0; rg < T::R; ++rg)

// A joint's tangents at one sample (its values are on the tape, below): dq
// of this sample and the last (dq[s & 1] is sample s's: no copy).
template <int L>
struct Joint {
  using T = Tangent<L>;
  T dq[2], dqd, dqdd, dphi, dax, day, dpx, dpy;
  // The tangents of c_k (q), k c_k (qd), k (k - 1) c_k (qdd) on the segment.
  T c[6], c1[5], c2[4];
};

template <int L>
inline void zero(Tangent<L>& y) {
  ARMPLAN_REGISTERS(Tangent<L>) y.r[rg] = typename Tangent<L>::V{};
}
template <int L>
inline void add_scaled(Tangent<L>& y, double a, const Tangent<L>& x) {
  ARMPLAN_REGISTERS(Tangent<L>) y.r[rg] += a * x.r[rg];
}
// The first `count` lanes from memory, the rest 0.
template <int L>
inline void load(Tangent<L>& y, const double* from, int count) {
  zero(y);
  std::memcpy(&y, from, sizeof(double) * static_cast<std::size_t>(count));
}
// sum_k c[k] t^k over `count` coefficients by Horner, in a local (through
// `out` the compiler would store and reload it every step).
template <int L>
inline void horner(const Tangent<L>* cs, int count, double t, Tangent<L>& out) {
  Tangent<L> v = cs[count - 1];
  for (int k = count - 2; k >= 0; --k) ARMPLAN_REGISTERS(Tangent<L>) v.r[rg] = v.r[rg] * t + cs[k].r[rg];
  out = v;
}
// A joint's coefficients (or derivative products) in the caller's arrays, as
// Trajectory::joint_polynomial reads them: a type of this file's own, so that
// the template's instance is this file's too.
struct Coefficients {
  const double* p;
  double operator[](int k) const { return p[k]; }
};

// row[0 .. width - 1] = a x: whole registers stored as they are (unaligned),
// the lanes of a last, partial one one by one (a pass narrower than its
// width: the last chunk, or 23 genes in 24 lanes).
template <int L>
inline void write_row(double* row, int width, double a, const Tangent<L>& x) {
  using T = Tangent<L>;
  constexpr int VL = T::VL;
  const int whole = width / VL;
  ARMPLAN_REGISTERS(T) {
    const typename T::V y = a * x.r[rg];
    if (rg < whole) {
      std::memcpy(row + rg * VL, &y, sizeof y);
    } else if (rg == whole) {
      for (int i = 0; i < width - whole * VL; ++i) row[rg * VL + i] = y[i];
    }
  }
}

// Zeroed doubles, a type of this file's own: std::vector<double> would
// instantiate templates (its fill) that other files emit too, one symbol to
// the linker (tests/simd_symbols.sh; an unoptimized or ASan build keeps them
// out of line).
class Doubles {
 public:
  explicit Doubles(std::size_t count) : p_(new double[count]()) {}
  ~Doubles() { delete[] p_; }
  Doubles(const Doubles&) = delete;
  Doubles& operator=(const Doubles&) = delete;
  double* data() { return p_; }
  double& operator[](std::size_t i) { return p_[i]; }

 private:
  double* p_;
};

// A block of samples' scalars (the value code's chain: polynomials,
// kinematics, dynamics, the rows' factors), computed before their tangents,
// which then only read them (a few percent faster than interleaved on the
// AVX2 host; benchmarks/README.md). Per sample: t and the tip path's two
// factors, then per joint the factors below, then per obstacle and link the
// clearance row's four.
enum : int { kT, kBx, kBy, kSample };
enum : int { kQdf, kQddf, kJerkf, kRx, kRy, kKx, kKy, kWx, kWy, kTravel, kKphi, kRow, kJoint };
enum : int { kBux, kBuy, kPux, kPuy, kLink };
inline constexpr int kBlock = 8;  // samples per block

// What the scalar pass carries from sample to sample, and a sample's joints.
struct Scratch {
  double *qs = nullptr, *ax = nullptr, *ay = nullptr, *pxs = nullptr, *pys = nullptr;
  double* q_prev = nullptr;
  double tip_prev_x = 0.0, tip_prev_y = 0.0;
};

// The scalars of sample k of segment sg, as the value code computes them,
// into its row `at` of the block's tape; qs, ax, ay, pxs, pys its joints'
// angles, accelerations and end points, q_prev and tip_prev_* the sample
// before's (updated for the next).
template <int N>
[[gnu::always_inline]] inline void sample_scalars(const Input& in, int n, int sg, int k, int s_index,
                                                  bool quintic, double dur, double e2, double* at,
                                                  Scratch& sc) {
  const double* weights = in.weights;
  double *qs = sc.qs, *ax = sc.ax, *ay = sc.ay, *pxs = sc.pxs, *pys = sc.pys;
  double* q_prev = sc.q_prev;
  double& tip_prev_x = sc.tip_prev_x;
  double& tip_prev_y = sc.tip_prev_y;
    const bool first = sg == 0 && k == 0;
    const double frac = static_cast<double>(k) / (in.per_segment - 1);
    const double t = dur * frac;
    at[kT] = t;
    double w = 0.0, alpha = 0.0, a_x = 0.0, a_y = in.gravity, p_x = 0.0, p_y = 0.0;
    for (int l = 0; l < n; ++l) {
      double* jo = at + kSample + l * kJoint;
      const double* c = in.coefficients + (static_cast<std::ptrdiff_t>(sg) * n + l) * 6;
      const double* e = in.derivatives + (static_cast<std::ptrdiff_t>(sg) * n + l) * 5;
      double q, qd, qdd;
      if (quintic)
        Trajectory<double>::joint_polynomial<true>(Coefficients{c}, Coefficients{e}, t, &q, &qd,
                                                   &qdd);
      else
        Trajectory<double>::joint_polynomial<false>(Coefficients{c}, Coefficients{e}, t, &q, &qd,
                                                    &qdd);
      qs[l] = q;
      jo[kQdf] = qd * frac;
      if (in.dynamics) {
        const double jerk = e[3] + t * (2.0 * e[4] + t * 60.0 * c[5]);  // 6c3 + 24c4 t + 60c5 t^2
        jo[kQddf] = qdd * frac;
        jo[kJerkf] = jerk * frac;
      }
      // r_l = l_l (cos, sin) phi_l from the end points (no sincos here).
      const double* pos = in.positions + (static_cast<std::ptrdiff_t>(s_index) * n + l) * 2;
      const double r_x = pos[0] - p_x, r_y = pos[1] - p_y;
      p_x = pos[0];
      p_y = pos[1];
      pxs[l] = p_x;
      pys[l] = p_y;
      jo[kRx] = r_x;
      jo[kRy] = r_y;
      if (in.dynamics) {
        w += qd;
        alpha += qdd;
        const double w2 = w * w;
        jo[kKx] = w2 * r_y - alpha * r_x;
        jo[kKy] = -alpha * r_y - w2 * r_x;
        jo[kWx] = 2.0 * w * r_x;
        jo[kWy] = 2.0 * w * r_y;
        a_x += -alpha * r_y - w2 * r_x;
        a_y += alpha * r_x - w2 * r_y;
        ax[l] = a_x;
        ay[l] = a_y;
      }
    }
    // The objective: joint travel and the tip's path (smoothed).
    if (!first) {
      for (int l = 0; l < n; ++l) {
        const double dd = qs[l] - q_prev[l];
        at[kSample + l * kJoint + kTravel] = weights[1] * dd / std::sqrt(dd * dd + e2);
      }
      const double dx = pxs[n - 1] - tip_prev_x, dy = pys[n - 1] - tip_prev_y;
      const double b = weights[2] / std::sqrt(dx * dx + dy * dy + e2);
      at[kBx] = b * dx;
      at[kBy] = b * dy;
    }
    if (in.dynamics) {
      // The backward pass: the torque rows' factors.
      double f_x = 0.0, f_y = 0.0, torque = 0.0;
      for (int l = n - 1; l >= 0; --l) {
        double* jo = at + kSample + l * kJoint;
        const double m = in.masses[l];
        f_x += m * ax[l];
        f_y += m * ay[l];
        torque += jo[kRx] * f_y - jo[kRy] * f_x;
        jo[kKphi] = -jo[kRy] * f_y - jo[kRx] * f_x;
        const double r = torque / in.limits[l];
        jo[kRow] = 2.0 * r / in.limits[l];
      }
      // The clearance rows' factors.
      for (int o = 0; o < in.obstacle_count; ++o) {
        const double ox = in.obstacles[3 * o], oy = in.obstacles[3 * o + 1];
        double b_x = 0.0, b_y = 0.0;
        for (int l = 0; l < n; ++l) {
          double* li = at + kSample + n * kJoint + (o * n + l) * kLink;
          const double ex = pxs[l] - b_x, ey = pys[l] - b_y;
          double u = ((ox - b_x) * ex + (oy - b_y) * ey) / (ex * ex + ey * ey);
          if (u < 0.0) u = 0.0;
          if (u > 1.0) u = 1.0;
          const double wx = b_x + u * ex - ox, wy = b_y + u * ey - oy;
          li[kBux] = (1.0 - u) * wx;
          li[kBuy] = (1.0 - u) * wy;
          li[kPux] = u * wx;
          li[kPuy] = u * wy;
          b_x = pxs[l];
          b_y = pys[l];
        }
      }
    }
    for (int l = 0; l < n; ++l) q_prev[l] = qs[l];
    tip_prev_x = pxs[n - 1];
    tip_prev_y = pys[n - 1];
}

// The clearance rows of one sample: each (obstacle, link)'s squared
// distance's tangent from the link's end points' tangents and the factors
// the scalar pass put in `at`, written to `rows`.
template <int L>
[[gnu::always_inline]] inline void clearance_rows(const Input& in, int n, const Joint<L>* J,
                                                  const double* at, double* rows, int dim,
                                                  int width) {
  using Tan = Tangent<L>;
    for (int o = 0; o < in.obstacle_count; ++o) {
      const double R = in.obstacles[3 * o + 2];
      const double kr = -2.0 / (R * R);
      for (int l = 0; l < n; ++l) {
        const Joint<L>& jt = J[l];
        const double* li = at + kSample + n * kJoint + (o * n + l) * kLink;
        const double bu_x = li[kBux], bu_y = li[kBuy], pu_x = li[kPux], pu_y = li[kPuy];
        Tan dd2;
        if (l == 0) {
          ARMPLAN_REGISTERS(Tan) dd2.r[rg] = pu_x * jt.dpx.r[rg] + pu_y * jt.dpy.r[rg];
        } else {
          const Joint<L>& base = J[l - 1];
          ARMPLAN_REGISTERS(Tan)
          dd2.r[rg] = bu_x * base.dpx.r[rg] + bu_y * base.dpy.r[rg] + pu_x * jt.dpx.r[rg] +
                      pu_y * jt.dpy.r[rg];
        }
        write_row(rows + static_cast<std::ptrdiff_t>(n + o * n + l) * dim, width, kr, dd2);
      }
    }
}

template <int N, int W>
void kernel(const Input& in, double* gradient, double* jacobian) {
  constexpr int L = kLanes<W>;
  using Tan = Tangent<L>;
  const int n = N > 0 ? N : in.joints;
  const int dim = in.dim, width = in.width;
  const int per_sample = n * (1 + in.obstacle_count);
  const double e2 = in.smoothing * in.smoothing;
  const double* weights = in.weights;
  std::vector<Joint<L>> joints(static_cast<std::size_t>(n));
  Joint<L>* J = joints.data();
  const int stride = kSample + n * kJoint + in.obstacle_count * n * kLink;
  Doubles tape(static_cast<std::size_t>(stride) * kBlock);
  Tan g, dtip_prev_x, dtip_prev_y, none;
  zero(g);
  zero(dtip_prev_x);
  zero(dtip_prev_y);
  zero(none);
  // The values that run from sample to sample.
  Doubles q_prev(static_cast<std::size_t>(n));
  // A sample's joint angles, accelerations, end points.
  Doubles scratch(static_cast<std::size_t>(5 * n));
  Scratch sc;
  sc.qs = scratch.data();
  sc.ax = sc.qs + n;
  sc.ay = sc.ax + n;
  sc.pxs = sc.ay + n;
  sc.pys = sc.pxs + n;
  sc.q_prev = q_prev.data();
  int sample = 0;
  for (int sg = 0; sg < in.segments; ++sg) {
    const double dur = in.durations[sg];
    Tan ddur;
    load(ddur, in.duration_tangents + sg * W, W);
    add_scaled(g, weights[3], ddur);
    const bool quintic = sg + 1 == in.segments;
    const int terms = quintic ? 6 : 5;
    for (int j = 0; j < n; ++j) {
      const double* ct = in.coefficient_tangents + (static_cast<std::ptrdiff_t>(sg) * n + j) * 6 * W;
      Joint<L>& jt = J[j];
      for (int k = 0; k < 6; ++k) load(jt.c[k], ct + k * W, W);
      for (int k = 1; k < 6; ++k) ARMPLAN_REGISTERS(Tan) jt.c1[k - 1].r[rg] = static_cast<double>(k) * jt.c[k].r[rg];
      for (int k = 2; k < 6; ++k)
        ARMPLAN_REGISTERS(Tan) jt.c2[k - 2].r[rg] = static_cast<double>(k * (k - 1)) * jt.c[k].r[rg];
    }
    const int k_first = sg == 0 ? 0 : 1;
    for (int k0 = k_first; k0 < in.per_segment; k0 += kBlock) {
      const int k_end = k0 + kBlock < in.per_segment ? k0 + kBlock : in.per_segment;
      // The scalars of the block, as the value code computes them.
      for (int k = k0; k < k_end; ++k)
        sample_scalars<N>(in, n, sg, k, sample + (k - k0), quintic, dur, e2,
                          tape.data() + static_cast<std::ptrdiff_t>(k - k0) * stride, sc);
      // The tangents of the block.
      for (int k = k0; k < k_end; ++k, ++sample) {
        const double* at = tape.data() + static_cast<std::ptrdiff_t>(k - k0) * stride;
        const bool first = sg == 0 && k == 0;
        const int now = sample & 1, before = now ^ 1;
        const double t = at[kT];
        for (int j = 0; j < n; ++j) {
          Joint<L>& jt = J[j];
          const double* jo = at + kSample + j * kJoint;
          horner(jt.c, terms, t, jt.dq[now]);
          add_scaled(jt.dq[now], jo[kQdf], ddur);
          if (in.dynamics) {
            horner(jt.c1, terms - 1, t, jt.dqd);
            add_scaled(jt.dqd, jo[kQddf], ddur);
            horner(jt.c2, terms - 2, t, jt.dqdd);
            add_scaled(jt.dqdd, jo[kJerkf], ddur);
          }
        }
        // Kinematics and the forward pass of the dynamics: each joint's
        // tangents from the joint's before it (none for the first).
        Tan dw, dal;
        zero(dw);
        zero(dal);
        const Tan *dph = &none, *dp_x = &none, *dp_y = &none, *da_x = &none, *da_y = &none;
        for (int l = 0; l < n; ++l) {
          Joint<L>& jt = J[l];
          const double* jo = at + kSample + l * kJoint;
          const double r_x = jo[kRx], r_y = jo[kRy];
          ARMPLAN_REGISTERS(Tan) jt.dphi.r[rg] = dph->r[rg] + jt.dq[now].r[rg];
          dph = &jt.dphi;
          ARMPLAN_REGISTERS(Tan) {
            jt.dpx.r[rg] = dp_x->r[rg] - r_y * dph->r[rg];
            jt.dpy.r[rg] = dp_y->r[rg] + r_x * dph->r[rg];
          }
          dp_x = &jt.dpx;
          dp_y = &jt.dpy;
          if (in.dynamics) {
            const double kx = jo[kKx], ky = jo[kKy], wx = jo[kWx], wy = jo[kWy];
            ARMPLAN_REGISTERS(Tan) {
              dw.r[rg] += jt.dqd.r[rg];
              dal.r[rg] += jt.dqdd.r[rg];
              jt.dax.r[rg] = da_x->r[rg] + (-r_y * dal.r[rg] - wx * dw.r[rg] + kx * dph->r[rg]);
              jt.day.r[rg] = da_y->r[rg] + (r_x * dal.r[rg] - wy * dw.r[rg] + ky * dph->r[rg]);
            }
            da_x = &jt.dax;
            da_y = &jt.day;
          }
        }
        const Joint<L>& tip = J[n - 1];
        // The objective.
        if (!first) {
          for (int l = 0; l < n; ++l) {
            const Joint<L>& jt = J[l];
            const double a = at[kSample + l * kJoint + kTravel];
            ARMPLAN_REGISTERS(Tan) g.r[rg] += a * (jt.dq[now].r[rg] - jt.dq[before].r[rg]);
          }
          const double bx = at[kBx], by = at[kBy];
          ARMPLAN_REGISTERS(Tan)
          g.r[rg] += bx * (tip.dpx.r[rg] - dtip_prev_x.r[rg]) + by * (tip.dpy.r[rg] - dtip_prev_y.r[rg]);
        }
        if (in.dynamics) {
          double* rows = jacobian + static_cast<std::ptrdiff_t>(sample) * per_sample * dim + in.c0;
          // The backward pass: the torque rows.
          Tan df_x, df_y, dt;
          zero(df_x);
          zero(df_y);
          zero(dt);
          for (int l = n - 1; l >= 0; --l) {
            const Joint<L>& jt = J[l];
            const double* jo = at + kSample + l * kJoint;
            const double m = in.masses[l], kphi = jo[kKphi], rx = jo[kRx], ry = jo[kRy];
            ARMPLAN_REGISTERS(Tan) {
              df_x.r[rg] += m * jt.dax.r[rg];
              df_y.r[rg] += m * jt.day.r[rg];
              dt.r[rg] += kphi * jt.dphi.r[rg] + rx * df_y.r[rg] - ry * df_x.r[rg];
            }
            write_row(rows + static_cast<std::ptrdiff_t>(l) * dim, width, jo[kRow], dt);
          }
          clearance_rows<L>(in, n, J, at, rows, dim, width);
        }
        dtip_prev_x = tip.dpx;
        dtip_prev_y = tip.dpy;
      }
    }
  }
  std::memcpy(gradient, &g, sizeof(double) * W);
}

#undef ARMPLAN_REGISTERS

}  // namespace

// Unrolled for 2, 3 and 4 joints (as the sampling loops are), else any; W:
// the pass width (Input::stride).
template <int W>
[[gnu::flatten]] void run_width(const Input& in, double* gradient, double* jacobian) {
  switch (in.joints) {
    case 2: kernel<2, W>(in, gradient, jacobian); break;
    case 3: kernel<3, W>(in, gradient, jacobian); break;
    case 4: kernel<4, W>(in, gradient, jacobian); break;
    default: kernel<0, W>(in, gradient, jacobian); break;
  }
}

}  // namespace armplan::tangents::ARMPLAN_TANGENTS_TU
