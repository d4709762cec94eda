#include "derive.hpp"

#include <algorithm>
#include <functional>
#include <map>
#include <optional>
#include <set>

namespace biodyn::gen {
namespace {

using GiNaC::ex;
using GiNaC::numeric;

// The coordinates by symbol, and derivatives that visit only the coordinates
// an expression contains: a chain's centre of mass k is a sum of k terms, and
// differentiating every term by every coordinate made the derivation grow as
// N^3 (most of the 3.7 s of pendulum_chain_60).
class Coordinates {
 public:
  explicit Coordinates(const Model& model) : model_(model) {
    for (size_t i = 0; i < model.coordinates.size(); ++i) index_.emplace(model.coordinates[i].q, static_cast<int>(i));
  }

  // The coordinates `e` contains, ascending.
  std::set<int> in(const ex& e) const {
    std::set<int> found;
    for (GiNaC::const_preorder_iterator it = e.preorder_begin(); it != e.preorder_end(); ++it)
      if (GiNaC::is_a<GiNaC::symbol>(*it))
        if (auto f = index_.find(*it); f != index_.end()) found.insert(f->second);
    return found;
  }

  // The nonzero partial derivatives de/dq_i, by coordinate index; each term
  // of a sum is differentiated only by the coordinates it contains.
  std::map<int, ex> gradient(const ex& e) const {
    std::map<int, GiNaC::exvector> terms;
    auto add_term = [&](const ex& t) {
      for (int i : in(t)) {
        const ex d = GiNaC::diff(t, model_.coordinates[i].q);
        if (!d.is_zero()) terms[i].push_back(d);
      }
    };
    if (GiNaC::is_a<GiNaC::add>(e)) {
      for (size_t k = 0; k < e.nops(); ++k) add_term(e.op(k));
    } else {
      add_term(e);
    }
    std::map<int, ex> out;
    for (auto& [i, v] : terms) {
      const ex d = GiNaC::add(v);
      if (!d.is_zero()) out.emplace(i, d);
    }
    return out;
  }

  // sum_i f_i qd_i for a sparse f.
  ex rates_times(const std::map<int, ex>& f) const {
    GiNaC::exvector terms;
    for (const auto& [i, e] : f) terms.push_back(e * model_.coordinates[i].qd);
    return GiNaC::add(terms);
  }

  // d e / dt for an expression of q (and q'; no accelerations needed here).
  ex time_derivative(const ex& e) const { return rates_times(gradient(e)); }

 private:
  const Model& model_;
  std::map<ex, int, GiNaC::ex_is_less> index_;
};

// Generalised forces of the passive loads: Q = magnitude * d(conjugate)/dq,
// or J_point^T f for a force at a point.
void add_passive_loads(const Model& model, const Coordinates& coordinates, GiNaC::matrix& forcing) {
  for (const auto& load : model.loads) {
    if (load.at_point) {
      for (const auto& [i, d] : coordinates.gradient(load.point_x)) forcing(i, 0) += load.force_x * d;
      for (const auto& [i, d] : coordinates.gradient(load.point_y)) forcing(i, 0) += load.force_y * d;
    } else {
      for (const auto& [i, d] : coordinates.gradient(load.conjugate)) forcing(i, 0) += load.magnitude * d;
    }
  }
}

// Sums of items over sets of indices, as running sums: the sum over
// {t_1 < ... < t_k} is the sum over that set without its first (or last)
// element plus one item, so sets that nest (a chain's segments beyond a
// joint, the joints before a segment) share all but one addition. Named as
// lets of the dynamics.
class RunningSums {
 public:
  explicit RunningSums(Dynamics& d) : d_(d) {}

  // tag: which family of items; drop_first: the nesting to build when no
  // smaller set is known yet (suffixes: true, prefixes: false).
  ex sum(int tag, const std::vector<size_t>& set, const std::function<ex(size_t)>& item, bool drop_first) {
    if (set.empty()) return 0;
    if (set.size() == 1) return item(set[0]);
    const auto key = std::make_pair(tag, set);
    if (auto it = memo_.find(key); it != memo_.end()) return it->second;
    const std::vector<size_t> rest_first(set.begin() + 1, set.end()), rest_last(set.begin(), set.end() - 1);
    const bool first_known = memo_.count({tag, rest_first}) > 0, last_known = memo_.count({tag, rest_last}) > 0;
    const bool first = first_known || (!last_known && drop_first);
    const ex value = first ? sum(tag, rest_first, item, drop_first) + item(set.front())
                           : sum(tag, rest_last, item, drop_first) + item(set.back());
    const ex named = name(value);
    memo_.emplace(key, named);
    return named;
  }

  // sum over (t, r) of r item(t): the items with r = 1 as a running sum.
  ex weighted(int tag, const std::vector<std::pair<size_t, numeric>>& pairs, const std::function<ex(size_t)>& item,
              bool drop_first) {
    std::vector<size_t> unit_set;
    GiNaC::exvector terms;
    for (const auto& [t, r] : pairs) {
      if (r == 1) {
        unit_set.push_back(t);
      } else {
        terms.push_back(r * item(t));
      }
    }
    terms.push_back(sum(tag, unit_set, item, drop_first));
    return GiNaC::add(terms);
  }

  ex name(const ex& value) {
    if (GiNaC::is_a<GiNaC::symbol>(value) || GiNaC::is_a<GiNaC::numeric>(value)) return value;
    GiNaC::symbol s("sum_" + std::to_string(d_.lets.size()));
    d_.lets.emplace_back(s, value);
    return s;
  }

  // name(value), one let for equal values.
  ex name_once(const ex& value) {
    if (auto it = named_values_.find(value); it != named_values_.end()) return it->second;
    const ex named = name(value);
    named_values_.emplace(value, named);
    return named;
  }

 private:
  Dynamics& d_;
  std::map<std::pair<int, std::vector<size_t>>, ex> memo_;
  std::map<ex, ex, GiNaC::ex_is_less> named_values_;
};

// The Jacobian form, grouped so that a chain's kernels need O(N^2)
// operations instead of O(N^3). The point Jacobian column of a segment for
// coordinate i is, for a chain in absolute angles, the same vector
// L_i (cos q_i, sin q_i) for every segment beyond link i (and half of it for
// link i). So, per coordinate, the columns are grouped into directions
// d = f u (f their common factor, r_s the rational factor of segment s), and
//   M_ij = sum over directions a of i, b of j: f_a f_b (u_a . u_b) sum_s w_s r_sa r_sb,
//   F_i  = -sum over directions a of i: f_a u_a . sum_s r_sa w_s (a_s - g),
//   a_s  = sum over the directions c of segment s: r_sc (d/dt d_c) q'_c,
// w_s the mass (translation) or the inertia (rotation), a_s the velocity
// product acceleration (dJ/dt) q' and g gravity (none for rotations). The sums
// over segments and directions are running sums (RunningSums), and
// u_a . u_a loses its cos^2 + sin^2.
struct Direction {
  size_t coordinate = 0;
  std::vector<ex> components;                        // primitive (x, y) for translation, (angle) for rotation
  ex factor = 1;                                     // common factor f of the components
  std::vector<ex> unit;                              // components / f
  std::vector<std::pair<size_t, numeric>> segments;  // contribution index, r_s (ascending)
  std::vector<ex> rate;                              // (d/dt d) q'_i
};

struct Contribution {
  ex weight;                                     // mass or inertia
  std::vector<std::pair<size_t, numeric>> columns;  // direction id, r
  std::vector<ex> acceleration;                  // a_s - g, or the angular one
};

// r and the primitive part of a Jacobian column (components / r).
std::pair<numeric, std::vector<ex>> primitive(const std::vector<ex>& components) {
  numeric numerators = 0, denominators = 1;
  for (const ex& c : components) {
    const numeric k = c.integer_content();
    if (k.is_zero()) continue;
    numerators = GiNaC::gcd(numerators, k.numer());
    denominators = GiNaC::lcm(denominators, k.denom());
  }
  const numeric r = numerators.is_zero() ? numeric(1) : numerators / denominators;
  std::vector<ex> out;
  for (const ex& c : components) out.push_back(c / r);
  return {r, out};
}

// The factors of a product (or the expression itself), numbers left out.
GiNaC::exvector factors_of(const ex& e) {
  GiNaC::exvector out;
  if (GiNaC::is_a<GiNaC::mul>(e)) {
    for (size_t k = 0; k < e.nops(); ++k)
      if (!GiNaC::is_a<GiNaC::numeric>(e.op(k))) out.push_back(e.op(k));
  } else if (!GiNaC::is_a<GiNaC::numeric>(e)) {
    out.push_back(e);
  }
  return out;
}

// The factors common to every nonzero component, free of the coordinates.
ex common_factor(const std::vector<ex>& components, const Coordinates& coordinates) {
  GiNaC::exvector common;
  bool first = true;
  for (const ex& c : components) {
    if (c.is_zero()) continue;
    GiNaC::exvector f = factors_of(c);
    if (first) {
      for (const ex& x : f)
        if (coordinates.in(x).empty()) common.push_back(x);
      first = false;
      continue;
    }
    GiNaC::exvector kept;
    for (const ex& x : common) {
      auto it = std::find_if(f.begin(), f.end(), [&](const ex& y) { return y.is_equal(x); });
      if (it == f.end()) continue;
      kept.push_back(x);
      f.erase(it);
    }
    common = kept;
  }
  return GiNaC::mul(common);
}

size_t tree_size(const ex& e) {
  size_t n = 0;
  for (GiNaC::const_preorder_iterator it = e.preorder_begin(); it != e.preorder_end(); ++it) ++n;
  return n;
}

// a . b, with sin(x)^2 + cos(x)^2 = 1 applied where it makes the result smaller.
ex dot(const std::vector<ex>& a, const std::vector<ex>& b) {
  GiNaC::exvector terms;
  for (size_t k = 0; k < a.size(); ++k)
    if (!a[k].is_zero() && !b[k].is_zero()) terms.push_back(a[k] * b[k]);
  const ex plain = GiNaC::add(terms);
  if (terms.size() < 2 || !plain.has(GiNaC::pow(GiNaC::sin(GiNaC::wild()), 2))) return plain;
  const ex simpler = plain.subs(GiNaC::pow(GiNaC::sin(GiNaC::wild()), 2) == 1 - GiNaC::pow(GiNaC::cos(GiNaC::wild()), 2),
                                GiNaC::subs_options::algebraic)
                         .expand();
  return tree_size(simpler) < tree_size(plain) ? simpler : plain;
}

void jacobian_form(const Model& model, const Coordinates& coordinates, Dynamics& d) {
  const size_t n = model.coordinates.size();
  RunningSums sums(d);
  // kind 0: translation (weight = mass), kind 1: rotation (inertia).
  std::vector<Contribution> contributions[2];
  std::vector<Direction> directions[2];
  std::vector<std::vector<size_t>> of_coordinate[2] = {std::vector<std::vector<size_t>>(n),
                                                       std::vector<std::vector<size_t>>(n)};
  std::vector<std::map<ex, size_t, GiNaC::ex_is_less>> keys[2] = {
      std::vector<std::map<ex, size_t, GiNaC::ex_is_less>>(n), std::vector<std::map<ex, size_t, GiNaC::ex_is_less>>(n)};
  const GiNaC::symbol kx("direction_x"), ky("direction_y"), kw("direction_w");

  auto add_column = [&](int kind, size_t i, const std::vector<ex>& column, size_t contribution) {
    auto [r, unit] = primitive(column);
    const ex key = kind == 0 ? unit[0] * kx + unit[1] * ky : unit[0] * kw;
    auto& by_key = keys[kind][i];
    auto it = by_key.find(key);
    if (it == by_key.end()) {
      if (auto neg = by_key.find(-key); neg != by_key.end()) {
        it = neg;
        r = -r;
      }
    }
    if (it == by_key.end()) {
      it = by_key.emplace(key, directions[kind].size()).first;
      Direction dir;
      dir.coordinate = i;
      dir.components = unit;
      dir.factor = common_factor(unit, coordinates);
      for (const ex& c : unit) dir.unit.push_back(c / dir.factor);
      for (const ex& c : unit) dir.rate.push_back(coordinates.time_derivative(c) * model.coordinates[i].qd);
      of_coordinate[kind][i].push_back(directions[kind].size());
      directions[kind].push_back(std::move(dir));
    }
    directions[kind][it->second].segments.emplace_back(contribution, r);
    contributions[kind][contribution].columns.emplace_back(it->second, r);
  };

  // contribution index of each segment per kind (none: no mass or no motion)
  std::vector<std::optional<size_t>> contribution_of[2] = {std::vector<std::optional<size_t>>(model.segments.size()),
                                                           std::vector<std::optional<size_t>>(model.segments.size())};
  for (size_t segment = 0; segment < model.segments.size(); ++segment) {
    const Segment& s = model.segments[segment];
    const auto jx = coordinates.gradient(s.com_x), jy = coordinates.gradient(s.com_y);
    const auto jw = coordinates.gradient(s.angle);
    std::set<int> moved;
    for (const auto& [i, e] : jx) moved.insert(i);
    for (const auto& [i, e] : jy) moved.insert(i);
    if (!moved.empty() && !s.mass.is_zero()) {
      const size_t c = contributions[0].size();
      contribution_of[0][segment] = c;
      contributions[0].push_back({s.mass, {}, {}});
      for (int i : moved) {
        const auto x = jx.find(i), y = jy.find(i);
        add_column(0, i, {x == jx.end() ? ex(0) : x->second, y == jy.end() ? ex(0) : y->second}, c);
      }
    }
    if (!jw.empty() && !s.inertia.is_zero()) {
      const size_t c = contributions[1].size();
      contribution_of[1][segment] = c;
      contributions[1].push_back({s.inertia, {}, {}});
      for (const auto& [i, e] : jw) add_column(1, i, {e}, c);
    }
  }

  // Items of the running sums: a (kind, component, what) tag each.
  auto tag = [](int kind, size_t component, int what) { return (what * 2 + kind) * 4 + static_cast<int>(component); };
  const ex gravity[2] = {model.gravity_x, model.gravity_y};
  // The kinetic energy from the velocities as running sums over the
  // directions, v_s = sum_c r_sc d_c q'_c (the energy kernel; O(N) for a chain).
  std::vector<ex> kinetic(model.segments.size(), 0);
  for (int kind = 0; kind < 2; ++kind) {
    const auto& dirs = directions[kind];
    const size_t width = kind == 0 ? 2 : 1;
    for (size_t segment = 0; segment < model.segments.size(); ++segment) {
      if (!contribution_of[kind][segment]) continue;
      const Contribution& c = contributions[kind][*contribution_of[kind][segment]];
      GiNaC::exvector squares;
      for (size_t k = 0; k < width; ++k) {
        auto item = [&](size_t id) { return dirs[id].components[k] * model.coordinates[dirs[id].coordinate].qd; };
        const ex v = sums.name(sums.weighted(tag(kind, k, 3), c.columns, item, false));
        squares.push_back(v * v);
      }
      kinetic[segment] += c.weight * GiNaC::add(squares) / 2;
    }
  }
  d.kinetic = kinetic;
  for (int kind = 0; kind < 2; ++kind) {
    const auto& dirs = directions[kind];
    const size_t width = kind == 0 ? 2 : 1;
    // a_s - g of every segment: a running sum over its directions with r = 1.
    for (Contribution& c : contributions[kind]) {
      for (size_t k = 0; k < width; ++k) {
        const ex a = sums.weighted(tag(kind, k, 0), c.columns, [&](size_t id) { return dirs[id].rate[k]; }, false);
        c.acceleration.push_back(sums.name(kind == 0 ? a - gravity[k] : a));
      }
    }
    const auto& parts = contributions[kind];
    // F_i -= f_a u_a . sum_s r_sa w_s (a_s - g)
    for (const Direction& a : dirs) {
      std::vector<ex> load;
      for (size_t k = 0; k < width; ++k) {
        auto item = [&](size_t s) { return parts[s].weight * parts[s].acceleration[k]; };
        load.push_back(sums.weighted(tag(kind, k, 1), a.segments, item, true));
      }
      GiNaC::exvector terms;
      for (size_t k = 0; k < width; ++k)
        if (!a.unit[k].is_zero()) terms.push_back(a.unit[k] * load[k]);
      d.forcing(a.coordinate, 0) -= a.factor * GiNaC::add(terms);
    }
    // M_ij += f_a f_b (u_a . u_b) sum over common segments of w_s r_sa r_sb
    for (size_t i = 0; i < n; ++i) {
      for (size_t j = i; j < n; ++j) {
        GiNaC::exvector entry;
        for (size_t ia : of_coordinate[kind][i]) {
          for (size_t ib : of_coordinate[kind][j]) {
            const Direction &a = dirs[ia], &b = dirs[ib];
            // the common segments with r_sa r_sb (both lists ascend: merge)
            std::vector<std::pair<size_t, numeric>> common;
            auto p = a.segments.begin(), q = b.segments.begin();
            while (p != a.segments.end() && q != b.segments.end()) {
              if (p->first < q->first) {
                ++p;
              } else if (q->first < p->first) {
                ++q;
              } else {
                common.emplace_back(p->first, p->second * q->second);
                ++p, ++q;
              }
            }
            if (common.empty()) continue;
            const ex c = sums.weighted(tag(kind, 0, 2), common, [&](size_t s) { return parts[s].weight; }, true);
            if (c.is_zero()) continue;
            if (ia == ib) {
              entry.push_back(c * GiNaC::pow(a.factor, 2) * dot(a.unit, a.unit));
            } else {
              // c f_b is the same for every i < j of a chain, f_a u_a for every j.
              std::vector<ex> scaled;
              for (const ex& u : a.unit) scaled.push_back(sums.name_once(a.factor * u));
              entry.push_back(sums.name_once(c * b.factor) * dot(scaled, b.unit));
            }
          }
        }
        if (entry.empty()) continue;
        d.mass_matrix(i, j) += GiNaC::add(entry);
        if (j != i) d.mass_matrix(j, i) = d.mass_matrix(i, j);
      }
    }
  }
}


// ----- Before issue 14: per segment --------------------------------------

// d e / dt for an expression of q and q' (no accelerations needed here).
ex time_derivative_q(const Model& model, const ex& e) {
  ex out = 0;
  for (const auto& c : model.coordinates) {
    const ex d = GiNaC::diff(e, c.q);
    if (!d.is_zero()) out += d * c.qd;
  }
  return out;
}

ex rate_of(const Model& model, const ex& e) { return time_derivative_q(model, e); }

// Generalised forces of the passive loads: Q = magnitude * d(conjugate)/dq,
// or J_point^T f for a force at a point.
void add_passive_loads_per_coordinate(const Model& model, GiNaC::matrix& forcing) {
  for (const auto& load : model.loads) {
    for (size_t i = 0; i < model.coordinates.size(); ++i) {
      const GiNaC::symbol& q = model.coordinates[i].q;
      if (load.at_point) {
        forcing(i, 0) += load.force_x * GiNaC::diff(load.point_x, q) + load.force_y * GiNaC::diff(load.point_y, q);
      } else {
        forcing(i, 0) += load.magnitude * GiNaC::diff(load.conjugate, q);
      }
    }
  }
}

// The derivation as it was before the running sums, segment by segment and
// coordinate by coordinate: literal Lagrange, and the Jacobian form of
// models with constraints, whose kernels (and so the figures of their
// studies, some sensitive to rounding) stay as they were.
Dynamics per_segment(const Model& model, Derivation derivation) {
  const size_t n = model.coordinates.size();
  const size_t nu = model.inputs.size();
  const size_t nc = model.constraints.size();
  Dynamics d{GiNaC::matrix(n, n),  GiNaC::matrix(n, 1), GiNaC::matrix(n, nu), GiNaC::matrix(nc, 1),
             GiNaC::matrix(nc, n), GiNaC::matrix(nc, 1), GiNaC::matrix(n, 1), {}, {}, {}};

  for (const auto& s : model.segments) {
    const ex vx = rate_of(model, s.com_x);
    const ex vy = rate_of(model, s.com_y);
    const ex w = rate_of(model, s.angle);
    d.kinetic.push_back(s.mass * (vx * vx + vy * vy) / 2 + s.inertia * w * w / 2);
    d.potential.push_back(-s.mass * (model.gravity_x * s.com_x + model.gravity_y * s.com_y));
  }

  if (derivation == Derivation::kLagrange) {
    for (size_t k = 0; k < model.segments.size(); ++k) {
      const ex& t = d.kinetic[k];
      for (size_t i = 0; i < n; ++i) {
        const ex dt_dqd = GiNaC::diff(t, model.coordinates[i].qd);
        if (dt_dqd.is_zero()) continue;
        for (size_t j = 0; j < n; ++j) {
          d.mass_matrix(i, j) += GiNaC::diff(dt_dqd, model.coordinates[j].qd);
          // d/dt dT/dqd_i = M_ij qdd_j + (d2T / dqd_i dq_j) qd_j
          d.forcing(i, 0) -= GiNaC::diff(dt_dqd, model.coordinates[j].q) * model.coordinates[j].qd;
        }
      }
      for (size_t i = 0; i < n; ++i) d.forcing(i, 0) += GiNaC::diff(t, model.coordinates[i].q);
    }
  } else {
    for (const auto& s : model.segments) {
      std::vector<ex> jx(n), jy(n), jw(n);
      for (size_t i = 0; i < n; ++i) {
        jx[i] = GiNaC::diff(s.com_x, model.coordinates[i].q);
        jy[i] = GiNaC::diff(s.com_y, model.coordinates[i].q);
        jw[i] = GiNaC::diff(s.angle, model.coordinates[i].q);
      }
      // (dJ/dt) q' for the centre of mass and the angle.
      ex ax = 0, ay = 0, aw = 0;
      for (size_t i = 0; i < n; ++i) {
        const auto& qd = model.coordinates[i].qd;
        if (!jx[i].is_zero()) ax += time_derivative_q(model, jx[i]) * qd;
        if (!jy[i].is_zero()) ay += time_derivative_q(model, jy[i]) * qd;
        if (!jw[i].is_zero()) aw += time_derivative_q(model, jw[i]) * qd;
      }
      for (size_t i = 0; i < n; ++i) {
        if (jx[i].is_zero() && jy[i].is_zero() && jw[i].is_zero()) continue;
        for (size_t j = 0; j < n; ++j) {
          const ex mij = s.mass * (jx[i] * jx[j] + jy[i] * jy[j]) + s.inertia * jw[i] * jw[j];
          if (!mij.is_zero()) d.mass_matrix(i, j) += mij;
        }
        d.forcing(i, 0) -= s.mass * (jx[i] * ax + jy[i] * ay) + s.inertia * jw[i] * aw;
      }
    }
  }

  for (size_t k = 0; k < model.segments.size(); ++k)
    for (size_t i = 0; i < n; ++i) d.forcing(i, 0) -= GiNaC::diff(d.potential[k], model.coordinates[i].q);
  add_passive_loads_per_coordinate(model, d.passive_forces);
  for (size_t i = 0; i < n; ++i) d.forcing(i, 0) += d.passive_forces(i, 0);

  for (size_t j = 0; j < nu; ++j)
    for (size_t i = 0; i < n; ++i) d.input_matrix(i, j) = GiNaC::diff(model.inputs[j].conjugate, model.coordinates[i].q);

  for (size_t r = 0; r < nc; ++r) {
    d.constraints(r, 0) = model.constraints[r];
    ex velocity = 0;  // J_r q'
    for (size_t i = 0; i < n; ++i) {
      d.constraint_jacobian(r, i) = GiNaC::diff(model.constraints[r], model.coordinates[i].q);
      velocity += d.constraint_jacobian(r, i) * model.coordinates[i].qd;
    }
    d.constraint_bias(r, 0) = -time_derivative_q(model, velocity);
  }
  return d;
}

}  // namespace

Dynamics derive(const Model& model, Derivation derivation) {
  if (derivation == Derivation::kLagrange || !model.constraints.empty()) return per_segment(model, derivation);
  // The Jacobian form in running sums (models without constraints).
  const size_t n = model.coordinates.size();
  const size_t nu = model.inputs.size();
  Dynamics d{GiNaC::matrix(n, n),  GiNaC::matrix(n, 1), GiNaC::matrix(n, nu), GiNaC::matrix(0, 1),
             GiNaC::matrix(0, n), GiNaC::matrix(0, 1), GiNaC::matrix(n, 1), {}, {}, {}};
  const Coordinates coordinates(model);
  for (const auto& s : model.segments)
    d.potential.push_back(-s.mass * (model.gravity_x * s.com_x + model.gravity_y * s.com_y));
  jacobian_form(model, coordinates, d);  // M, F (gravity as J^T m g) and the kinetic energy
  add_passive_loads(model, coordinates, d.passive_forces);
  for (size_t i = 0; i < n; ++i) d.forcing(i, 0) += d.passive_forces(i, 0);
  for (size_t j = 0; j < nu; ++j)
    for (const auto& [i, e] : coordinates.gradient(model.inputs[j].conjugate)) d.input_matrix(i, j) = e;
  return d;
}

GiNaC::ex inline_lets(const Dynamics& d, const GiNaC::ex& e) {
  ex out = e;
  for (auto it = d.lets.rbegin(); it != d.lets.rend(); ++it) out = out.subs(it->first == it->second);
  return out;
}

}  // namespace biodyn::gen
