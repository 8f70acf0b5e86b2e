// An independent, slow re-statement of SESIMP's ranking (paper sections 3-4, Eqs. 3-9) for the
// rule tests of tests/test_rules.cpp: on a tiny mesh with most vertices locked, it predicts the
// first half-edge collapse the simplifier takes with the guard off (guard_slack = 0, the paper's
// ranking alone). Each term can be switched off or changed, so that a test can show (as a checked
// precondition) that the mesh it uses tells the right rule from the broken one.
//
//   Cost(s -> t) = (kappa(s) + kappa_b(s)) * (C(s, t) + C_b(s, t))
//   C(s, t)   = sum over faces f of s without t of |n_c| - n_c . n^_p          (Eqs. 3-4)
//               n_c: the raw normal of f with s moved to t, n^_p: f's unit normal now
//   kappa(s)  = sum over the edges of FR_s between two faces of w_e 2 A1 A2 (1 - n^1 . n^2)  (Eq. 5)
//               = spokes (s, x): |r1||r2| - r1.r2; link edges (a face of s and its flap): half that
//   kappa_b   = (L_sr L_st)^2 (lambda + D3), D3 = 1 - v^_sr . v^_ts           (Eq. 8)
//   C_b       = A_fr (D1 + D2), D1 = 1 - n^_fr . n^_fb, D2 = 1 - v^_rs . v^_rt (Eq. 7)
// for a border vertex s with border neighbours r and t (t the target). A candidate whose surviving
// face turns by more than the fold-over angle (or loses its area) is refused.
#pragma once

#include "meshes.h"

#include <array>
#include <cmath>
#include <cstdint>
#include <limits>
#include <map>
#include <set>
#include <utility>
#include <vector>

namespace lodtest {

struct SesimpVariant {
    bool flipped_sign = false;  // C sums |n_c| + n_c . n^_p (the survivor)
    bool no_flap = false;       // kappa without the link-edge (flap) term
    bool no_spoke = false;      // kappa without the spoke term
    bool no_cb = false;         // no C_b
    bool no_kappa_b = false;    // no kappa_b
    bool d3_plus = false;       // D3 = 1 + v^_sr . v^_ts (the angle at s measured the wrong way)
    bool no_d2 = false;         // C_b without D2
    double lambda = 1.0;
    double foldover_deg = 90.0;
};

struct Collapse {
    uint32_t s = UINT32_MAX, t = UINT32_MAX;
    double cost = std::numeric_limits<double>::infinity();
    double runner_up = std::numeric_limits<double>::infinity();  // the next best (s', t') of another s or t
    bool operator==(const Collapse& o) const { return s == o.s && t == o.t; }
    bool operator!=(const Collapse& o) const { return !(*this == o); }
};

class SesimpReference {
public:
    using V3 = std::array<double, 3>;
    explicit SesimpReference(const TestMesh& m) : m_(m) {
        for (uint32_t f = 0; f < m.triangleCount(); ++f)
            for (int k = 0; k < 3; ++k) {
                uint32_t a = m.indices[3 * f + k], b = m.indices[3 * f + (k + 1) % 3];
                edges_[key(a, b)].push_back(f);
            }
    }

    static V3 sub(V3 a, V3 b) { return {a[0] - b[0], a[1] - b[1], a[2] - b[2]}; }
    static double dot(V3 a, V3 b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }
    static V3 cross(V3 a, V3 b) { return {a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]}; }
    static double len(V3 a) { return std::sqrt(dot(a, a)); }
    static V3 unit(V3 a) {
        double l = len(a);
        return {a[0] / l, a[1] / l, a[2] / l};
    }
    V3 p(uint32_t v) const { return {m_.positions[3 * v], m_.positions[3 * v + 1], m_.positions[3 * v + 2]}; }
    uint32_t corner(uint32_t f, int k) const { return m_.indices[3 * f + k]; }
    V3 rawNormal(uint32_t f) const { return cross(sub(p(corner(f, 1)), p(corner(f, 0))), sub(p(corner(f, 2)), p(corner(f, 0)))); }
    // The corners of face f rotated to start at s: (s, a, b).
    std::array<uint32_t, 3> at(uint32_t f, uint32_t s) const {
        for (int k = 0; k < 3; ++k)
            if (corner(f, k) == s) return {s, corner(f, (k + 1) % 3), corner(f, (k + 2) % 3)};
        return {UINT32_MAX, UINT32_MAX, UINT32_MAX};
    }
    std::vector<uint32_t> facesOf(uint32_t s) const {
        std::vector<uint32_t> out;
        for (uint32_t f = 0; f < m_.triangleCount(); ++f)
            if (at(f, s)[0] == s) out.push_back(f);
        return out;
    }
    // The other face on edge (a, b) than f, or UINT32_MAX (a border edge).
    uint32_t across(uint32_t f, uint32_t a, uint32_t b) const {
        auto it = edges_.find(key(a, b));
        if (it == edges_.end() || it->second.size() != 2) return UINT32_MAX;
        return it->second[0] == f ? it->second[1] : it->second[0];
    }
    // Border neighbours of s (edges with one face), in no particular order.
    std::vector<uint32_t> borderNeighbours(uint32_t s) const {
        std::set<uint32_t> out;
        for (uint32_t f : facesOf(s)) {
            auto c = at(f, s);
            for (uint32_t x : {c[1], c[2]})
                if (edges_.at(key(s, x)).size() == 1) out.insert(x);
        }
        return {out.begin(), out.end()};
    }
    std::vector<uint32_t> neighbours(uint32_t s) const {
        std::set<uint32_t> out;
        for (uint32_t f : facesOf(s)) {
            auto c = at(f, s);
            out.insert(c[1]);
            out.insert(c[2]);
        }
        return {out.begin(), out.end()};
    }

    double kappa(uint32_t s, const SesimpVariant& v) const {
        double k = 0;
        for (uint32_t f : facesOf(s)) {
            auto c = at(f, s);
            V3 r = rawNormal(f);
            uint32_t g = across(f, s, c[2]);  // the spoke (s, b)
            if (g != UINT32_MAX && !v.no_spoke) {
                V3 q = rawNormal(g);
                k += len(r) * len(q) - dot(r, q);
            }
            uint32_t h = across(f, c[1], c[2]);  // the link edge (a, b): the flap
            if (h != UINT32_MAX && !v.no_flap) {
                V3 q = rawNormal(h);
                k += 0.5 * (len(r) * len(q) - dot(r, q));
            }
        }
        return k;
    }
    // C(s, t) (+ C_b for a border s); infinity when a surviving face folds.
    double surviving(uint32_t s, uint32_t t, const SesimpVariant& v) const {
        double cos_fold = std::cos(v.foldover_deg * 3.14159265358979 / 180.0);
        double cost = 0;
        std::vector<uint32_t> fan = facesOf(s);
        for (uint32_t f : fan) {
            auto c = at(f, s);
            if (c[1] == t || c[2] == t) continue;
            V3 nc = cross(sub(p(c[1]), p(t)), sub(p(c[2]), p(t)));
            V3 np = unit(rawNormal(f));
            double l = len(nc), d = dot(nc, np);
            if (!(l > 0) || d - cos_fold * l < 0) return std::numeric_limits<double>::infinity();
            cost += v.flipped_sign ? l + d : l - d;
        }
        std::vector<uint32_t> line = borderNeighbours(s);
        if (line.size() == 2 && !v.no_cb) {
            uint32_t r = line[0] == t ? line[1] : line[0];
            double d2 = v.no_d2 ? 0 : 1 - dot(unit(sub(p(s), p(r))), unit(sub(p(t), p(r))));
            for (uint32_t fb : fan) {
                auto cb = at(fb, s);
                if (cb[1] != t && cb[2] != t) continue;
                for (uint32_t fr : fan) {
                    auto cr = at(fr, s);
                    if (cr[1] != r && cr[2] != r) continue;
                    double d1 = 1 - dot(unit(rawNormal(fr)), unit(rawNormal(fb)));
                    cost += 0.5 * len(rawNormal(fr)) * (d1 + d2);
                }
            }
        }
        return cost;
    }
    double kappaB(uint32_t s, const SesimpVariant& v) const {
        std::vector<uint32_t> line = borderNeighbours(s);
        if (line.size() != 2 || v.no_kappa_b) return 0;
        V3 sr = sub(p(line[0]), p(s)), st = sub(p(line[1]), p(s));
        double lsr = len(sr), lst = len(st);
        double c = dot(sr, st) / (lsr * lst);
        double d3 = v.d3_plus ? 1 - c : 1 + c;  // 1 - v^_sr . v^_ts, v_ts = -st
        return (lsr * lst) * (lsr * lst) * (v.lambda + d3);
    }
    // Candidate targets: every neighbour of an interior vertex, the two border neighbours of a
    // border vertex.
    std::vector<uint32_t> candidates(uint32_t s) const {
        std::vector<uint32_t> line = borderNeighbours(s);
        return line.empty() ? neighbours(s) : line;
    }
    // The first collapse among the movable vertices: the cheapest (s, t), ties to the lower ids.
    Collapse first(const std::vector<uint32_t>& movable, const SesimpVariant& v) const {
        std::vector<Collapse> all;
        for (uint32_t s : movable) {
            double k = kappa(s, v) + kappaB(s, v);
            for (uint32_t t : candidates(s)) all.push_back({s, t, k * surviving(s, t, v), 0});
        }
        Collapse best;
        for (const Collapse& c : all)
            if (c.cost < best.cost || (c.cost == best.cost && (c.s < best.s || (c.s == best.s && c.t < best.t)))) best = c;
        best.runner_up = std::numeric_limits<double>::infinity();
        for (const Collapse& c : all)
            if (c != best && c.cost < best.runner_up) best.runner_up = c.cost;
        return best;
    }
    // The input's faces with s moved onto t, in the simplifier's output order (face order, corner
    // order kept, the faces on edge (s, t) gone).
    std::vector<uint32_t> collapsed(uint32_t s, uint32_t t) const {
        std::vector<uint32_t> out;
        for (uint32_t f = 0; f < m_.triangleCount(); ++f) {
            std::array<uint32_t, 3> c = {corner(f, 0), corner(f, 1), corner(f, 2)};
            bool hs = false, ht = false;
            for (uint32_t& x : c) {
                hs |= x == s;
                ht |= x == t;
            }
            if (hs && ht) continue;
            for (uint32_t& x : c)
                if (x == s) x = t;
            out.insert(out.end(), c.begin(), c.end());
        }
        return out;
    }

private:
    static uint64_t key(uint32_t a, uint32_t b) { return a < b ? (uint64_t(a) << 32 | b) : (uint64_t(b) << 32 | a); }
    const TestMesh& m_;
    std::map<uint64_t, std::vector<uint32_t>> edges_;
};

}  // namespace lodtest
