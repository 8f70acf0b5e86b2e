// One test per rule of the simplifier (issue 23, point 1): each on a tiny hand-built mesh with an
// exact expectation, derived from the geometry (the SESIMP terms through the independent
// re-statement in sesimp_reference.h), and each checked to fail when its rule is broken
// (scripts/mutants.txt names the mutant every case kills).
#include "gltf_oracle.h"  // e2e: the end-to-end case of the level errors
#include "meshes.h"
#include "sesimp_reference.h"

#include <gltflod.h>

#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <set>
#include <vector>

using namespace lodtest;
using gltflod::LodLevel;
using gltflod::SimplifyOptions;
using gltflod::SimplifyStats;

namespace {

// quadGrid(n, n) with every z drawn from [-h, h] and x, y moved by up to +-jitter (seeded).
TestMesh randomGrid(uint32_t n, uint64_t seed, double h, double jitter) {
    TestMesh g = quadGrid(n, n);
    Rng rng(seed);
    for (size_t v = 0; v < g.vertexCount(); ++v) {
        g.positions[3 * v] += float(rng.range(-jitter, jitter));
        g.positions[3 * v + 1] += float(rng.range(-jitter, jitter));
        g.positions[3 * v + 2] = float(rng.range(-h, h));
    }
    return g;
}

enum class Movable { Interior, Border, Centre };

std::vector<uint32_t> movableIds(uint32_t n, Movable which) {
    std::vector<uint32_t> out;
    for (uint32_t j = 0; j <= n; ++j)
        for (uint32_t i = 0; i <= n; ++i) {
            bool border = i == 0 || j == 0 || i == n || j == n;
            bool corner = (i == 0 || i == n) && (j == 0 || j == n);
            bool take = which == Movable::Interior ? !border
                        : which == Movable::Border ? border && !corner
                                                   : (i == n / 2 && j == n / 2);
            if (take) out.push_back(gridId(n, i, j));
        }
    return out;
}

std::vector<uint8_t> lockAllBut(size_t vertex_count, const std::vector<uint32_t>& movable) {
    std::vector<uint8_t> lock(vertex_count, 1);
    for (uint32_t v : movable) lock[v] = 0;
    return lock;
}

// One collapse (target: one face fewer) with the guard off: SESIMP's ranking alone.
LodLevel firstCollapse(const TestMesh& m, const std::vector<uint8_t>& lock, SimplifyOptions o = {},
                       SimplifyStats* stats = nullptr) {
    o.guard_slack = 0;
    o.vertex_lock = lock.data();
    return gltflod::simplify(m.indices.data(), m.indices.size(), m.positions.data(), m.vertexCount(), 12,
                             m.triangleCount() - 1, o, stats);
}

// The mesh of a SESIMP-term case tells the full ranking from the one without (or with a wrong)
// term: the reference predicts different first collapses, each with a 3 % margin over the next
// best, and the simplifier must take the full ranking's.
void checkTerm(const char* what, uint64_t seed, double jitter, Movable which, const SesimpVariant& broken) {
    CAPTURE(what);
    const uint32_t n = 4;
    TestMesh g = randomGrid(n, seed, 0.3, jitter);
    std::vector<uint32_t> movable = movableIds(n, which);
    SesimpReference ref(g);
    Collapse full = ref.first(movable, SesimpVariant{});
    Collapse wrong = ref.first(movable, broken);
    CAPTURE(full.s);
    CAPTURE(full.t);
    CAPTURE(wrong.s);
    CAPTURE(wrong.t);
    REQUIRE(full != wrong);  // the mesh tells the two rankings apart ...
    REQUIRE(full.runner_up > 1.03 * full.cost);  // ... by more than float rounding
    REQUIRE(wrong.runner_up > 1.03 * wrong.cost);
    LodLevel l = firstCollapse(g, lockAllBut(g.vertexCount(), movable));
    CHECK(l.indices == ref.collapsed(full.s, full.t));
}

std::array<double, 3> faceNormal(const TestMesh& m, const uint32_t* f) {
    auto a = m.position(f[0]), b = m.position(f[1]), c = m.position(f[2]);
    std::array<double, 3> u = {double(b[0]) - a[0], double(b[1]) - a[1], double(b[2]) - a[2]};
    std::array<double, 3> v = {double(c[0]) - a[0], double(c[1]) - a[1], double(c[2]) - a[2]};
    return {u[1] * v[2] - u[2] * v[1], u[2] * v[0] - u[0] * v[2], u[0] * v[1] - u[1] * v[0]};
}

double angleDeg(std::array<double, 3> a, std::array<double, 3> b) {
    double d = a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
    double la = std::sqrt(a[0] * a[0] + a[1] * a[1] + a[2] * a[2]), lb = std::sqrt(b[0] * b[0] + b[1] * b[1] + b[2] * b[2]);
    return std::acos(std::max(-1.0, std::min(1.0, d / (la * lb)))) * 180.0 / 3.14159265358979;
}

std::set<uint32_t> usedIds(const std::vector<uint32_t>& indices) { return {indices.begin(), indices.end()}; }

}  // namespace

// ---- SESIMP's terms (Eqs. 3-9) ----------------------------------------------------------------

TEST_CASE("rules: the surviving-face deviation C(s, t) counts |n_c| - n_c . n^_p, not +") {
    // Only the centre vertex may move, so the target alone decides: kappa(s) is common to all.
    SesimpVariant v;
    v.flipped_sign = true;
    checkTerm("flipped sign", 53, 0.0, Movable::Centre, v);
}

TEST_CASE("rules: kappa(s) has the link-edge (flap) term of Eq. 5") {
    SesimpVariant v;
    v.no_flap = true;
    checkTerm("no flap term", 2, 0.0, Movable::Interior, v);
}

TEST_CASE("rules: kappa(s) has the spoke term of Eq. 5") {
    SesimpVariant v;
    v.no_spoke = true;
    checkTerm("no spoke term", 7, 0.0, Movable::Interior, v);
}

TEST_CASE("rules: a border vertex's cost has C_b (Eq. 7)") {
    SesimpVariant v;
    v.no_cb = true;
    checkTerm("no C_b", 4, 0.2, Movable::Border, v);
}

TEST_CASE("rules: C_b has D2, the turn of the border at r (Eq. 7)") {
    SesimpVariant v;
    v.no_d2 = true;
    checkTerm("C_b without D2", 38, 0.2, Movable::Border, v);
}

TEST_CASE("rules: a border vertex's cost has kappa_b (Eq. 8)") {
    SesimpVariant v;
    v.no_kappa_b = true;
    checkTerm("no kappa_b", 7, 0.2, Movable::Border, v);
}

TEST_CASE("rules: kappa_b's D3 is 1 - v^_sr . v^_ts (a straight border costs lambda, a folded one more)") {
    SesimpVariant v;
    v.d3_plus = true;
    checkTerm("D3 of the wrong angle", 487, 0.3, Movable::Border, v);
}

// ---- Legality -----------------------------------------------------------------------------------

TEST_CASE("rules: the link condition refuses a collapse across a triangular hole") {
    // quadGrid(4, 4) without face (7, 13, 12): the centre 12 is on the hole's border, and both its
    // border neighbours 7 and 13 are also neighbours of each other (the hole's third side). Either
    // collapse would close the hole onto a doubled edge: s and t have two common neighbours
    // (the hole's corner and the far vertex of the dying face) where one face dies.
    TestMesh g = quadGrid(4, 4);
    std::vector<uint32_t> idx;
    for (size_t f = 0; f < g.indices.size(); f += 3)
        if (!(g.indices[f] == 7 && g.indices[f + 1] == 13 && g.indices[f + 2] == 12))
            idx.insert(idx.end(), g.indices.begin() + long(f), g.indices.begin() + long(f) + 3);
    REQUIRE(idx.size() + 3 == g.indices.size());
    g.indices = idx;
    SimplifyStats st;
    LodLevel l = firstCollapse(g, lockAllBut(g.vertexCount(), {12}), {}, &st);
    CHECK(l.indices == g.indices);  // nothing legal: the mesh as it was
    CHECK(st.collapses == 0);
}

TEST_CASE("rules: the wedge map must be injective: a slit's two wedges never merge into one") {
    // quadGrid(4, 4) with a slit along 7 - 12 - 17 (x = 2, y = 1..3): the faces of 12 right of
    // it use a second id at 12's position (another wedge), while 7 and 17 keep one wedge. 12 is a
    // seam vertex whose only targets are 7 and 17; collapsing onto either maps both of 12's
    // wedges onto the one wedge of the target: two texture charts would merge. So 12 stays.
    TestMesh g = quadGrid(4, 4);
    uint32_t right = g.duplicateVertex(12);
    for (size_t f = 0; f < g.indices.size(); f += 3) {
        bool has = false, rightside = true;
        for (int k = 0; k < 3; ++k) {
            uint32_t v = g.indices[f + k];
            has |= v == 12;
            if (v != 12 && g.positions[3 * v] < 2.0f) rightside = false;
        }
        if (has && rightside)
            for (int k = 0; k < 3; ++k)
                if (g.indices[f + k] == 12) g.indices[f + k] = right;
    }
    std::vector<uint8_t> lock(g.vertexCount(), 1);
    lock[12] = lock[right] = 0;
    SimplifyStats st;
    LodLevel l = firstCollapse(g, lock, {}, &st);
    CHECK(l.indices == g.indices);
    CHECK(st.collapses == 0);
    // The same slit reaching the border at 2 (x = 2, y = 0..3, the wedges of 7 split too) is an
    // ordinary seam: 12 may slide along it onto 17 (both wedges map onto 17's two).
}

namespace {

// quadGrid(4, 4) cut along the row y = 2 into two texture charts: Q, the faces below the row, keep
// the ids 10..14 on it, and R, the faces above, use copies of them. Face (6, 12, 11), the upper
// half of quad (1, 1), gets a copy of 6 (*s_second, 6's other wedge) and, when own_chart, copies
// of 11 and 12 too (a chart of its own, P), else R's ids on the row (it belongs to R). *r11:
// R's id of 11.
TestMesh seamCornerGrid(bool own_chart, uint32_t* s_second, uint32_t* r11) {
    TestMesh g = quadGrid(4, 4);
    uint32_t up[5];
    for (uint32_t i = 0; i < 5; ++i) up[i] = g.duplicateVertex(10 + i);
    for (size_t f = 0; f < g.indices.size(); f += 3) {
        bool above = true;
        for (int k = 0; k < 3; ++k) above &= g.positions[3 * g.indices[f + k] + 1] >= 2.0f;
        if (above)
            for (int k = 0; k < 3; ++k)
                if (g.indices[f + k] >= 10 && g.indices[f + k] <= 14) g.indices[f + k] = up[g.indices[f + k] - 10];
    }
    *r11 = up[1];
    *s_second = g.duplicateVertex(6);
    uint32_t p11 = own_chart ? g.duplicateVertex(11) : up[1], p12 = own_chart ? g.duplicateVertex(12) : up[2];
    size_t found = 0;
    for (size_t f = 0; f < g.indices.size(); f += 3)
        if (g.indices[f] == 6 && g.indices[f + 1] == 12 && g.indices[f + 2] == 11) {
            g.indices[f] = *s_second, g.indices[f + 1] = p12, g.indices[f + 2] = p11;
            found++;
        }
    REQUIRE(found == 1);
    return g;
}

// The faces of seamCornerGrid after s = 6 (wedges 6 and s2) slides onto t = 11: the faces with a
// wedge of s and one of t die, every other wedge of s goes to t's on its side (6 onto 11, s2 onto
// r11, when some face of s2 survives).
std::vector<uint32_t> slidOnto11(const TestMesh& g, uint32_t s2, uint32_t r11) {
    std::vector<uint32_t> out;
    for (size_t f = 0; f < g.indices.size(); f += 3) {
        uint32_t c[3] = {g.indices[f], g.indices[f + 1], g.indices[f + 2]};
        bool hs = false, ht = false;
        for (uint32_t v : c) {
            hs |= v == 6 || v == s2;
            ht |= g.positions[3 * v] == 1.0f && g.positions[3 * v + 1] == 2.0f;  // a wedge of 11
        }
        if (hs && ht) continue;
        for (uint32_t& v : c) v = v == 6 ? 11 : v == s2 ? r11 : v;
        out.insert(out.end(), c, c + 3);
    }
    return out;
}

// Texture coordinates equal to x and y for every wedge: each chart maps the plane as the others
// do, so a chart's faces that stretch show their texture where it was (no deviation), and only a
// chart that vanishes moves texture.
std::vector<float> planarUvs(const TestMesh& g) {
    std::vector<float> uv(2 * g.vertexCount());
    for (size_t v = 0; v < g.vertexCount(); ++v) uv[2 * v] = g.positions[3 * v], uv[2 * v + 1] = g.positions[3 * v + 1];
    return uv;
}

}  // namespace

TEST_CASE("rules: a seam vertex may delete the one-triangle chart between its seam edges") {
    // seamCornerGrid: Q below the row y = 2, R above it, and the one-triangle chart P = (6, 12, 11)
    // between them (its own id at each corner):
    //
    //   y=2  10----11====12----13----14     row y = 2: the seam between Q (below) and R (above)
    //         |   / |P  //|   / |   / |     P's edges are seams all round: 11-12 (P | R),
    //         |  /  |  // |  /  |  /  |     6-12 and 6-11 (P | Q)
    //         | /   | // Q| /   | /   |
    //   y=1   5-----6-----7-----8-----9
    //
    // Only the centre s = 6 may move; it is a seam vertex (wedges P and Q, seam edges 6-11 and
    // 6-12), so its targets are its seam neighbours 11 and 12. Onto t = 11 (the cheaper one; 12
    // likewise) P dies with Q's face (5, 6, 11) on (s, t): s's two wedges go to t's P and Q wedges
    // (injective); s and t have exactly the far vertices of the dying faces, 12 and 5, in common
    // (the link condition holds); the two faces glued together across P, R's above it and Q's
    // (6, 7, 12), meet on the edge 11-12, a seam at both its ends as it was (gluesConsistently);
    // the grid is flat (nothing folds). P's texture is then shown nowhere: a scan's atlas has
    // thousands of such sliver charts, and refusing every one held DragonCaustics at 25,596
    // triangles where gltfpack 1.3 -sp reaches 22,804 (meshoptimizer has no such rule). So the
    // collapse is legal, and the guard prices P's texture (the case below).
    uint32_t s2, r11;
    TestMesh chart = seamCornerGrid(true, &s2, &r11);
    SimplifyStats st;
    LodLevel l = firstCollapse(chart, lockAllBut(chart.vertexCount(), {6, s2}), {}, &st);
    CHECK(st.collapses == 1);
    CHECK(l.indices == slidOnto11(chart, s2, r11));
    // The same triangle as part of R (its corners at 11 and 12 R's ids): the Q | R seam dips
    // down round it, 11 - 6 - 12, and the face is an ear of the seam (11-12 is no seam): R goes
    // on across 11-12, so no chart vanishes. s slides along the seam onto 11: on the flat grid
    // only C_b tells its two targets apart (A_fr = 1/2 per side, D1 = 0), and D2, the turn at r,
    // is 1 - cos 45 degrees onto 11 against 1 onto 12. The seam becomes the chord 11-12 and each
    // of s's wedges goes to 11's on its side: 6 (Q) onto 11, s2 (R) onto R's 11.
    uint32_t es2, er11;
    TestMesh ear = seamCornerGrid(false, &es2, &er11);
    SimplifyStats est;
    LodLevel e = firstCollapse(ear, lockAllBut(ear.vertexCount(), {6, es2}), {}, &est);
    CHECK(est.collapses == 1);
    CHECK(e.indices == slidOnto11(ear, es2, er11));
}

namespace {

// A fan round s = (0, 0) in z = 0: P = (s, r, t) with r = (1, 1), t = (0, 1), and Q, nine big
// faces from t round to r through eight points at radius 100, from 110 to 360 degrees (so that
// the quadric's face planes, weighted by sqrt(2 x area), dilute its seam planes). Above P, across
// t-r, R = (t, r, w) with w = (0.5, 3). Each chart has its own ids, P's corners at t and r R's ids
// when !lone (P is then an ear of R, the seam Q | R dipping down round it). *movable: s's two ids.
TestMesh seamFan(bool lone, std::vector<uint32_t>* movable) {
    TestMesh g;
    uint32_t sq = g.addVertex(0, 0, 0), sp = g.addVertex(0, 0, 0);
    uint32_t tq = g.addVertex(0, 1, 0), rq = g.addVertex(1, 1, 0);
    uint32_t tr = g.addVertex(0, 1, 0), rr = g.addVertex(1, 1, 0), w = g.addVertex(0.5f, 3, 0);
    uint32_t tp = lone ? g.addVertex(0, 1, 0) : tr, rp = lone ? g.addVertex(1, 1, 0) : rr;
    g.addTriangle(sp, rp, tp);
    g.addTriangle(tr, rr, w);
    uint32_t prev = tq;
    for (int i = 0; i < 8; ++i) {
        float a = (110.0f + 250.0f * float(i) / 7.0f) * 3.14159265f / 180.0f;
        uint32_t v = g.addVertex(100.0f * std::cos(a), 100.0f * std::sin(a), 0);
        g.addTriangle(sq, prev, v);
        prev = v;
    }
    g.addTriangle(sq, prev, rq);
    *movable = {sq, sp};
    return g;
}

}  // namespace

TEST_CASE("rules: the guard counts a vanishing one-triangle chart as moved by its inradius, textured or not") {
    // seamFan, with the guard and planar texture coordinates (each chart maps the plane as the
    // others do, so stretched faces show their texture where it was: no deviation). s slides
    // onto t (onto r a face of Q would fold); the quadric error is between 0.05 and 0.1. As an
    // ear, P goes on as part of R and nothing else counts; as a chart of its own, P vanishes and
    // its texture counts as moved by its inradius, 2 x area / perimeter = 1 / (2 + sqrt 2) =
    // 0.293. Under a cap of 0.2 the ear slides and the lone chart stays; under 0.4 both go.
    auto collapses = [](bool lone, float cap, bool textured = true) {
        std::vector<uint32_t> movable;
        TestMesh g = seamFan(lone, &movable);
        std::vector<float> uv = planarUvs(g);
        std::vector<uint8_t> lock = lockAllBut(g.vertexCount(), movable);
        SimplifyOptions o;
        o.vertex_lock = lock.data();
        o.vertex_uvs = textured ? uv.data() : nullptr;
        o.max_error = float(cap / bboxDiagonal(g));
        SimplifyStats st;
        gltflod::simplify(g.indices.data(), g.indices.size(), g.positions.data(), g.vertexCount(), 12, g.triangleCount() - 1, o,
                          &st);
        return st.collapses;
    };
    CHECK(collapses(false, 0.2f) == 1);
    CHECK(collapses(true, 0.2f) == 0);
    CHECK(collapses(true, 0.4f) == 1);
    CHECK(collapses(false, 0.03f) == 0);  // the quadric error is above 0.03: the cap decides
    // Without texture coordinates (a one-triangle material island, or --keep-seams): the same.
    CHECK(collapses(false, 0.2f, false) == 1);
    CHECK(collapses(true, 0.2f, false) == 0);
    CHECK(collapses(true, 0.4f, false) == 1);
}

TEST_CASE("rules: the last face of a far vertex, or of t, is never deleted") {
    // quadGrid(2, 2) plus a triangle (8, 9, 10) hanging off its corner 8 by that vertex alone.
    // 9 is the only vertex that may move; its targets are 8 and 10. Onto 8 the triangle dies and
    // takes the far vertex 10 (no other face) with it; onto 10, t's last face dies.
    TestMesh g = quadGrid(2, 2);
    uint32_t s = g.addVertex(3, 2, 0), x = g.addVertex(3, 3, 0);
    g.addTriangle(8, s, x);
    SimplifyStats st;
    LodLevel l = firstCollapse(g, lockAllBut(g.vertexCount(), {s}), {}, &st);
    CHECK(l.indices == g.indices);
    CHECK(st.collapses == 0);
}

TEST_CASE("rules: no collapse duplicates a face of t (a tetrahedron's apex, with t's normal turned by a fin)") {
    // A tetrahedron on its base (t, b, a) in z = 0 (outward: -z), apex s above it, and a fin: a
    // flat triangle (t, p, q) in z = 0 facing +z that touches the tetrahedron at t only (t is a
    // bowtie vertex).
    //
    //     q (-1.5, 2) ------------ p (2.5, 2)     top view; the fin above y = 1, the base below
    //            `.                .'
    //               `.  fin     .'
    //                  ` t (0.5, 1)
    //                   / \.
    //                  / s \      s = (0.5, 0.4, 0.5), above the base
    //                 /     \.
    //        (0, 0) a ------- b (1, 0)
    //
    // Only s may move. Whichever neighbour it goes to, two faces die and the third, e.g. (s, a, b)
    // onto t, becomes (t, a, b): the base again, the other way round. s and t have exactly the far
    // vertices a and b of the dying faces in common, so the link condition holds; the surviving
    // face turns by the tetrahedron's dihedral angle at its edge (51 degrees at a-b, 62 at b-t and
    // t-a: under the default 90); s, tracked on it, faces its own normal (+z). On a lone
    // tetrahedron keepsFacesValid refuses it anyway: the area-weighted normals of t, a and b add
    // up to the base's (-z, 2 x area 1), and the duplicate faces +z. The fin's (+z, 2 x area 4)
    // at t turns that sum to +3 z, and only the duplicate-face rule is left: t already has a face
    // on a and b.
    TestMesh m;
    uint32_t a = m.addVertex(0, 0, 0), b = m.addVertex(1, 0, 0), t = m.addVertex(0.5f, 1, 0);
    uint32_t s = m.addVertex(0.5f, 0.4f, 0.5f);
    uint32_t p = m.addVertex(2.5f, 2, 0), q = m.addVertex(-1.5f, 2, 0);
    m.addTriangle(t, b, a);
    m.addTriangle(s, t, a);
    m.addTriangle(s, a, b);
    m.addTriangle(s, b, t);
    m.addTriangle(t, p, q);
    SimplifyStats st;
    LodLevel l = firstCollapse(m, lockAllBut(m.vertexCount(), {s}), {}, &st);
    CHECK(l.indices == m.indices);
    CHECK(st.collapses == 0);
}

TEST_CASE("rules: --foldover-angle D: no collapse turns a surviving face by more than D") {
    // A chain one collapse per level: each level is the one before with one vertex s moved onto
    // t, so every face that survives a step can be compared with itself before it. With and
    // without the guard, measured lazily or not: each of the four paths to a collapse.
    for (int variant = 0; variant < 4; ++variant)
    for (float deg : {10.0f, 25.0f}) {
        CAPTURE(deg);
        CAPTURE(variant);
        TestMesh g = randomGrid(6, 11, 0.35, 0.2);
        SimplifyOptions o;
        o.foldover_angle_deg = deg;
        o.lazy_guard = variant & 1;
        o.guard_slack = variant & 2 ? 0.0f : 1.4f;
        std::vector<uint32_t> targets;
        for (uint32_t t = g.triangleCount() - 1; t >= 4; --t) targets.push_back(t);
        SimplifyStats st;
        std::vector<LodLevel> levels = gltflod::simplifyChain(g.indices.data(), g.indices.size(), g.positions.data(),
                                                              g.vertexCount(), 12, targets.data(), targets.size(), o, &st);
        REQUIRE(st.foldover_rejections > 0);  // the rule was exercised
        double worst = 0;
        size_t steps = 0;
        std::vector<uint32_t> prev = g.indices;
        for (const LodLevel& l : levels) {
            if (l.indices == prev) continue;
            std::set<uint32_t> before = usedIds(prev), after = usedIds(l.indices);
            std::vector<uint32_t> gone;
            std::set_difference(before.begin(), before.end(), after.begin(), after.end(), std::back_inserter(gone));
            REQUIRE(gone.size() == 1);  // one collapse a step
            uint32_t s = gone[0];
            // t: a vertex whose substitution for s gives this level. A valence-3 s gives the same
            // level whichever neighbour it goes to; the step is legal when one of them keeps every
            // turn within D, so the smallest turn over the t that fit counts.
            bool found = false;
            double step_worst = 1e300;
            for (uint32_t t : before) {
                std::vector<uint32_t> moved;
                for (size_t f = 0; f < prev.size(); f += 3) {
                    uint32_t c[3] = {prev[f], prev[f + 1], prev[f + 2]};
                    bool hs = c[0] == s || c[1] == s || c[2] == s, ht = c[0] == t || c[1] == t || c[2] == t;
                    if (hs && ht) continue;
                    for (uint32_t& v : c) v = v == s ? t : v;
                    moved.insert(moved.end(), c, c + 3);
                }
                if (moved != l.indices) continue;
                found = true;
                double turn = 0;
                for (size_t f = 0, h = 0; f < prev.size(); f += 3) {
                    const uint32_t* c = &prev[f];
                    bool hs = c[0] == s || c[1] == s || c[2] == s, ht = c[0] == t || c[1] == t || c[2] == t;
                    if (hs && ht) continue;
                    if (hs) turn = std::max(turn, angleDeg(faceNormal(g, c), faceNormal(g, &l.indices[h])));
                    h += 3;
                }
                step_worst = std::min(step_worst, turn);
            }
            if (found) {
                if (step_worst > deg + 1e-3) MESSAGE("step " << steps << ": vertex " << s << " turns a face by " << step_worst);
                worst = std::max(worst, step_worst);
            }
            REQUIRE(found);
            steps++;
            prev = l.indices;
        }
        CHECK(steps >= 10);
        CHECK(worst <= deg + 1e-3);
    }
}

// ---- The guard ----------------------------------------------------------------------------------

TEST_CASE("rules: the guard's error cap: a spike higher than max_error stays") {
    // A flat 4 x 4 grid whose centre 12 is raised by h. Every flat vertex can go at no distance;
    // removing 12 leaves a flat fan at z = 0, h from where 12 was, so every collapse of 12 moves
    // the surface by at least h. Down to 2 triangles: with a cap below h the spike stays; with
    // no cap the grid ends as the flat square's 2 triangles on its 4 corners.
    const float h = 0.5f;
    TestMesh g = quadGrid(4, 4);
    g.positions[3 * 12 + 2] = h;
    double diag = bboxDiagonal(g);
    auto run = [&](float cap, SimplifyStats* st) {
        SimplifyOptions o;
        o.max_error = cap;
        return gltflod::simplify(g.indices.data(), g.indices.size(), g.positions.data(), g.vertexCount(), 12, 2, o, st);
    };
    SimplifyStats capped, free;
    LodLevel a = run(float(0.9 * h / diag), &capped);
    CHECK(usedIds(a.indices).count(12) == 1);
    CHECK(a.triangle_count > 2);
    CHECK(capped.stop == gltflod::SimplifyStop::kErrorCap);
    LodLevel b = run(0.0f, &free);
    CHECK(b.triangle_count == 2);
    std::vector<uint32_t> corners = gridCornerIds(4, 4);
    CHECK(usedIds(b.indices) == std::set<uint32_t>(corners.begin(), corners.end()));
}

// ---- Level errors (issue 23, point 3) -------------------------------------------------------------

namespace {

// A unit square folded along its diagonal A-C (C raised by 1), and the level over the same four
// vertices folded along B-D instead: every original vertex is on the level and the reverse, yet
// the level's faces leave the original surface.
struct FoldedSquare {
    TestMesh original, level;
    FoldedSquare() {
        for (TestMesh* m : {&original, &level}) {
            m->addVertex(0, 0, 0);  // A
            m->addVertex(1, 0, 0);  // B
            m->addVertex(1, 1, 1);  // C
            m->addVertex(0, 1, 0);  // D
        }
        original.indices = {0, 1, 2, 0, 2, 3};
        level.indices = {0, 1, 3, 1, 2, 3};
    }
};

using D3 = std::array<double, 3>;

// Distance from p to triangle abc (Ericson, Real-Time Collision Detection 5.1.5), in double.
double triangleDistance(D3 p, D3 a, D3 b, D3 c) {
    auto sub = [](D3 x, D3 y) { return D3{x[0] - y[0], x[1] - y[1], x[2] - y[2]}; };
    auto dot = [](D3 x, D3 y) { return x[0] * y[0] + x[1] * y[1] + x[2] * y[2]; };
    auto at = [](D3 o, D3 d, double t) { return D3{o[0] + d[0] * t, o[1] + d[1] * t, o[2] + d[2] * t}; };
    auto len = [&](D3 q) { auto d = sub(p, q); return std::sqrt(dot(d, d)); };
    auto ab = sub(b, a), ac = sub(c, a), ap = sub(p, a);
    double d1 = dot(ab, ap), d2 = dot(ac, ap);
    if (d1 <= 0 && d2 <= 0) return len(a);
    auto bp = sub(p, b);
    double d3 = dot(ab, bp), d4 = dot(ac, bp);
    if (d3 >= 0 && d4 <= d3) return len(b);
    double vc = d1 * d4 - d3 * d2;
    if (vc <= 0 && d1 >= 0 && d3 <= 0) return len(at(a, ab, d1 / (d1 - d3)));
    auto cp = sub(p, c);
    double d5 = dot(ab, cp), d6 = dot(ac, cp);
    if (d6 >= 0 && d5 <= d6) return len(c);
    double vb = d5 * d2 - d1 * d6;
    if (vb <= 0 && d2 >= 0 && d6 <= 0) return len(at(a, ac, d2 / (d2 - d6)));
    double va = d3 * d6 - d5 * d4;
    if (va <= 0 && (d4 - d3) >= 0 && (d5 - d6) >= 0) return len(at(b, sub(c, b), (d4 - d3) / ((d4 - d3) + (d5 - d6))));
    double denom = 1.0 / (va + vb + vc);
    return len(at(at(a, ab, vb * denom), ac, vc * denom));
}

gltflod::MeshView view(const TestMesh& m, const std::vector<uint32_t>& indices) {
    return {m.positions.data(), m.vertexCount(), 12, indices.data(), indices.size()};
}

// The Hausdorff distance from `from`'s faces to `to`'s, densely: every face sampled on a
// barycentric grid of 64 steps, each sample's exact distance to every face of `to`.
double denseOneSided(const TestMesh& from, const std::vector<uint32_t>& fi, const TestMesh& to, const std::vector<uint32_t>& ti) {
    auto P = [](const TestMesh& m, uint32_t v) {
        return std::array<double, 3>{m.positions[3 * v], m.positions[3 * v + 1], m.positions[3 * v + 2]};
    };
    const int N = 64;
    double worst = 0;
    for (size_t f = 0; f < fi.size(); f += 3) {
        auto a = P(from, fi[f]), b = P(from, fi[f + 1]), c = P(from, fi[f + 2]);
        for (int i = 0; i <= N; ++i)
            for (int j = 0; i + j <= N; ++j) {
                double u = double(i) / N, v = double(j) / N, w = 1 - u - v;
                std::array<double, 3> p = {w * a[0] + u * b[0] + v * c[0], w * a[1] + u * b[1] + v * c[1], w * a[2] + u * b[2] + v * c[2]};
                double best = 1e300;
                for (size_t g = 0; g < ti.size(); g += 3) best = std::min(best, triangleDistance(p, P(to, ti[g]), P(to, ti[g + 1]), P(to, ti[g + 2])));
                worst = std::max(worst, best);
            }
    }
    return worst;
}

}  // namespace

TEST_CASE("rules: measureLevelErrors is two-sided: a level face that leaves the surface counts") {
    FoldedSquare q;
    gltflod::MeshView level = view(q.level, q.level.indices);
    double vertices = gltflod::measureVertexDistances(view(q.original, q.original.indices), &level, 1)[0];
    double measured = gltflod::measureLevelErrors(view(q.original, q.original.indices), &level, 1)[0];
    double truth = std::max(denseOneSided(q.original, q.original.indices, q.level, q.level.indices),
                            denseOneSided(q.level, q.level.indices, q.original, q.original.indices));
    CHECK(vertices < 1e-6);  // every vertex is on both surfaces
    // The level's fold line B-D has its midpoint (0.5, 0.5, 0) 0.5 / sqrt(2) from plane ABC
    // (normal (0, -1, 1) / sqrt 2; the foot (0.5, 0.25, 0.25) lies inside ABC): at least that far.
    CHECK(truth >= 0.5 / std::sqrt(2.0) - 1e-9);
    CHECK(measured <= truth + 1e-6);
    CHECK(measured >= 0.95 * truth);
}

TEST_CASE("rules: exact_error gives each level's symmetric error, not the vertices' one-sided one") {
    // On a rough grid some level's faces leave the original farther than any original vertex is
    // from the level (checked): exact_error must report the symmetric measure for every level.
    TestMesh g = randomGrid(8, 2, 0.3, 0.2);
    SimplifyOptions o;
    o.exact_error = true;
    std::vector<uint32_t> targets = {64, 32, 16, 8};
    std::vector<LodLevel> levels = gltflod::simplifyChain(g.indices.data(), g.indices.size(), g.positions.data(),
                                                          g.vertexCount(), 12, targets.data(), targets.size(), o);
    REQUIRE(levels.size() == targets.size());
    gltflod::MeshView original = view(g, g.indices);
    bool faces_farther = false;
    for (const LodLevel& l : levels) {
        gltflod::MeshView level = view(g, l.indices);
        double symmetric = gltflod::measureLevelErrors(original, &level, 1)[0];
        double vertices = gltflod::measureVertexDistances(original, &level, 1)[0];
        faces_farther |= symmetric > 1.05 * vertices;
        CHECK(double(l.error) == doctest::Approx(symmetric).epsilon(1e-5));
    }
    REQUIRE(faces_farther);
}

// ---- The guard's budget ---------------------------------------------------------------------------

namespace {

// A hexagonal fan: centre at height `height` over a ring of radius r at z = 0, centred at (x, 0);
// counter-clockwise from +z. Returns the centre's id; the ring follows it.
uint32_t addHexFan(TestMesh& m, float x, float r, float height) {
    uint32_t c = m.addVertex(x, 0, height);
    for (int k = 0; k < 6; ++k) {
        double a = k * 3.14159265358979 / 3;
        m.addVertex(x + float(r * std::cos(a)), float(r * std::sin(a)), 0);
    }
    for (uint32_t k = 0; k < 6; ++k) m.addTriangle(c, c + 1 + k, c + 1 + (k + 1) % 6);
    return c;
}

D3 pos3(const TestMesh& m, uint32_t v) { return {m.positions[3 * v], m.positions[3 * v + 1], m.positions[3 * v + 2]}; }

// How far collapsing s onto t moves s's point: its distance to s's surviving faces as they will be.
double fanDistance(const TestMesh& m, uint32_t s, uint32_t t) {
    double best = 1e300;
    for (size_t f = 0; f < m.indices.size(); f += 3) {
        const uint32_t* c = &m.indices[f];
        bool hs = c[0] == s || c[1] == s || c[2] == s, ht = c[0] == t || c[1] == t || c[2] == t;
        if (!hs || ht) continue;
        D3 p[3];
        for (int k = 0; k < 3; ++k) p[k] = pos3(m, c[k] == s ? t : c[k]);
        best = std::min(best, triangleDistance(pos3(m, s), p[0], p[1], p[2]));
    }
    return best;
}

// The farthest t is from the plane of a face of s: the quadric distance (an RMS over those planes,
// s being interior) is at most this.
double farthestPlane(const TestMesh& m, uint32_t s, uint32_t t) {
    double worst = 0;
    for (size_t f = 0; f < m.indices.size(); f += 3) {
        const uint32_t* c = &m.indices[f];
        if (c[0] != s && c[1] != s && c[2] != s) continue;
        D3 a = pos3(m, c[0]), b = pos3(m, c[1]), d = pos3(m, c[2]), q = pos3(m, t);
        D3 u = {b[0] - a[0], b[1] - a[1], b[2] - a[2]}, v = {d[0] - a[0], d[1] - a[1], d[2] - a[2]};
        D3 n = {u[1] * v[2] - u[2] * v[1], u[2] * v[0] - u[0] * v[2], u[0] * v[1] - u[1] * v[0]};
        double l = std::sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
        worst = std::max(worst, std::fabs(n[0] * (q[0] - a[0]) + n[1] * (q[1] - a[1]) + n[2] * (q[2] - a[2])) / l);
    }
    return worst;
}

}  // namespace

TEST_CASE("rules: the guard's budget: a collapse that moves the surface less goes first, whatever SESIMP prefers") {
    // Two fans, each with only its centre free: a small steep spike (r 0.005, height 0.05) and a
    // wide low dome (r 1, height 0.005). SESIMP's cost shrinks with the faces' area much faster than
    // with the angles, so it removes the spike first; but removing the spike moves the surface
    // by its height, removing the dome's top by at most its own. The guard ranks by that first
    // (within its slack of 1.4): the dome goes first.
    TestMesh m;
    uint32_t spike = addHexFan(m, 0, 0.005f, 0.05f);
    uint32_t dome = addHexFan(m, 3, 1.0f, 0.005f);
    std::vector<uint8_t> lock(m.vertexCount(), 1);
    lock[spike] = lock[dome] = 0;
    double spike_moves = 1e300, dome_moves = 1e300;
    for (uint32_t k = 1; k <= 6; ++k) {
        spike_moves = std::min(spike_moves, fanDistance(m, spike, spike + k));
        dome_moves = std::min(dome_moves, std::max(fanDistance(m, dome, dome + k), farthestPlane(m, dome, dome + k)));
    }
    REQUIRE(spike_moves > 1.5 * 1.4 * dome_moves);  // the guard tells them apart beyond its slack
    SesimpReference ref(m);
    Collapse paper = ref.first({spike, dome}, SesimpVariant{});
    REQUIRE(paper.s == spike);  // SESIMP alone prefers the spike
    REQUIRE(ref.first({dome}, SesimpVariant{}).cost > 1.03 * paper.cost);  // by more than rounding
    SimplifyOptions o;
    o.vertex_lock = lock.data();
    auto first = [&](float slack) {
        o.guard_slack = slack;
        LodLevel l = gltflod::simplify(m.indices.data(), m.indices.size(), m.positions.data(), m.vertexCount(), 12,
                                       m.triangleCount() - 1, o);
        std::set<uint32_t> used = usedIds(l.indices);
        REQUIRE(l.triangle_count == m.triangleCount() - 2);
        return used.count(spike) ? (used.count(dome) ? UINT32_MAX : dome) : spike;  // the vertex removed
    };
    CHECK(first(0.0f) == spike);  // the paper's ranking, as the reference says
    CHECK(first(1.4f) == dome);   // the guard's
}

TEST_CASE("rules: the default tracked error is never below the vertices' exact distance to the level") {
    // LodLevel::error without exact_error: the farthest removed vertex from the face it is tracked
    // on, an upper bound of each original vertex's distance to the level (gltflod.h).
    for (uint64_t seed : {2u, 3u, 4u}) {
        CAPTURE(seed);
        TestMesh g = randomGrid(8, seed, 0.3, 0.2);
        std::vector<uint32_t> targets = {64, 32, 16, 8};
        std::vector<LodLevel> levels = gltflod::simplifyChain(g.indices.data(), g.indices.size(), g.positions.data(),
                                                              g.vertexCount(), 12, targets.data(), targets.size());
        gltflod::MeshView original = view(g, g.indices);
        for (const LodLevel& l : levels) {
            gltflod::MeshView level = view(g, l.indices);
            double exact = gltflod::measureVertexDistances(original, &level, 1)[0];
            CHECK(exact > 0);
            CHECK(double(l.error) >= exact * (1 - 1e-5));
        }
    }
}

// ---- Level errors against a dense symmetric truth (issue 23, point 3) -------------------------

namespace {

// Three inputs with known answers: the unit square folded along its diagonal (quadGrid(6, 6) with
// z = min(x, y): two planes meeting on the grid diagonal), a rough random grid, and a spike (a
// flat 4 x 4 grid whose centre is raised by 0.5: every level without the centre is 0.5 from its
// tip, and the 2-triangle level is the flat square on the corners, at exactly 0.5).
struct KnownMesh {
    const char* name;
    TestMesh mesh;
    std::vector<uint32_t> targets;
};

std::vector<KnownMesh> knownMeshes() {
    std::vector<KnownMesh> out;
    TestMesh folded = quadGrid(6, 6);
    for (size_t v = 0; v < folded.vertexCount(); ++v)
        folded.positions[3 * v + 2] = std::min(folded.positions[3 * v], folded.positions[3 * v + 1]);
    out.push_back({"folded square", folded, {36, 16, 8, 2}});
    out.push_back({"rough grid", randomGrid(8, 2, 0.3, 0.2), {64, 32, 16, 8}});
    TestMesh spike = quadGrid(4, 4);
    spike.positions[3 * 12 + 2] = 0.5f;
    out.push_back({"spike", spike, {16, 8, 2}});
    return out;
}

double longestEdge(const TestMesh& m, const std::vector<uint32_t>& indices) {
    double worst = 0;
    for (size_t f = 0; f < indices.size(); f += 3)
        for (int k = 0; k < 3; ++k) {
            D3 a = pos3(m, indices[f + k]), b = pos3(m, indices[f + (k + 1) % 3]);
            worst = std::max(worst, std::sqrt((a[0] - b[0]) * (a[0] - b[0]) + (a[1] - b[1]) * (a[1] - b[1]) + (a[2] - b[2]) * (a[2] - b[2])));
        }
    return worst;
}

// The farthest vertex of `from`'s faces from `to`'s faces, brute force (exact up to rounding).
double vertexOneSided(const TestMesh& from, const std::vector<uint32_t>& fi, const TestMesh& to, const std::vector<uint32_t>& ti) {
    double worst = 0;
    for (uint32_t v : usedIds(fi)) {
        double best = 1e300;
        for (size_t g = 0; g < ti.size(); g += 3)
            best = std::min(best, triangleDistance(pos3(from, v), pos3(to, ti[g]), pos3(to, ti[g + 1]), pos3(to, ti[g + 2])));
        worst = std::max(worst, best);
    }
    return worst;
}

// Dense symmetric distance between a level and its original, cached per level (the three runs
// below mostly make the same levels).
struct DenseTruth {
    const TestMesh& m;
    std::map<std::vector<uint32_t>, double> cache;
    double operator()(const std::vector<uint32_t>& level) {
        auto it = cache.find(level);
        if (it != cache.end()) return it->second;
        double s = std::max(denseOneSided(m, m.indices, m, level), denseOneSided(m, level, m, m.indices));
        return cache[level] = s;
    }
};

}  // namespace

TEST_CASE("rules: each level's error against a dense symmetric measurement: exact_error, the tracked error, the pipeline's bound") {
    // S = the dense symmetric distance of a level (both directions of denseOneSided: every face
    // sampled on a 64-step barycentric grid, each sample's exact distance to the other mesh).
    // The samples cut each face into similar sub-triangles of edges e / 64 at most (e: the longest
    // edge of that mesh); any point of a triangle is within its longest edge / sqrt 3 of a corner
    // (the circumradius of an acute one, at most half the longest edge otherwise), and distances
    // are 1-Lipschitz, so the true symmetric Hausdorff distance H is in [S, S + slack], slack =
    // e / (64 sqrt 3), e the longest edge of either mesh.
    // Expectations, per level:
    //   - exact_error: LodLevel::error is measureLevelErrors (symmetric, on fixed points, never
    //     above H): error <= S + slack, and error >= 0.9 S (its seven points per level face and
    //     the original's vertices find the far points of these meshes; measured, not a bound).
    //   - the default tracked error (gltflod.h: one-sided, original vertices to the level, never
    //     below the exact one): error >= the farthest original vertex from the level, measured
    //     here by brute force. It is not promised to bound S: on the folded square and the rough
    //     grid some level faces leave the original farther than any vertex is from the level.
    //   - the pipeline's error (mesh_levels.cpp sets SimplifyOptions::bound_error: boundLevelErrors
    //     at each snapshot, tolerance 0.3, floor 1e-4 of the diagonal; the report's distances and
    //     MSFT_screencoverage come from it): an upper bound, error >= H >= S, and at most 1.3 x
    //     what it measured (<= H <= S + slack), so error <= 1.3 (S + slack): <= 1.5 S wherever
    //     slack <= 0.15 S, and <= the floor (1e-4 of the diagonal) when S is below it. Where the
    //     slack is larger (small S on big level faces) the 1.5 is measured, not derived.
    // And the spike's 2-triangle level is the flat square, at exactly 0.5 from the tip: S = 0.5,
    // exact_error = 0.5, the tracked error = 0.5, the bound in [0.5, 0.65].
    for (const KnownMesh& k : knownMeshes()) {
        std::string name = k.name;
        CAPTURE(name);
        const TestMesh& g = k.mesh;
        DenseTruth dense{g, {}};
        const double e = longestEdge(g, g.indices), diag = bboxDiagonal(g);
        gltflod::MeshView original = view(g, g.indices);
        auto chain = [&](bool exact, bool bound) {
            SimplifyOptions o;
            o.exact_error = exact;
            o.bound_error = bound;
            std::vector<LodLevel> levels = gltflod::simplifyChain(g.indices.data(), g.indices.size(), g.positions.data(),
                                                                  g.vertexCount(), 12, k.targets.data(), k.targets.size(), o);
            REQUIRE(levels.size() == k.targets.size());
            return levels;
        };
        bool tracked_below = false;
        for (const LodLevel& l : chain(true, false)) {
            CAPTURE(l.triangle_count);
            double s = dense(l.indices), slack = std::max(e, longestEdge(g, l.indices)) / (64 * std::sqrt(3.0));
            CHECK(double(l.error) <= s + slack + 1e-6);
            CHECK(double(l.error) >= 0.9 * s - 1e-6);
            gltflod::MeshView level = view(g, l.indices);
            CHECK(double(l.error) == doctest::Approx(gltflod::measureLevelErrors(original, &level, 1)[0]).epsilon(1e-5));
            if (k.name == std::string("spike") && l.triangle_count == 2) {
                CHECK(s == doctest::Approx(0.5).epsilon(1e-9));
                CHECK(double(l.error) == doctest::Approx(0.5).epsilon(1e-6));
            }
        }
        for (const LodLevel& l : chain(false, false)) {
            CAPTURE(l.triangle_count);
            double vertices = vertexOneSided(g, g.indices, g, l.indices);
            CHECK(double(l.error) >= vertices * (1 - 1e-5) - 1e-7);
            tracked_below |= double(l.error) < 0.95 * dense(l.indices);
            if (k.name == std::string("spike") && l.triangle_count == 2) CHECK(double(l.error) == doctest::Approx(0.5).epsilon(1e-6));
        }
        for (const LodLevel& l : chain(false, true)) {
            CAPTURE(l.triangle_count);
            double s = dense(l.indices);
            CHECK(double(l.error) >= s * (1 - 1e-5) - 1e-9);  // 1e-9: S of an exact level is rounding (1e-15)
            CHECK(double(l.error) <= std::max(1.5 * s, 1e-4 * diag) + 1e-6);
            if (k.name == std::string("spike") && l.triangle_count == 2) {
                CHECK(double(l.error) >= 0.5 * (1 - 1e-6));
                CHECK(double(l.error) <= 0.65);
            }
        }
        if (k.name != std::string("spike")) CHECK(tracked_below);  // why exact_error and the bound exist
    }
}

TEST_CASE("rules: the pipeline's reported level error is within [1, 1.5] x the dense symmetric distance, end to end") {
    // The rough grid through gltf-lod (--levels 3; the cliff rule off and the cap at 20 %, since
    // the grid's first level is already above the defaults' first-level cap): the report's "error" of each
    // level (relative to the mesh's box diagonal; the bound of SimplifyOptions::bound_error, which
    // extras.lod_errors and MSFT_screencoverage are made from) times the diagonal, against S, the
    // dense symmetric distance between the input and the level as written (its own vertices, read
    // back from the output). The bound is never below the true distance H >= S, and is within 1.3
    // of what it measured (<= H), and H <= S + slack with slack = (the longest edge of either
    // mesh) / (64 sqrt 3) (see the case above), checked below to be at most 0.15 S: so
    // S <= error <= 1.3 x 1.15 S < 1.5 S.
    TestMesh g = randomGrid(8, 2, 0.3, 0.2);
    e2e::Json doc = {{"asset", {{"version", "2.0"}}}, {"scene", 0}, {"scenes", {{{"nodes", {0}}}}}, {"nodes", {{{"mesh", 0}}}}};
    std::string bin(reinterpret_cast<const char*>(g.positions.data()), g.positions.size() * 4);
    bin.append(reinterpret_cast<const char*>(g.indices.data()), g.indices.size() * 4);
    float lo[3] = {1e30f, 1e30f, 1e30f}, hi[3] = {-1e30f, -1e30f, -1e30f};
    for (size_t v = 0; v < g.vertexCount(); ++v)
        for (int c = 0; c < 3; ++c) lo[c] = std::min(lo[c], g.positions[3 * v + c]), hi[c] = std::max(hi[c], g.positions[3 * v + c]);
    doc["bufferViews"] = {{{"buffer", 0}, {"byteOffset", 0}, {"byteLength", g.positions.size() * 4}, {"target", 34962}},
                          {{"buffer", 0}, {"byteOffset", g.positions.size() * 4}, {"byteLength", g.indices.size() * 4}, {"target", 34963}}};
    doc["accessors"] = {{{"bufferView", 0}, {"componentType", 5126}, {"count", g.vertexCount()}, {"type", "VEC3"},
                         {"min", {lo[0], lo[1], lo[2]}}, {"max", {hi[0], hi[1], hi[2]}}},
                        {{"bufferView", 1}, {"componentType", 5125}, {"count", g.indices.size()}, {"type", "SCALAR"}}};
    e2e::Json input_prim = {{"attributes", {{"POSITION", 0}}}, {"indices", 1}, {"mode", 4}};
    doc["meshes"] = e2e::Json::array({{{"primitives", e2e::Json::array({input_prim})}}});
    doc["buffers"] = {{{"byteLength", bin.size()}}};
    e2e::TempDir tmp;
    std::string input = tmp / "rough.glb", out = tmp / "rough.lod.glb", report = tmp / "rough.json";
    e2e::writeBytes(input, e2e::glbBytes(doc, bin));
    e2e::Run r = e2e::runOn(input, "-q --levels 3 --max-error-ratio 0 --max-error 0.2 -o " + e2e::quote(out) + " --report " + e2e::quote(report));
    REQUIRE_MESSAGE(r.code == 0, r.out);
    e2e::Json levels = e2e::Json::parse(e2e::readBytes(report))["meshes"][0]["levels"];
    e2e::Gltf o(out);
    const e2e::Json* lod0 = nullptr;
    for (const e2e::Json& n : o.doc["nodes"])
        if (n.contains("extensions") && n["extensions"].contains("MSFT_lod")) lod0 = &n;
    REQUIRE(lod0);
    const e2e::Json& ids = (*lod0)["extensions"]["MSFT_lod"]["ids"];
    REQUIRE(ids.size() == levels.size());
    REQUIRE(levels.size() >= 2);
    const double diag = bboxDiagonal(g);
    for (size_t k = 0; k < ids.size(); ++k) {
        CAPTURE(k);
        const e2e::Json& prim = o.doc["meshes"][o.doc["nodes"][ids[k].get<size_t>()]["mesh"].get<size_t>()]["primitives"][0];
        e2e::AccessorData p = o.accessor(prim["attributes"]["POSITION"]), t = o.accessor(prim["indices"]);
        TestMesh level;
        for (size_t v = 0; v < p.count; ++v) level.addVertex(p.floatAt(v, 0), p.floatAt(v, 1), p.floatAt(v, 2));
        for (size_t i = 0; i < t.count; ++i) level.indices.push_back(t.uintAt(i));
        double s = std::max(denseOneSided(g, g.indices, level, level.indices), denseOneSided(level, level.indices, g, g.indices));
        double error = levels[k]["error"].get<double>() * diag;
        double slack = std::max(longestEdge(g, g.indices), longestEdge(level, level.indices)) / (64 * std::sqrt(3.0));
        CAPTURE(s);
        CAPTURE(error);
        CAPTURE(slack);
        CHECK(s > 0);
        REQUIRE(slack <= 0.15 * s);  // the precondition of the 1.5 below
        CHECK(error >= s * (1 - 1e-4));  // 1e-4: the report's rounding of a float
        CHECK(error <= 1.5 * s);
    }
}
