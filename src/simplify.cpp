// SESIMP: greedy half-edge collapse driven by normal field deviation.
//
//   M. Hussain, "Efficient decimation of polygonal models using normal field deviation",
//   Computers & Graphics (see ../shared/paper/sesimp-hussain.txt, sections 3 and 4).
//
// Cost of collapsing vs onto vt (Eq. 6): Cost(vs) = kappa(vs) * C(vs, vt), where
//   C(vs, vt)  = sum over surviving faces f of (|n_c| - n_c . n^_p)         (Eqs. 3-4)
//   kappa(vs)  = sum over interior edges e of FR_vs of w_e 2 A1 A2 (1 - n^1 . n^2)   (Eq. 5)
// with w_e = 2 for the spokes (both faces direct) and 1 for the link edges (one face a flap).
// Border and seam vertices use Eq. (9): (kappa + kappa_b)(C + C_b), Eqs. (7)-(8).
// Vertices, not half-edges, sit in a binary heap of size n with back-links; each keeps its best
// legal target. Beyond the paper, every collapse must keep the mesh valid: vertices are welded by
// position (attribute seams become wedges), and the link condition, duplicate faces, degenerate
// faces and fold-overs are checked before a collapse is accepted. See docs/ARCHITECTURE.md.
#include "gltflod.h"
#include "topology.h"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <cstring>
#include <limits>

namespace gltflod {
namespace {

const float kInf = std::numeric_limits<float>::infinity();

struct Vec3 {
    float x, y, z;
};
inline Vec3 operator-(Vec3 a, Vec3 b) { return {a.x - b.x, a.y - b.y, a.z - b.z}; }
inline Vec3 operator+(Vec3 a, Vec3 b) { return {a.x + b.x, a.y + b.y, a.z + b.z}; }
inline Vec3 operator*(Vec3 a, float s) { return {a.x * s, a.y * s, a.z * s}; }
inline float dot(Vec3 a, Vec3 b) { return a.x * b.x + a.y * b.y + a.z * b.z; }
inline Vec3 cross(Vec3 a, Vec3 b) { return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x}; }
inline float length(Vec3 a) { return std::sqrt(dot(a, a)); }
inline Vec3 normalize(Vec3 a) {
    float l = length(a);
    return l > 0 ? a * (1.0f / l) : a;
}

// Distance from p to triangle (a, b, c): closest point by Voronoi regions (Ericson, RTCD 5.1.5).
float pointTriangleDistance(Vec3 p, Vec3 a, Vec3 b, Vec3 c) {
    Vec3 ab = b - a, ac = c - a, ap = p - a;
    float d1 = dot(ab, ap), d2 = dot(ac, ap);
    if (d1 <= 0 && d2 <= 0) return length(ap);
    Vec3 bp = p - b;
    float d3 = dot(ab, bp), d4 = dot(ac, bp);
    if (d3 >= 0 && d4 <= d3) return length(bp);
    float vc = d1 * d4 - d3 * d2;
    if (vc <= 0 && d1 >= 0 && d3 <= 0) return length(p - (a + ab * (d1 / (d1 - d3))));
    Vec3 cp = p - c;
    float d5 = dot(ab, cp), d6 = dot(ac, cp);
    if (d6 >= 0 && d5 <= d6) return length(cp);
    float vb = d5 * d2 - d1 * d6;
    if (vb <= 0 && d2 >= 0 && d6 <= 0) return length(p - (a + ac * (d2 / (d2 - d6))));
    float va = d3 * d6 - d5 * d4;
    if (va <= 0 && (d4 - d3) >= 0 && (d5 - d6) >= 0)
        return length(p - (b + (c - b) * ((d4 - d3) / ((d4 - d3) + (d5 - d6)))));
    float denom = 1.0f / (va + vb + vc);
    return length(p - (a + ab * (vb * denom) + ac * (vc * denom)));
}

struct FanItem {
    uint32_t a, b;  // the face's other vertices: next and prev
    uint32_t wedge;  // the face's wedge at the fan's centre
    float area;
    Vec3 pa, pb, n;
};

struct Candidate {
    float cost;  // C + C_b, the part that depends on the target
    uint32_t target;
};

class Simplifier {
public:
    Simplifier(const uint32_t* indices, size_t index_count, const float* positions, size_t vertex_count,
               size_t stride, const SimplifyOptions& options, SimplifyStats& stats);
    std::vector<LodLevel> run(const uint32_t* targets, size_t target_count);

private:
    // Inputs.
    const float* positions_;
    size_t stride_;
    size_t vertex_count_;
    SimplifyOptions options_;
    SimplifyStats& stats_;
    float cos_foldover_;

    // Per face (corner = 3 * face + k).
    std::vector<uint32_t> corners_;  // wedge (original vertex id); kNone for dead faces
    std::vector<uint32_t> opp_;      // corner across the edge facing this corner
    std::vector<float> normals_;     // unit normal xyz and area, 4 per face

    // Per vertex (indexed by original id; only welded representatives are used).
    std::vector<uint32_t> remap_;
    std::vector<uint32_t> head_;  // some live corner at the vertex, kNone when it has no face
    std::vector<uint8_t> kind_;
    std::vector<float> cost_;
    std::vector<uint32_t> target_;
    std::vector<uint32_t> heap_;
    std::vector<uint32_t> heap_pos_;
    std::vector<uint32_t> stamp_;
    std::vector<float> error_;  // accumulated distance bound around a surviving vertex
    uint32_t stamp_id_ = 0;
    float max_error_ = 0;
    size_t live_faces_ = 0;

    // Small scratch arrays, reused: never one container per vertex.
    std::vector<uint32_t> fan_, fan_t_, ring_;
    std::vector<Candidate> candidates_;
    std::vector<FanItem> items_;

    Vec3 pos(uint32_t wedge) const {
        Vec3 p;
        memcpy(&p, reinterpret_cast<const char*>(positions_) + size_t(wedge) * stride_, 12);
        return p;
    }
    uint32_t vert(uint32_t c) const { return remap_[corners_[c]]; }
    bool alive(uint32_t face) const { return corners_[face * 3] != kNone; }
    Vec3 normal(uint32_t face) const { return {normals_[face * 4], normals_[face * 4 + 1], normals_[face * 4 + 2]}; }
    float area(uint32_t face) const { return normals_[face * 4 + 3]; }

    void updateNormal(uint32_t face);
    bool gatherFan(uint32_t v, std::vector<uint32_t>& fan) const;
    void classify(const std::vector<uint8_t>& complex, const std::vector<uint32_t>& incident);
    void evaluate(uint32_t v);
    bool topologyAllows(uint32_t t, const std::vector<uint32_t>& fan);
    void collapse(uint32_t s, uint32_t t);
    void snapshot(LodLevel& level) const;

    bool heapLess(uint32_t a, uint32_t b) const {
        return cost_[a] < cost_[b] || (cost_[a] == cost_[b] && a < b);
    }
    void heapSiftUp(uint32_t i);
    void heapSiftDown(uint32_t i);
    void heapUpdate(uint32_t v);
    void heapRemove(uint32_t v);
};

Simplifier::Simplifier(const uint32_t* indices, size_t index_count, const float* positions, size_t vertex_count,
                       size_t stride, const SimplifyOptions& options, SimplifyStats& stats)
    : positions_(positions), stride_(stride), vertex_count_(vertex_count), options_(options), stats_(stats) {
    assert(stride >= 12 && index_count % 3 == 0);
    assert(vertex_count < kNone);
    cos_foldover_ = std::cos(options.foldover_angle_deg * 3.14159265358979f / 180.0f);
    stats_.input_triangles = uint32_t(index_count / 3);

    // Scratch is allocated in this order so the transient tables of welding and corner-table
    // construction never coexist with the heap arrays: peak = max(build, run).
    remap_.resize(vertex_count);
    weldPositions(remap_.data(), positions, vertex_count, stride);
    size_t weld_table = 0;
    {
        size_t size = 1;
        while (size < vertex_count + vertex_count / 4 + 1) size *= 2;
        weld_table = size * sizeof(uint32_t);
    }
    WeldStats weld;
    size_t filter_scratch = 0, opp_scratch = 0;
    size_t face_count = filterTriangles(corners_, indices, index_count, remap_.data(), positions, stride, weld,
                                        &filter_scratch);
    std::vector<uint8_t> complex(vertex_count, 0);
    opp_.resize(corners_.size());
    buildOpposites(opp_.data(), corners_, remap_.data(), vertex_count, complex.data(), weld, &opp_scratch);
    stats_.degenerate_input = weld.degenerate;
    stats_.duplicate_input = weld.duplicate;
    stats_.nonmanifold_edges = weld.nonmanifold_edges;
    size_t build_peak = remap_.size() * 4 + std::max(weld_table, corners_.capacity() * 4 + filter_scratch) +
                        opp_.size() * 4 + complex.size() + opp_scratch;

    normals_.resize(face_count * 4);
    for (uint32_t f = 0; f < face_count; ++f) updateNormal(f);
    live_faces_ = face_count;

    head_.assign(vertex_count, kNone);
    stamp_.assign(vertex_count, 0);  // used as the incidence counter during classification
    for (uint32_t c = 0; c < corners_.size(); ++c) {
        uint32_t v = vert(c);
        if (head_[v] == kNone) head_[v] = c;
        stamp_[v]++;
    }
    kind_.assign(vertex_count, kComplex);
    classify(complex, stamp_);
    std::fill(stamp_.begin(), stamp_.end(), 0);
    complex = std::vector<uint8_t>();

    cost_.assign(vertex_count, kInf);
    target_.assign(vertex_count, kNone);
    heap_pos_.assign(vertex_count, kNone);
    error_.assign(vertex_count, 0.0f);
    heap_.reserve(vertex_count);
    heap_.clear();

    size_t run_bytes = remap_.size() * 4 + corners_.capacity() * 4 + opp_.size() * 4 + normals_.size() * 4 +
                       head_.size() * 4 + kind_.size() + cost_.size() * 4 + target_.size() * 4 +
                       heap_.capacity() * 4 + heap_pos_.size() * 4 + stamp_.size() * 4 + error_.size() * 4;
    stats_.working_bytes = std::max(build_peak, run_bytes);
}

void Simplifier::updateNormal(uint32_t f) {
    Vec3 p0 = pos(corners_[f * 3]), p1 = pos(corners_[f * 3 + 1]), p2 = pos(corners_[f * 3 + 2]);
    Vec3 n = cross(p1 - p0, p2 - p0);
    float len = length(n);
    Vec3 u = len > 0 ? n * (1.0f / len) : Vec3{0, 0, 0};
    float* out = &normals_[f * 4];
    out[0] = u.x;
    out[1] = u.y;
    out[2] = u.z;
    out[3] = 0.5f * len;
}

// Collects the corners around v in fan order. For an open fan, fan[0]'s edge (v, next) and the
// last corner's edge (prev, v) are the two border edges. Returns true for a closed fan.
bool Simplifier::gatherFan(uint32_t v, std::vector<uint32_t>& fan) const {
    fan.clear();
    uint32_t start = head_[v];
    if (start == kNone) return false;
    // Walk forward across (prev, v); a closed fan ends back at the start after one turn.
    uint32_t c = start;
    for (size_t guard = 0; guard < corners_.size(); ++guard) {
        fan.push_back(c);
        uint32_t o = opp_[nxt(c)];
        if (o == kNone) break;
        c = nxt(o);
        if (c == start) return true;
    }
    // Open fan: collect the faces behind the start too, then put them first.
    size_t forward = fan.size();
    c = start;
    for (size_t guard = 0; guard < corners_.size(); ++guard) {
        uint32_t o = opp_[prv(c)];
        if (o == kNone) break;
        c = prv(o);
        fan.push_back(c);
    }
    std::reverse(fan.begin() + forward, fan.end());
    std::rotate(fan.begin(), fan.begin() + forward, fan.end());
    return false;
}

void Simplifier::classify(const std::vector<uint8_t>& complex, const std::vector<uint32_t>& incident) {
    uint32_t locked = 0;
    for (uint32_t v = 0; v < vertex_count_; ++v) {
        if (remap_[v] != v || head_[v] == kNone) continue;
        if (complex[v]) {
            kind_[v] = kComplex;
            locked++;
            continue;
        }
        bool closed = gatherFan(v, fan_);
        if (fan_.size() != incident[v]) {  // several fans meet here: a bowtie vertex
            kind_[v] = kComplex;
            locked++;
            continue;
        }
        uint32_t seams = 0;
        for (uint32_t c : fan_) {
            uint32_t o = opp_[prv(c)];  // across edge (v, next)
            if (o != kNone && (corners_[c] != corners_[prv(o)] || corners_[nxt(c)] != corners_[nxt(o)])) seams++;
        }
        uint8_t k;
        if (seams == 0)
            k = closed ? kManifold : (options_.lock_border ? kLocked : kBorder);
        else
            k = (closed && seams == 2) ? kSeam : kLocked;
        kind_[v] = k;
    }
    if (options_.vertex_lock)
        for (uint32_t v = 0; v < vertex_count_; ++v)
            if (options_.vertex_lock[v] && kind_[remap_[v]] != kComplex) kind_[remap_[v]] = kLocked;
    for (uint32_t v = 0; v < vertex_count_; ++v)
        if (remap_[v] == v && head_[v] != kNone && kind_[v] == kLocked) locked++;
    stats_.locked_vertices = locked;
}

// Link condition, duplicate faces and the wedge map of collapsing s onto t.
bool Simplifier::topologyAllows(uint32_t t, const std::vector<uint32_t>& fan) {
    if (kind_[t] == kComplex) return false;
    stamp_id_ += 2;
    uint32_t mark = stamp_id_, counted = stamp_id_ + 1;
    uint32_t removed = 0;
    uint32_t map_from[2] = {kNone, kNone}, map_to[2] = {kNone, kNone};
    for (uint32_t c : fan) {
        uint32_t a = vert(nxt(c)), b = vert(prv(c));
        stamp_[a] = mark;
        stamp_[b] = mark;
        if (a == t || b == t) {
            uint32_t ct = a == t ? nxt(c) : prv(c);
            if (removed == 2) return false;
            map_from[removed] = corners_[c];
            map_to[removed] = corners_[ct];
            removed++;
        }
    }
    // The wedge map must be a function and injective, or a seam would open or merge.
    if (removed == 2 && (map_from[0] == map_from[1]) != (map_to[0] == map_to[1])) return false;
    for (uint32_t c : fan) {
        uint32_t w = corners_[c];
        if (w != map_from[0] && w != map_from[1]) return false;
    }
    // Common neighbours of s and t must be exactly the far vertices of the removed faces.
    gatherFan(t, fan_t_);
    uint32_t common = 0;
    for (uint32_t c : fan_t_) {
        uint32_t a = vert(nxt(c)), b = vert(prv(c));
        if (stamp_[a] == mark) stamp_[a] = counted, common++;
        if (stamp_[b] == mark) stamp_[b] = counted, common++;
    }
    if (common != removed) return false;
    // A surviving face whose two other vertices are both common would duplicate a face of t.
    for (uint32_t c : fan) {
        uint32_t a = vert(nxt(c)), b = vert(prv(c));
        if (a == t || b == t) continue;
        if (stamp_[a] == counted && stamp_[b] == counted) return false;
    }
    return true;
}

void Simplifier::evaluate(uint32_t s) {
    cost_[s] = kInf;
    target_[s] = kNone;
    if (kind_[s] >= kLocked || head_[s] == kNone) return heapRemove(s);
    gatherFan(s, fan_);

    // Cache the fan's vertices, positions and normals once: every candidate reads them.
    items_.resize(fan_.size());
    float kappa = 0;
    for (size_t i = 0; i < fan_.size(); ++i) {
        uint32_t c = fan_[i], f = c / 3;
        FanItem& it = items_[i];
        it.a = vert(nxt(c));
        it.b = vert(prv(c));
        it.pa = pos(it.a);
        it.pb = pos(it.b);
        it.n = normal(f);
        it.area = area(f);
        it.wedge = corners_[c];
        // kappa(s), Eq. (5): spokes weigh 2, link edges (face to flap) weigh 1.
        uint32_t spoke = opp_[nxt(c)], flap = opp_[c];
        if (spoke != kNone) kappa += 2.0f * 2.0f * it.area * area(spoke / 3) * (1.0f - dot(it.n, normal(spoke / 3)));
        if (flap != kNone) kappa += 2.0f * it.area * area(flap / 3) * (1.0f - dot(it.n, normal(flap / 3)));
    }

    // Candidate targets: any neighbour for interior vertices; the two border or seam neighbours
    // otherwise, since collapsing across a border or seam would distort or tear it.
    candidates_.clear();
    uint32_t line[2] = {kNone, kNone};  // border or seam neighbours
    if (kind_[s] == kManifold) {
        for (const FanItem& it : items_) candidates_.push_back({0, it.a});
    } else if (kind_[s] == kBorder) {
        line[0] = items_.front().a;
        line[1] = items_.back().b;
    } else {
        uint32_t n = 0;
        for (uint32_t c : fan_) {
            uint32_t o = opp_[prv(c)];
            if (corners_[c] != corners_[prv(o)] || corners_[nxt(c)] != corners_[nxt(o)]) {
                if (n < 2) line[n] = vert(nxt(c));
                n++;
            }
        }
        if (n != 2) return heapRemove(s);
    }
    float kappa_b = 0;
    Vec3 ps = pos(s);
    if (kind_[s] != kManifold) {
        if (line[0] == line[1]) return heapRemove(s);
        // Eq. (8): kappa_b = (L_sr L_st)^2 (lambda + D3), D3 = 1 - v^_sr . v^_ts; symmetric in r, t.
        Vec3 sr = pos(line[0]) - ps, st = pos(line[1]) - ps;
        float lsr = length(sr), lst = length(st);
        float d3 = 1.0f + dot(sr, st) / (lsr * lst);
        kappa_b = (lsr * lst) * (lsr * lst) * (options_.lambda + d3);
        candidates_.push_back({0, line[0]});
        candidates_.push_back({0, line[1]});
    }

    // C(s, t) over the surviving faces, Eqs. (3)-(4), with the hard degenerate and fold-over tests.
    for (Candidate& cand : candidates_) {
        uint32_t t = cand.target;
        Vec3 pt = pos(t);
        float cost = 0;
        for (const FanItem& it : items_) {
            if (it.a == t || it.b == t) continue;
            Vec3 ea = it.pa - pt, eb = it.pb - pt;
            Vec3 nc = cross(ea, eb);
            float len2 = dot(nc, nc);
            if (!(len2 > 1e-12f * dot(ea, ea) * dot(eb, eb))) {
                cost = kInf;
                break;
            }
            float len = std::sqrt(len2);
            float d = dot(nc, it.n);
            if (d < cos_foldover_ * len) {
                stats_.foldover_rejections++;
                cost = kInf;
                break;
            }
            cost += len - d;
        }
        if (cost != kInf && kind_[s] != kManifold) {
            // Eq. (7): C_b = A_fr (D1 + D2), per side of a seam. f_b is the face on (s, t) that
            // dies, f_r the face on (s, r) on the same side (same wedge of s).
            uint32_t r = t == line[0] ? line[1] : line[0];
            Vec3 pr = pos(r);
            float d2 = 1.0f - dot(normalize(ps - pr), normalize(pt - pr));
            for (const FanItem& fb : items_) {
                if (fb.a != t && fb.b != t) continue;
                for (const FanItem& fr : items_) {
                    if (fr.wedge != fb.wedge || (fr.a != r && fr.b != r)) continue;
                    cost += fr.area * ((1.0f - dot(fr.n, fb.n)) + d2);
                }
            }
        }
        cand.cost = cost;
    }
    // Best legal target: the cheapest candidate that the topology allows, ties by vertex id.
    for (;;) {
        Candidate* best = nullptr;
        for (Candidate& cand : candidates_)
            if (cand.cost != kInf &&
                (!best || cand.cost < best->cost || (cand.cost == best->cost && cand.target < best->target)))
                best = &cand;
        if (!best) return heapRemove(s);
        if (topologyAllows(best->target, fan_)) {
            cost_[s] = (kappa + kappa_b) * best->cost;
            target_[s] = best->target;
            return heapUpdate(s);
        }
        best->cost = kInf;
    }
}

void Simplifier::collapse(uint32_t s, uint32_t t) {
    gatherFan(s, fan_);
    ring_.clear();
    uint32_t map_from[2] = {kNone, kNone}, map_to[2] = {kNone, kNone};
    uint32_t removed_faces[2], removed = 0;
    uint32_t glue[4] = {kNone, kNone, kNone, kNone};  // faces next to the dead ones, to repair heads
    Vec3 ps = pos(s);
    for (uint32_t c : fan_) {
        uint32_t a = vert(nxt(c)), b = vert(prv(c));
        ring_.push_back(a);
        if (a != t && b != t) continue;
        uint32_t ct = a == t ? nxt(c) : prv(c);
        map_from[removed] = corners_[c];
        map_to[removed] = corners_[ct];
        removed_faces[removed] = c / 3;
        // The dead face's outer edges (t, x) and (x, s) fold onto each other: glue their faces.
        uint32_t o_tx = opp_[c], o_xs = opp_[ct];
        if (o_tx != kNone) opp_[o_tx] = o_xs;
        if (o_xs != kNone) opp_[o_xs] = o_tx;
        glue[removed * 2] = o_tx;
        glue[removed * 2 + 1] = o_xs;
        removed++;
    }
    if (kind_[s] == kBorder) ring_.push_back(vert(prv(fan_.back())));
    for (uint32_t i = 0; i < removed; ++i) {
        uint32_t f = removed_faces[i];
        corners_[f * 3] = corners_[f * 3 + 1] = corners_[f * 3 + 2] = kNone;
        opp_[f * 3] = opp_[f * 3 + 1] = opp_[f * 3 + 2] = kNone;
    }
    live_faces_ -= removed;

    // Surviving faces take t's wedge on their side, and the distance from s to them feeds the
    // error bound.
    float dist = kInf;
    uint32_t any = kNone;
    for (uint32_t c : fan_) {
        uint32_t f = c / 3;
        if (!alive(f)) continue;
        corners_[c] = corners_[c] == map_from[0] ? map_to[0] : map_to[1];
        updateNormal(f);
        dist = std::min(dist, pointTriangleDistance(ps, pos(corners_[f * 3]), pos(corners_[f * 3 + 1]),
                                                    pos(corners_[f * 3 + 2])));
        any = c;
    }
    if (any == kNone) dist = 0;
    float e = std::max(error_[t], error_[s] + dist);
    error_[t] = e;
    max_error_ = std::max(max_error_, e);

    // Heads that pointed into dead faces move to a live corner of the same vertex.
    head_[s] = kNone;
    auto repair = [&](uint32_t v) {
        if (head_[v] != kNone && alive(head_[v] / 3)) return;
        head_[v] = kNone;
        if (v == t && any != kNone) {
            head_[v] = any;
            return;
        }
        for (uint32_t g : glue) {
            if (g == kNone) continue;
            uint32_t base = g - g % 3;
            for (uint32_t k = 0; k < 3; ++k)
                if (vert(base + k) == v) {
                    head_[v] = base + k;
                    return;
                }
        }
    };
    repair(t);
    for (uint32_t v : ring_) repair(v);
    stats_.collapses++;
}

void Simplifier::snapshot(LodLevel& level) const {
    level.indices.clear();
    level.indices.reserve(live_faces_ * 3);
    for (size_t f = 0; f < corners_.size() / 3; ++f)
        if (alive(uint32_t(f))) level.indices.insert(level.indices.end(), &corners_[f * 3], &corners_[f * 3] + 3);
    level.triangle_count = uint32_t(level.indices.size() / 3);
    level.error = max_error_;
}

std::vector<LodLevel> Simplifier::run(const uint32_t* targets, size_t target_count) {
    std::vector<LodLevel> levels(target_count);
    size_t next = 0;
    auto takeSnapshots = [&] {
        while (next < target_count && live_faces_ <= targets[next]) snapshot(levels[next++]);
    };
    takeSnapshots();
    if (next == target_count) return levels;

    // Initial costs; each evaluation inserts its vertex into the heap.
    for (uint32_t v = 0; v < vertex_count_; ++v) {
        if (remap_[v] != v || kind_[v] >= kLocked || head_[v] == kNone) continue;
        evaluate(v);
    }

    std::vector<uint32_t>& ring = ring_;
    std::vector<uint32_t> refresh;
    while (next < target_count && !heap_.empty()) {
        uint32_t s = heap_[0];
        // Lazily re-check the top: its flaps or its targets' links may have changed since it was
        // costed. Only a vertex that is still on top with a fresh cost collapses.
        evaluate(s);
        if (target_[s] == kNone || heap_[0] != s) {
            stats_.stale_pops++;
            continue;
        }
        uint32_t t = target_[s];
        heapRemove(s);
        collapse(s, t);
        cost_[s] = kInf;
        target_[s] = kNone;

        // Re-cost every vertex whose 1-ring changed: t and the old neighbours of s.
        refresh.assign(ring.begin(), ring.end());
        refresh.push_back(t);
        if (options_.refresh_flaps) {
            stamp_id_ += 2;
            for (uint32_t v : refresh) stamp_[v] = stamp_id_;
            size_t n = refresh.size();
            for (size_t i = 0; i < n; ++i) {
                gatherFan(refresh[i], fan_t_);
                for (uint32_t c : fan_t_) {
                    uint32_t a = vert(nxt(c));
                    if (stamp_[a] != stamp_id_) stamp_[a] = stamp_id_, refresh.push_back(a);
                }
            }
        }
        std::sort(refresh.begin(), refresh.end());
        refresh.erase(std::unique(refresh.begin(), refresh.end()), refresh.end());
        for (uint32_t v : refresh) evaluate(v);
        takeSnapshots();
    }
    // No legal collapse is left: the remaining levels get the mesh as reached.
    while (next < target_count) snapshot(levels[next++]);
    return levels;
}

void Simplifier::heapSiftUp(uint32_t i) {
    uint32_t v = heap_[i];
    while (i > 0) {
        uint32_t parent = (i - 1) / 2;
        if (!heapLess(v, heap_[parent])) break;
        heap_[i] = heap_[parent];
        heap_pos_[heap_[i]] = i;
        i = parent;
    }
    heap_[i] = v;
    heap_pos_[v] = i;
}

void Simplifier::heapSiftDown(uint32_t i) {
    uint32_t v = heap_[i];
    uint32_t n = uint32_t(heap_.size());
    for (;;) {
        uint32_t child = 2 * i + 1;
        if (child >= n) break;
        if (child + 1 < n && heapLess(heap_[child + 1], heap_[child])) child++;
        if (!heapLess(heap_[child], v)) break;
        heap_[i] = heap_[child];
        heap_pos_[heap_[i]] = i;
        i = child;
    }
    heap_[i] = v;
    heap_pos_[v] = i;
}

void Simplifier::heapUpdate(uint32_t v) {
    if (heap_pos_[v] == kNone) {
        heap_pos_[v] = uint32_t(heap_.size());
        heap_.push_back(v);
        heapSiftUp(heap_pos_[v]);
    } else {
        uint32_t i = heap_pos_[v];
        heapSiftUp(i);
        heapSiftDown(heap_pos_[v]);
    }
}

void Simplifier::heapRemove(uint32_t v) {
    uint32_t i = heap_pos_[v];
    if (i == kNone) return;
    heap_pos_[v] = kNone;
    uint32_t last = heap_.back();
    heap_.pop_back();
    if (last == v) return;
    heap_[i] = last;
    heap_pos_[last] = i;
    heapSiftUp(i);
    heapSiftDown(heap_pos_[last]);
}

}  // namespace

std::vector<LodLevel> simplifyChain(const uint32_t* indices, size_t index_count, const float* positions,
                                    size_t vertex_count, size_t positions_stride, const uint32_t* target_triangles,
                                    size_t target_count, const SimplifyOptions& options, SimplifyStats* stats) {
    SimplifyStats local;
    SimplifyStats& st = stats ? *stats : local;
    st = SimplifyStats{};
    Simplifier simplifier(indices, index_count, positions, vertex_count, positions_stride, options, st);
    return simplifier.run(target_triangles, target_count);
}

LodLevel simplify(const uint32_t* indices, size_t index_count, const float* positions, size_t vertex_count,
                  size_t positions_stride, uint32_t target_triangles, const SimplifyOptions& options,
                  SimplifyStats* stats) {
    return simplifyChain(indices, index_count, positions, vertex_count, positions_stride, &target_triangles, 1,
                         options, stats)[0];
}

}  // namespace gltflod
