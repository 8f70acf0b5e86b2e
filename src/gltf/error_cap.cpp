// The error cap's scale (contract in lod.h). The cap (LodOptions::max_error) is relative to the
// bounding-box diagonal of the whole scene as shown (node transforms applied), seen in each mesh's
// own units; never tighter than relative to the mesh's own diagonal. A mesh that is a small part
// of an asset (an arm of a character, a wheel) is judged by what its error does to the asset,
// which is what a viewer sees.
#include "lod.h"

#include <algorithm>
#include <cmath>
#include <cstring>

namespace gltflod {
namespace {

struct Box {
    double lo[3] = {INFINITY, INFINITY, INFINITY}, hi[3] = {-INFINITY, -INFINITY, -INFINITY};
    void add(const double p[3]) {
        for (int k = 0; k < 3; ++k) lo[k] = std::min(lo[k], p[k]), hi[k] = std::max(hi[k], p[k]);
    }
    bool empty() const { return !(lo[0] <= hi[0]); }
    double diagonal() const {
        if (empty()) return 0;
        double d = 0;
        for (int k = 0; k < 3; ++k) d += (hi[k] - lo[k]) * (hi[k] - lo[k]);
        return std::sqrt(d);
    }
};

// The numbers of a JSON array of exactly n finite numbers, or false.
bool numbers(const Json* j, size_t n, double* out) {
    if (!j || !j->is_array() || j->size() != n) return false;
    for (size_t i = 0; i < n; ++i) {
        if (!(*j)[i].is_number()) return false;
        out[i] = (*j)[i].get<double>();
        if (!std::isfinite(out[i])) return false;
    }
    return true;
}

// Column-major 4x4 local matrix of a node (matrix, or TRS); identity where malformed.
void localMatrix(const Json& node, double m[16]) {
    for (int i = 0; i < 16; ++i) m[i] = i % 5 == 0 ? 1 : 0;
    if (numbers(member(node, "matrix"), 16, m)) return;
    double t[3] = {0, 0, 0}, q[4] = {0, 0, 0, 1}, sc[3] = {1, 1, 1};
    if (!numbers(member(node, "translation"), 3, t)) t[0] = t[1] = t[2] = 0;
    if (!numbers(member(node, "rotation"), 4, q)) q[0] = q[1] = q[2] = 0, q[3] = 1;
    if (!numbers(member(node, "scale"), 3, sc)) sc[0] = sc[1] = sc[2] = 1;
    double x = q[0], y = q[1], z = q[2], w = q[3];
    double r[9] = {1 - 2 * (y * y + z * z), 2 * (x * y + z * w),     2 * (x * z - y * w),
                   2 * (x * y - z * w),     1 - 2 * (x * x + z * z), 2 * (y * z + x * w),
                   2 * (x * z + y * w),     2 * (y * z - x * w),     1 - 2 * (x * x + y * y)};
    for (int c = 0; c < 3; ++c)
        for (int k = 0; k < 3; ++k) m[c * 4 + k] = r[c * 3 + k] * sc[c];
    m[12] = t[0], m[13] = t[1], m[14] = t[2];
}

void multiply(const double a[16], const double b[16], double out[16]) {
    for (int c = 0; c < 4; ++c)
        for (int k = 0; k < 4; ++k) {
            double v = 0;
            for (int i = 0; i < 4; ++i) v += a[i * 4 + k] * b[c * 4 + i];
            out[c * 4 + k] = v;
        }
}

// A mesh's bounding box from its POSITION accessors' min/max (decoded data where they are
// missing or malformed).
Box meshBox(const Document& doc, const Json& mesh, size_t m) {
    Box box;
    const Json* prims = member(mesh, "primitives");
    if (!prims || !prims->is_array()) return box;
    for (size_t p = 0; p < prims->size(); ++p) {
        const Json* attrs = member((*prims)[p], "attributes");
        const Json* pos = attrs ? member(*attrs, "POSITION") : nullptr;
        if (!pos || !pos->is_number_integer()) continue;
        const Json* accessors = member(doc.json, "accessors");
        int64_t a = pos->get<int64_t>();
        if (!accessors || !accessors->is_array() || a < 0 || size_t(a) >= accessors->size()) continue;
        double lo[3], hi[3];
        const Json& acc = (*accessors)[size_t(a)];
        if (numbers(member(acc, "min"), 3, lo) && numbers(member(acc, "max"), 3, hi)) {
            box.add(lo);
            box.add(hi);
            continue;
        }
        std::string where = "meshes[" + std::to_string(m) + "].primitives[" + std::to_string(p) + "].attributes.POSITION";
        std::vector<float> f = positionsAsFloat(readAccessor(doc, a, where), doc.path + ": " + where);
        for (size_t i = 0; i + 2 < f.size(); i += 3) {
            double q[3] = {f[i], f[i + 1], f[i + 2]};
            if (std::isfinite(q[0]) && std::isfinite(q[1]) && std::isfinite(q[2])) box.add(q);
        }
    }
    return box;
}

}  // namespace

std::vector<float> capScales(const Document& doc, size_t mesh_count) {
    std::vector<float> out(mesh_count, 1.0f);
    const Json* meshes = member(doc.json, "meshes");
    const Json* nodes = member(doc.json, "nodes");
    const Json* scenes = member(doc.json, "scenes");
    if (!meshes || !nodes || !scenes || !nodes->is_array() || !scenes->is_array()) return out;
    std::vector<Box> boxes(mesh_count);
    std::vector<uint8_t> boxed(mesh_count, 0);
    std::vector<double> scale(mesh_count, 0.0);
    Box scene;
    // Depth-first over every scene; a node is visited once per path, and a depth limit stops
    // cycles in malformed files.
    struct Item {
        size_t node;
        double world[16];
        int depth;
    };
    std::vector<Item> stack;
    for (const Json& sc : *scenes) {
        const Json* roots = member(sc, "nodes");
        if (!roots || !roots->is_array()) continue;
        for (const Json& r : *roots) {
            if (!r.is_number_integer() || r.get<int64_t>() < 0 || size_t(r.get<int64_t>()) >= nodes->size()) continue;
            Item it;
            it.node = size_t(r.get<int64_t>());
            it.depth = 0;
            for (int i = 0; i < 16; ++i) it.world[i] = i % 5 == 0 ? 1 : 0;
            stack.push_back(it);
        }
    }
    size_t visits = 0;
    while (!stack.empty() && visits++ < 4 * nodes->size() + 64) {
        Item it = stack.back();
        stack.pop_back();
        const Json& node = (*nodes)[it.node];
        double local[16], world[16];
        localMatrix(node, local);
        multiply(it.world, local, world);
        const Json* mj = member(node, "mesh");
        if (mj && mj->is_number_integer() && mj->get<int64_t>() >= 0 && size_t(mj->get<int64_t>()) < mesh_count) {
            size_t m = size_t(mj->get<int64_t>());
            if (!boxed[m]) boxes[m] = meshBox(doc, (*meshes)[m], m), boxed[m] = 1;
            double s = 0;
            for (int c = 0; c < 3; ++c)
                s = std::max(s, std::sqrt(world[c * 4] * world[c * 4] + world[c * 4 + 1] * world[c * 4 + 1] +
                                          world[c * 4 + 2] * world[c * 4 + 2]));
            scale[m] = std::max(scale[m], s);
            if (!boxes[m].empty())
                for (int corner = 0; corner < 8; ++corner) {
                    double p[3] = {boxes[m].lo[0], boxes[m].lo[1], boxes[m].lo[2]};
                    for (int k = 0; k < 3; ++k)
                        if (corner >> k & 1) p[k] = boxes[m].hi[k];
                    double q[3];
                    for (int k = 0; k < 3; ++k) q[k] = world[k] * p[0] + world[4 + k] * p[1] + world[8 + k] * p[2] + world[12 + k];
                    if (std::isfinite(q[0]) && std::isfinite(q[1]) && std::isfinite(q[2])) scene.add(q);
                }
        }
        const Json* children = member(node, "children");
        if (!children || !children->is_array() || it.depth >= 64) continue;
        for (const Json& c : *children) {
            if (!c.is_number_integer() || c.get<int64_t>() < 0 || size_t(c.get<int64_t>()) >= nodes->size()) continue;
            Item child;
            child.node = size_t(c.get<int64_t>());
            child.depth = it.depth + 1;
            memcpy(child.world, world, sizeof(world));
            stack.push_back(child);
        }
    }
    double scene_diagonal = scene.diagonal();
    for (size_t m = 0; m < mesh_count; ++m) {
        double own = boxes[m].diagonal();
        if (!(own > 0) || !(scale[m] > 0) || !std::isfinite(scene_diagonal)) continue;
        out[m] = float(std::max(1.0, scene_diagonal / scale[m] / own));
    }
    return out;
}

void nodeLocalMatrix(const Json& node, double m[16]) { localMatrix(node, m); }

}  // namespace gltflod
