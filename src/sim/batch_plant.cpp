// SPDX-License-Identifier: Apache-2.0
#include "epclutch/sim/batch_plant.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>

#if defined(EPCLUTCH_HAVE_XSIMD)
#include <xsimd/xsimd.hpp>
#endif

namespace epclutch::sim {

namespace {

// The lane type: an xsimd register of doubles, or one double. Each function below is the
// scalar model's (plant/model.hpp, physics/*.hpp) with its branches as selections, the operations
// in the scalar's order.
#if defined(EPCLUTCH_HAVE_XSIMD)
using V = xsimd::batch<double>;
constexpr int kWidth = static_cast<int>(V::size);
V load(const double* p) { return V::load_unaligned(p); }
void store(double* p, const V& v) { v.store_unaligned(p); }
template <class M>
V sel(const M& m, const V& a, const V& b) { return xsimd::select(m, a, b); }
V vsqrt(const V& x) { return xsimd::sqrt(x); }
V vabs(const V& x) { return xsimd::abs(x); }
template <class M>
bool any(const M& m) { return xsimd::any(m); }
#else
using V = double;
constexpr int kWidth = 1;
V load(const double* p) { return *p; }
void store(double* p, const V& v) { *p = v; }
V sel(bool m, const V& a, const V& b) { return m ? a : b; }
V vsqrt(const V& x) { return std::sqrt(x); }
V vabs(const V& x) { return std::abs(x); }
bool any(bool m) { return m; }
#endif

struct X {
  V y, v, pa, pb, z;
};

//! The constants of kWidth lanes from lane `at`.
struct P {
  V mass, area_a, area_b, rod_force, va0, vb0, rt, p0, ps, ks, ke, kr, coulomb, viscous, stiffness, damping;
  std::array<V, 4> theta;
  V os, oe;
  P(const BatchPlant::Lanes& l, int at) {
    const auto i = static_cast<std::size_t>(at);
    mass = load(&l.mass[i]), area_a = load(&l.area_a[i]), area_b = load(&l.area_b[i]), rod_force = load(&l.rod_force[i]);
    va0 = load(&l.va0[i]), vb0 = load(&l.vb0[i]), rt = load(&l.rt[i]), p0 = load(&l.p0[i]), ps = load(&l.ps[i]);
    ks = load(&l.ks[i]), ke = load(&l.ke[i]), kr = load(&l.kr[i]);
    coulomb = load(&l.coulomb[i]), viscous = load(&l.viscous[i]), stiffness = load(&l.stiffness[i]), damping = load(&l.damping[i]);
    for (std::size_t k = 0; k < 4; ++k) theta[k] = load(&l.theta[k][i]);
    os = load(&l.os[i]), oe = load(&l.oe[i]);
  }
};

// (3.13)/(3.16)
V omega0(const V& r) {
  const V s = vsqrt(V(1.0) - r * r);
  return sel(r >= V(1.0), V(0.0), sel(r <= V(0.0), V(1.0), s));
}
// (3.14)
V isentropic_shape(const V& r, double b0) {
  const V s = (r - V(b0)) / V(1.0 - b0);
  const V root = vsqrt(V(1.0) - s * s);
  return sel(r >= V(1.0), V(0.0), sel(r <= V(b0), V(1.0), root));
}
// (3.12)
V omega(const V& r, double b, double b0) {
  const V o0 = omega0(r);
  V out = o0;
  if (b > 0.0) {
    out = o0 + V(b) * (isentropic_shape(r, b0) - o0);
  } else if (b < 0.0) {
    const V laminar = sel(r <= V(0.0), V(1.0), V(1.0) - r);
    out = o0 + V(b) * (o0 - laminar);
  }
  return sel(r >= V(1.0), V(0.0), out);
}
// (3.11)
V orifice(const V& k, const V& p_low, const V& p_high, double b, double b0) { return k * omega(p_low / p_high, b, b0) * p_high; }

struct Model {
  const plant::PlantParams& s;  // the shared structure
  bool damping_on;

  V load_force(const V& y, const P& p) const {
    const auto& basis = s.load.basis;
    std::array<V, physics::kMaxBasisFunctions> phi{};
    if (basis.kind() == physics::LoadBasisKind::Exponential) {
      const auto& e = basis.exponential_params();
      alignas(64) double arg[kWidth], ex[kWidth];
      store(arg, -V(e.l) * y);
      for (int i = 0; i < kWidth; ++i) ex[i] = std::exp(arg[i]);
      phi[0] = V(e.k) * (V(1.0) - load(ex)) - V(e.m) * y;
    } else {
      for (int i = 0; i < basis.size(); ++i) {
        const auto& f = basis.spline(i);
        V org(f.origin[0]), c0(f.c[0][0]), c1(f.c[0][1]), c2(f.c[0][2]), c3(f.c[0][3]);
        for (int k = 0; k + 1 < f.pieces; ++k) {
          const auto m = y >= V(f.breaks[static_cast<std::size_t>(k)]);
          const auto& c = f.c[static_cast<std::size_t>(k + 1)];
          org = sel(m, V(f.origin[static_cast<std::size_t>(k + 1)]), org);
          c0 = sel(m, V(c[0]), c0), c1 = sel(m, V(c[1]), c1), c2 = sel(m, V(c[2]), c2), c3 = sel(m, V(c[3]), c3);
        }
        const V sy = y - org;
        phi[static_cast<std::size_t>(i)] = c0 + sy * (c1 + sy * (c2 + sy * c3));
      }
    }
    V f(0.0);
    for (int i = 0; i < basis.size(); ++i) f += phi[static_cast<std::size_t>(i)] * p.theta[static_cast<std::size_t>(i)];
    return f;
  }

  // (6.1a)-(6.1e), as plant::plant_derivative_with_force
  X derivative(const X& x, const P& p) const {
    const auto& fl = s.flow;
    const V va = p.va0 + p.area_a * x.y;
    const V vb = p.vb0 - p.area_b * x.y;
    V f_friction = p.coulomb * x.z + p.viscous * x.v;
    if (damping_on) f_friction += p.damping * (p.stiffness * (x.v - vabs(x.v) * x.z) / p.coulomb);
    const V f_pressure = p.area_a * x.pa - p.area_b * x.pb - p.rod_force;
    // each flow only where a lane has it (the scalar plant skips a closed valve's orifice too)
    V w_v(0.0);
    if (const auto open = p.os != V(0.0); any(open)) {
      w_v = sel(open, w_v + orifice(p.ks, x.pa, p.ps, fl.b_supply, fl.critical_ratio) * p.os, w_v);
    }
    if (const auto open = p.oe != V(0.0); any(open)) {
      w_v = sel(open, w_v - orifice(p.ke, p.p0, x.pa, fl.b_exhaust, fl.critical_ratio) * p.oe, w_v);
    }
    V w_r(0.0);
    if (const auto inflow = x.pb < p.p0; any(inflow)) w_r = sel(inflow, orifice(p.kr, x.pb, p.p0, fl.b_in, fl.critical_ratio), w_r);
    if (const auto outflow = p.p0 < x.pb; any(outflow)) w_r = sel(outflow, -orifice(p.kr, p.p0, x.pb, fl.b_out, fl.critical_ratio), w_r);
    const V f_load = load_force(x.y, p);
    X d;
    d.y = x.v;
    d.v = (f_pressure - f_load - f_friction) / p.mass;
    d.pa = (-p.area_a * x.v * x.pa + p.rt * w_v) / va;
    d.pb = (p.area_b * x.v * x.pb + p.rt * w_r) / vb;
    d.z = p.stiffness * (x.v - vabs(x.v) * x.z) / p.coulomb;
    return d;
  }
};

// x + k d, as PlantStateT's operator+ and operator*
X axpy(const X& x, double k, const X& d) {
  const V c(k);
  return {x.y + c * d.y, x.v + c * d.v, x.pa + c * d.pa, x.pb + c * d.pb, x.z + c * d.z};
}
X sum(const X& a, const X& b) { return {a.y + b.y, a.v + b.v, a.pa + b.pa, a.pb + b.pb, a.z + b.z}; }
X scaled(double k, const X& a) {
  const V c(k);
  return {c * a.y, c * a.v, c * a.pa, c * a.pb, c * a.z};
}

bool same_spline(const physics::PiecewisePolynomial& a, const physics::PiecewisePolynomial& b) {
  return a.pieces == b.pieces && a.breaks == b.breaks && a.origin == b.origin && a.c == b.c;
}

}  // namespace

int BatchPlant::simd_width() noexcept { return kWidth; }

bool BatchPlant::compatible(const plant::PlantParams& a, const plant::IntegratorSettings& ia, const plant::PlantParams& b,
                            const plant::IntegratorSettings& ib) noexcept {
  if (!batchable(ia) || ia.kind != ib.kind || ia.step != ib.step) return false;
  const auto &ba = a.load.basis, &bb = b.load.basis;
  if (ba.kind() != bb.kind() || ba.size() != bb.size()) return false;
  if (ba.kind() == physics::LoadBasisKind::Exponential) {
    const auto &ea = ba.exponential_params(), &eb = bb.exponential_params();
    if (ea.k != eb.k || ea.l != eb.l || ea.m != eb.m) return false;
  } else {
    for (int i = 0; i < ba.size(); ++i) {
      if (!same_spline(ba.spline(i), bb.spline(i))) return false;
    }
  }
  const auto &fa = a.flow, &fb = b.flow;
  return fa.b_supply == fb.b_supply && fa.b_exhaust == fb.b_exhaust && fa.b_in == fb.b_in && fa.b_out == fb.b_out &&
         fa.critical_ratio == fb.critical_ratio && fa.duty_start_supply == fb.duty_start_supply &&
         fa.duty_full_supply == fb.duty_full_supply && fa.duty_start_exhaust == fb.duty_start_exhaust &&
         fa.duty_full_exhaust == fb.duty_full_exhaust &&
         (a.friction.deflection_damping != 0.0) == (b.friction.deflection_damping != 0.0);
}

BatchPlant::BatchPlant(std::span<const plant::PlantParams> lanes, const plant::IntegratorSettings& s) noexcept
    : n_(static_cast<int>(std::min<std::size_t>(lanes.size(), kMaxLanes))), first_(lanes[0]), s_(s) {
  damping_on_ = first_.friction.deflection_damping != 0.0;
  for (int i = 0; i < kMaxLanes; ++i) {
    // the padding lanes copy the first clutch: they compute on valid numbers, and nothing reads them
    const plant::PlantParams& p = lanes[static_cast<std::size_t>(i < n_ ? i : 0)];
    const auto k = static_cast<std::size_t>(i);
    const auto& c = p.chamber;
    const auto& f = p.flow;
    l_.mass[k] = p.mass;
    l_.area_a[k] = c.area_a;
    l_.area_b[k] = c.area_b;
    l_.rod_force[k] = c.area_rod * c.ambient_pressure;
    l_.va0[k] = c.volume_a0;
    l_.vb0[k] = c.volume_b0;
    l_.rt[k] = c.gas_constant * c.temperature;
    l_.p0[k] = c.ambient_pressure;
    l_.ks[k] = f.density * f.conductance_supply;
    l_.ke[k] = f.density * f.conductance_exhaust;
    l_.kr[k] = f.density * f.conductance_restriction;
    l_.coulomb[k] = p.friction.coulomb;
    l_.viscous[k] = p.friction.viscous;
    l_.stiffness[k] = p.friction.stiffness;
    l_.damping[k] = p.friction.deflection_damping * p.friction.coulomb / p.friction.stiffness;
    l_.stroke[k] = p.stroke;
    for (std::size_t j = 0; j < 4; ++j) l_.theta[j][k] = p.load.theta[j];
    set_supply_pressure(i, f.supply_pressure);
    set_state(i, plant::initial_state(p));
  }
}

void BatchPlant::set_state(int lane, const plant::PlantState& x) noexcept {
  const auto k = static_cast<std::size_t>(lane);
  l_.y[k] = x.y, l_.v[k] = x.v, l_.pa[k] = x.p_a, l_.pb[k] = x.p_b, l_.z[k] = x.z;
}

plant::PlantState BatchPlant::state(int lane) const noexcept {
  const auto k = static_cast<std::size_t>(lane);
  return {l_.y[k], l_.v[k], l_.pa[k], l_.pb[k], l_.z[k]};
}

void BatchPlant::set_supply_pressure(int lane, double p) noexcept {
  const auto k = static_cast<std::size_t>(lane);
  l_.ps[k] = p;
}

void BatchPlant::step(const ValveCommand* duties, Status* status) noexcept {
  const auto& f = first_.flow;
  for (int i = 0; i < n_; ++i) {
    const auto k = static_cast<std::size_t>(i);
    l_.os[k] = physics::mean_valve_opening(duties[i].supply, f.duty_start_supply, f.duty_full_supply);
    l_.oe[k] = physics::mean_valve_opening(duties[i].exhaust, f.duty_start_exhaust, f.duty_full_exhaust);
  }
  const Model model{first_, damping_on_};
  const double dt = s_.step;
  for (int at = 0; at < n_; at += kWidth) {
    const auto a = static_cast<std::size_t>(at);
    const P p(l_, at);
    const X x{load(&l_.y[a]), load(&l_.v[a]), load(&l_.pa[a]), load(&l_.pb[a]), load(&l_.z[a])};
    X next;
    if (s_.kind == plant::Integrator::Rk4) {
      const X k1 = model.derivative(x, p);
      const X k2 = model.derivative(axpy(x, 0.5 * dt, k1), p);
      const X k3 = model.derivative(axpy(x, 0.5 * dt, k2), p);
      const X k4 = model.derivative(axpy(x, dt, k3), p);
      next = axpy(x, dt / 6.0, sum(sum(sum(k1, scaled(2.0, k2)), scaled(2.0, k3)), k4));
    } else {
      next = axpy(x, dt, model.derivative(x, p));
    }
    // the end stops (plant::apply_end_stops)
    const V stroke = load(&l_.stroke[a]);
    const auto low = next.y <= V(0.0);
    const auto high = !low && next.y >= stroke;
    next.v = sel(low && next.v < V(0.0), V(0.0), next.v);
    next.v = sel(high && next.v > V(0.0), V(0.0), next.v);
    next.y = sel(low, V(0.0), sel(high, stroke, next.y));
    store(&l_.y[a], next.y), store(&l_.v[a], next.v), store(&l_.pa[a], next.pa), store(&l_.pb[a], next.pb), store(&l_.z[a], next.z);
  }
  for (int i = 0; i < n_; ++i) status[i] = plant::check_state(l_.ps[static_cast<std::size_t>(i)], state(i));
}

}  // namespace epclutch::sim
