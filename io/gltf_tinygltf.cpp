// gltf_tinygltf.cpp - glTF 2.0 -> rt_scene through Debian's shipped libtinygltf.so.
//
// The only C++ of the loader: tinygltf parses JSON/GLB and decodes images (stb_image inside the
// library, expanded to RGBA); everything it does not check is checked here (asset version,
// required extensions, accessor bounds, index ranges, the node tree) so bad files end in one
// RT_ERR_INPUT line that starts with the file path, never in a crash. Written C-style on purpose:
// the scene it fills is plain C memory (malloc'ed, freed by rt_scene_release).
#include <tiny_gltf.h>

#include "rt_gltf.h"

#include <array>
#include <cmath>
#include <cstdarg>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <map>
#include <new>
#include <set>
#include <string>
#include <vector>

namespace {

// Thrown after rt_fail has recorded the message; caught at the C boundary.
struct load_failed {};

typedef std::array<double, 16> mat4; // column-major, as glTF

mat4 mat_identity()
{
    mat4 m{};
    m[0] = m[5] = m[10] = m[15] = 1.0;
    return m;
}

// the scene model's composition (rt_scene.h), shared with animation posing
mat4 mat_mul(const mat4 &a, const mat4 &b)
{
    mat4 r;
    rt_mat4_mul(a.data(), b.data(), r.data());
    return r;
}

mat4 mat_trs(const double t[3], const double q[4], const double s[3])
{
    mat4 m;
    rt_mat4_trs(t, q, s, m.data());
    return m;
}

// column-major 4x4 -> the scene's row-major 3x4
void mat_to_3x4(const mat4 &m, double out[12])
{
    for (int r = 0; r < 3; ++r)
        for (int c = 0; c < 4; ++c)
            out[4 * r + c] = m[c * 4 + r];
}

// Inverse transpose of the upper 3x3 (column-major 3x3 out), for normals; 0 if singular.
int normal_matrix(const mat4 &m, double n[9])
{
    double a = m[0], b = m[4], c = m[8], d = m[1], e = m[5], f = m[9], g = m[2], h = m[6], i = m[10];
    double A = e * i - f * h, B = -(d * i - f * g), C = d * h - e * g;
    double det = a * A + b * B + c * C;
    if (!(std::fabs(det) > 0.0) || !std::isfinite(det))
        return 0;
    // inverse transpose = cofactor matrix / det; n[col*3+row]
    double id = 1.0 / det;
    double cof[3][3] = {{A, B, C},
                        {-(b * i - c * h), a * i - c * g, -(a * h - b * g)},
                        {b * f - c * e, -(a * f - c * d), a * e - b * d}};
    for (int r = 0; r < 3; ++r)
        for (int col = 0; col < 3; ++col)
            n[col * 3 + r] = cof[r][col] * id;
    return 1;
}

char *dup_c(const std::string &s)
{
    char *p = static_cast<char *>(std::malloc(s.size() + 1));
    if (!p)
        throw std::bad_alloc();
    std::memcpy(p, s.c_str(), s.size() + 1);
    return p;
}

template <typename T> T *copy_c(const std::vector<T> &v)
{
    if (v.empty())
        return nullptr;
    T *p = static_cast<T *>(std::malloc(v.size() * sizeof(T)));
    if (!p)
        throw std::bad_alloc();
    std::memcpy(p, v.data(), v.size() * sizeof(T));
    return p;
}

// tinygltf's messages are multi-line; the contract is one line.
std::string one_line(const std::string &s)
{
    std::string r;
    for (char ch : s) {
        if (ch == '\n' || ch == '\r') {
            if (!r.empty() && r.back() != ' ')
                r += "; ";
        } else {
            r += ch;
        }
    }
    while (!r.empty() && (r.back() == ' ' || r.back() == ';'))
        r.pop_back();
    return r;
}

const char *mode_name(int mode)
{
    switch (mode) {
    case TINYGLTF_MODE_POINTS: return "POINTS";
    case TINYGLTF_MODE_LINE: return "LINES";
    case TINYGLTF_MODE_LINE_LOOP: return "LINE_LOOP";
    default: return "LINE_STRIP";
    }
}

struct MeshData {
    std::vector<float> pos, nrm, uv;
    std::vector<uint32_t> idx, sub;
    bool has_nrm = false, has_uv = false;
    // a deformed mesh's unposed data (rt_deform), collected only when deform is set
    bool deform = false;
    std::vector<float> base_pos, base_nrm;
    std::vector<std::vector<float>> deltas;  // per target, 3 per vertex
    std::vector<std::vector<float>> ndeltas; // per target, NORMAL deltas, 3 per vertex
    bool has_ndelta = false;                 // some target of some primitive has NORMAL
    std::vector<std::vector<uint32_t>> jnt;  // per JOINTS_n set, 4 per vertex
    std::vector<std::vector<float>> jwt;     // per WEIGHTS_n set, 4 per vertex
};

class Loader {
  public:
    Loader(const char *path, const tinygltf::Model &model, rt_scene *scene) : path_(path), m_(model), s_(scene) {}
    void run();
    // a warning for this file's one warning line (joined with "; ", printed at the end of run)
    void warn(const char *fmt, ...) __attribute__((format(printf, 2, 3)));

  private:
    const char *path_;
    const tinygltf::Model &m_;
    rt_scene *s_;

    std::vector<int> parent_;
    std::vector<mat4> world_;
    std::vector<char> world_done_;
    uint32_t default_material_ = 0;
    std::map<std::vector<int>, uint32_t> mesh_by_key_;   // (POSITION, indices, mode) per primitive
    std::vector<int64_t> mat_offset_;                    // per glTF mesh, -1 until used
    std::map<std::array<int, 3>, int32_t> tex_by_key_;   // (image, srgb, sampler)
    bool camera_done_ = false;

    // once-per-file warnings and counters reported at the end
    bool warned_texcoord_ = false, warned_ttransform_ = false, warned_morph_ = false;
    bool warned_skin_ = false, warned_image_ = false;
    bool has_normal_occ_ = false, has_alpha_ = false;
    std::map<std::string, size_t> skipped_modes_;
    std::string warnings_; // every warning of this file, one line (the rt_error.h contract)
    size_t nonfinite_vertices_ = 0, singular_instances_ = 0, empty_instances_ = 0;

    [[noreturn]] void fail(const char *fmt, ...) __attribute__((format(printf, 2, 3)));

    const tinygltf::Accessor &accessor(int ai, const char *what);
    void read_accessor(int ai, const char *what, int want_type, std::vector<double> &out);
    void read_floats(int ai, const char *what, int want_type, std::vector<float> &out);

    void check_file();
    void build_tree();
    const mat4 &world(int node);
    void convert_nodes();
    void convert_materials();
    int32_t texture(int index, int texcoord, const tinygltf::ExtensionMap &ext, int srgb, const char *what, int mat);
    uint32_t material_offset(int gm);
    bool read_skin_set(int gm, int p, int set, size_t nv, size_t num_joints, std::vector<double> &jv,
                       std::vector<double> &wv);
    void keep_deform(int gm, int p, size_t nv, const std::vector<float> &pos, const std::vector<float> &nrm,
                     MeshData &d, size_t num_joints);
    void append_primitive(int gm, int p, MeshData &d, std::map<std::array<int, 3>, uint32_t> *vcache,
                          const std::vector<mat4> *joints);
    int64_t store_mesh(MeshData &d, const std::string &name);
    int64_t rigid_mesh(int gm);
    int64_t deformed_mesh(int gm, int node, bool skinned);
    void keep_skin(int skin);
    void add_instance(int64_t mesh, int gm, int node, const mat4 &w, const mat4 &local, bool skinned);
    void visit(int node);
    void take_camera(int node);
    void convert_animations();
    void report_warnings();
};

void Loader::warn(const char *fmt, ...)
{
    va_list ap, ap2;
    va_start(ap, fmt);
    va_copy(ap2, ap);
    int n = std::vsnprintf(nullptr, 0, fmt, ap);
    va_end(ap);
    std::string buf(n > 0 ? (size_t)n + 1 : 1, '\0');
    std::vsnprintf(&buf[0], buf.size(), fmt, ap2);
    va_end(ap2);
    buf.resize(n > 0 ? (size_t)n : 0);
    warnings_ += (warnings_.empty() ? "" : "; ") + one_line(buf);
}

void Loader::fail(const char *fmt, ...)
{
    char buf[768];
    va_list ap;
    va_start(ap, fmt);
    std::vsnprintf(buf, sizeof buf, fmt, ap);
    va_end(ap);
    rt_fail(RT_ERR_INPUT, "%s: %s", path_, buf);
    throw load_failed();
}

const tinygltf::Accessor &Loader::accessor(int ai, const char *what)
{
    if (ai < 0 || (size_t)ai >= m_.accessors.size())
        fail("%s: accessor %d out of range (%zu accessors)", what, ai, m_.accessors.size());
    return m_.accessors[ai];
}

// Bytes [offset, offset + stride * (count - 1) + elem) of a buffer view, checked.
static bool view_range_ok(const tinygltf::Model &m, int bv, size_t offset, size_t stride, size_t count, size_t elem)
{
    if (bv < 0 || (size_t)bv >= m.bufferViews.size())
        return false;
    const tinygltf::BufferView &v = m.bufferViews[bv];
    if (v.buffer < 0 || (size_t)v.buffer >= m.buffers.size())
        return false;
    size_t blen = m.buffers[v.buffer].data.size();
    if (v.byteOffset > blen || v.byteLength > blen - v.byteOffset)
        return false;
    if (count == 0)
        return true;
    if (offset > v.byteLength)
        return false;
    size_t avail = v.byteLength - offset;
    if (elem > avail)
        return false;
    return (count - 1) <= (avail - elem) / stride;
}

static double read_component(const unsigned char *p, int ctype, bool normalized)
{
    switch (ctype) {
    case TINYGLTF_COMPONENT_TYPE_FLOAT: { float f; std::memcpy(&f, p, 4); return f; }
    case TINYGLTF_COMPONENT_TYPE_DOUBLE: { double f; std::memcpy(&f, p, 8); return f; }
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE: return normalized ? p[0] / 255.0 : p[0];
    case TINYGLTF_COMPONENT_TYPE_BYTE: {
        double v = (int8_t)p[0];
        return normalized ? std::fmax(v / 127.0, -1.0) : v;
    }
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT: {
        uint16_t v; std::memcpy(&v, p, 2);
        return normalized ? v / 65535.0 : v;
    }
    case TINYGLTF_COMPONENT_TYPE_SHORT: {
        int16_t v; std::memcpy(&v, p, 2);
        return normalized ? std::fmax(v / 32767.0, -1.0) : v;
    }
    case TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT: {
        uint32_t v; std::memcpy(&v, p, 4);
        return normalized ? v / 4294967295.0 : v;
    }
    default: { int32_t v; std::memcpy(&v, p, 4); return v; }
    }
}

// An accessor without a bufferView (all zeros, sparse values aside) of more components than this
// is refused: 2^26 (2^24 VEC4s, far beyond any sparse use seen) keeps its doubles within 512 MiB.
static const size_t k_max_unbacked = (size_t)1 << 26;

// Any accessor as doubles (count * components), normalisation and sparse substitution applied.
// Doubles hold every glTF component type exactly, so one reader serves indices and floats.
void Loader::read_accessor(int ai, const char *what, int want_type, std::vector<double> &out)
{
    const tinygltf::Accessor &a = accessor(ai, what);
    if (want_type >= 0 && a.type != want_type)
        fail("%s: accessor %d has type %d, expected %d", what, ai, a.type, want_type);
    int nc = tinygltf::GetNumComponentsInType((uint32_t)a.type);
    int cs = tinygltf::GetComponentSizeInBytes((uint32_t)a.componentType);
    if (nc <= 0 || cs <= 0)
        fail("%s: accessor %d has an invalid type or componentType", what, ai);
    if (a.count > (size_t)1 << 31)
        fail("%s: accessor %d count %zu too large", what, ai, a.count);
    size_t elem = (size_t)nc * (size_t)cs;
    // Every size check comes before the allocation: a count the data cannot back is bad input,
    // not an out-of-memory (count * stride against the view, the view against its buffer).
    size_t stride = elem;
    if (a.bufferView >= 0) {
        if ((size_t)a.bufferView < m_.bufferViews.size() && m_.bufferViews[a.bufferView].byteStride)
            stride = m_.bufferViews[a.bufferView].byteStride;
        if (!view_range_ok(m_, a.bufferView, a.byteOffset, stride, a.count, elem))
            fail("%s: accessor %d (bufferView %d, offset %zu, count %zu, %zu bytes each) lies outside its buffer "
                 "view or buffer", what, ai, a.bufferView, a.byteOffset, a.count, stride);
    } else if (a.count * (size_t)nc > k_max_unbacked) {
        // no bufferView means zeros (plus sparse values); the data cannot bound the count, so a cap does
        fail("%s: accessor %d has no bufferView and count %zu (more than %zu zero components)", what, ai,
             a.count, k_max_unbacked);
    }
    out.assign(a.count * (size_t)nc, 0.0); // no bufferView: zeros, as glTF says
    if (a.bufferView >= 0) {
        const tinygltf::BufferView &v = m_.bufferViews[a.bufferView];
        const unsigned char *base = m_.buffers[v.buffer].data.data() + v.byteOffset + a.byteOffset;
        for (size_t i = 0; i < a.count; ++i)
            for (int c = 0; c < nc; ++c)
                out[i * nc + c] = read_component(base + i * stride + (size_t)c * cs, a.componentType, a.normalized);
    }
    if (a.sparse.isSparse) {
        size_t n = a.sparse.count > 0 ? (size_t)a.sparse.count : 0;
        int ics = tinygltf::GetComponentSizeInBytes((uint32_t)a.sparse.indices.componentType);
        if (ics <= 0 || ics > 4 ||
            !view_range_ok(m_, a.sparse.indices.bufferView, (size_t)a.sparse.indices.byteOffset, ics, n, ics) ||
            !view_range_ok(m_, a.sparse.values.bufferView, (size_t)a.sparse.values.byteOffset, elem, n, elem))
            fail("%s: sparse accessor %d lies outside its buffers", what, ai);
        const tinygltf::BufferView &iv = m_.bufferViews[a.sparse.indices.bufferView];
        const tinygltf::BufferView &vv = m_.bufferViews[a.sparse.values.bufferView];
        const unsigned char *ib = m_.buffers[iv.buffer].data.data() + iv.byteOffset + a.sparse.indices.byteOffset;
        const unsigned char *vb = m_.buffers[vv.buffer].data.data() + vv.byteOffset + a.sparse.values.byteOffset;
        for (size_t k = 0; k < n; ++k) {
            double t = read_component(ib + k * ics, a.sparse.indices.componentType, false);
            if (!(t >= 0 && t < (double)a.count))
                fail("%s: sparse accessor %d index %.0f out of range (count %zu)", what, ai, t, a.count);
            size_t i = (size_t)t;
            for (int c = 0; c < nc; ++c)
                out[i * nc + c] = read_component(vb + k * elem + (size_t)c * cs, a.componentType, a.normalized);
        }
    }
}

void Loader::read_floats(int ai, const char *what, int want_type, std::vector<float> &out)
{
    std::vector<double> d;
    read_accessor(ai, what, want_type, d);
    out.resize(d.size());
    for (size_t i = 0; i < d.size(); ++i)
        out[i] = (float)d[i];
}

void Loader::check_file()
{
    const std::string &ver = m_.asset.version;
    if (!(ver.size() >= 1 && ver[0] == '2' && (ver.size() == 1 || ver[1] == '.')))
        fail("unsupported glTF version %s (only 2.x is supported)", ver.empty() ? "(none)" : ver.c_str());
    static const char *const ok[] = {"KHR_materials_emissive_strength", "EXT_mesh_gpu_instancing",
                                     "KHR_texture_transform", "KHR_mesh_quantization"};
    for (const std::string &e : m_.extensionsRequired) {
        bool known = false;
        for (const char *k : ok)
            known |= e == k;
        if (!known)
            fail("requires unsupported extension %s", e.c_str());
    }
    std::string ignored;
    for (const std::string &e : m_.extensionsUsed) {
        bool known = false;
        for (const char *k : ok)
            known |= e == k;
        if (!known)
            ignored += (ignored.empty() ? "" : ", ") + e;
    }
    if (!ignored.empty())
        warn("optional extensions ignored: %s", ignored.c_str());
}

// Parent links; a node with two parents or a cycle is not a tree and is refused.
void Loader::build_tree()
{
    size_t n = m_.nodes.size();
    parent_.assign(n, -1);
    for (size_t i = 0; i < n; ++i) {
        const tinygltf::Node &nd = m_.nodes[i];
        for (int c : nd.children) {
            if (c < 0 || (size_t)c >= n)
                fail("node %zu: child %d out of range (%zu nodes)", i, c, n);
            if ((size_t)c == i)
                fail("node cycle: node %zu is its own child", i);
            if (parent_[c] >= 0)
                fail("node %d has two parents (%d and %zu): the node hierarchy must be a tree", c, parent_[c], i);
            parent_[c] = (int)i;
        }
        if (nd.mesh >= 0 && (size_t)nd.mesh >= m_.meshes.size())
            fail("node %zu: mesh %d out of range (%zu meshes)", i, nd.mesh, m_.meshes.size());
        if (nd.skin >= 0 && (size_t)nd.skin >= m_.skins.size())
            fail("node %zu: skin %d out of range (%zu skins)", i, nd.skin, m_.skins.size());
        if (nd.camera >= 0 && (size_t)nd.camera >= m_.cameras.size())
            fail("node %zu: camera %d out of range (%zu cameras)", i, nd.camera, m_.cameras.size());
    }
    // With one parent each, a cycle is a parent chain that never reaches a root.
    std::vector<char> state(n, 0); // 0 unknown, 1 on the current chain, 2 reaches a root
    for (size_t i = 0; i < n; ++i) {
        size_t j = i;
        while (state[j] == 0) {
            state[j] = 1;
            if (parent_[j] < 0)
                break;
            j = (size_t)parent_[j];
        }
        if (state[j] == 1 && parent_[j] >= 0)
            fail("node cycle through node %zu", j);
        for (j = i; state[j] == 1; j = (size_t)parent_[j]) {
            state[j] = 2;
            if (parent_[j] < 0)
                break;
        }
    }
    world_.assign(n, mat4{});
    world_done_.assign(n, 0);
}

const mat4 &Loader::world(int node)
{
    if (world_done_[node])
        return world_[node];
    const tinygltf::Node &nd = m_.nodes[node];
    mat4 local;
    if (nd.matrix.size() == 16) {
        for (int k = 0; k < 16; ++k)
            local[k] = nd.matrix[k];
    } else {
        double t[3] = {0, 0, 0}, r[4] = {0, 0, 0, 1}, s[3] = {1, 1, 1};
        if (nd.translation.size() == 3)
            for (int k = 0; k < 3; ++k)
                t[k] = nd.translation[k];
        if (nd.rotation.size() == 4)
            for (int k = 0; k < 4; ++k)
                r[k] = nd.rotation[k];
        if (nd.scale.size() == 3)
            for (int k = 0; k < 3; ++k)
                s[k] = nd.scale[k];
        local = mat_trs(t, r, s);
    }
    // the tree is acyclic (build_tree), so this recursion ends; depth = hierarchy depth
    world_[node] = parent_[node] >= 0 ? mat_mul(world(parent_[node]), local) : local;
    world_done_[node] = 1;
    return world_[node];
}

void Loader::convert_nodes()
{
    s_->nodes = static_cast<rt_node *>(std::calloc(m_.nodes.size() ? m_.nodes.size() : 1, sizeof(rt_node)));
    if (!s_->nodes)
        throw std::bad_alloc();
    s_->num_nodes = (uint32_t)m_.nodes.size();
    for (size_t i = 0; i < m_.nodes.size(); ++i) {
        const tinygltf::Node &nd = m_.nodes[i];
        rt_node &o = s_->nodes[i];
        o.name = dup_c(nd.name);
        o.parent = parent_[i];
        o.mesh = nd.mesh;
        o.skin = nd.skin;
        o.camera = nd.camera;
        o.rotation[3] = 1.0;
        o.scale[0] = o.scale[1] = o.scale[2] = 1.0;
        for (size_t k = 0; k < 3 && nd.translation.size() == 3; ++k)
            o.translation[k] = nd.translation[k];
        for (size_t k = 0; k < 4 && nd.rotation.size() == 4; ++k)
            o.rotation[k] = nd.rotation[k];
        for (size_t k = 0; k < 3 && nd.scale.size() == 3; ++k)
            o.scale[k] = nd.scale[k];
        o.has_matrix = nd.matrix.size() == 16;
        for (int k = 0; k < 16; ++k)
            o.matrix[k] = o.has_matrix ? nd.matrix[k] : (k % 5 == 0 ? 1.0 : 0.0);
    }
}

int32_t Loader::texture(int index, int texcoord, const tinygltf::ExtensionMap &ext, int srgb, const char *what, int mat)
{
    if (index < 0)
        return RT_NO_TEXTURE;
    if ((size_t)index >= m_.textures.size())
        fail("material %d: %s texture %d out of range (%zu textures)", mat, what, index, m_.textures.size());
    if (ext.count("KHR_texture_transform") && !warned_ttransform_) {
        warn("KHR_texture_transform ignored");
        warned_ttransform_ = true;
    }
    if (texcoord != 0) {
        if (!warned_texcoord_)
            warn("material %d: %s texture uses TEXCOORD_%d; only TEXCOORD_0 is supported, texture ignored", mat, what, texcoord);
        warned_texcoord_ = true;
        return RT_NO_TEXTURE;
    }
    const tinygltf::Texture &t = m_.textures[index];
    int src = t.source;
    if (src < 0 || (size_t)src >= m_.images.size() || m_.images[src].image.empty() || m_.images[src].width <= 0 ||
        m_.images[src].height <= 0 || (m_.images[src].bits != 8 && m_.images[src].bits != 16) ||
        m_.images[src].component < 1 || m_.images[src].component > 4) {
        if (!warned_image_)
            warn("texture %d has no decoded image (missing, undecodable or unsupported); ignored", index);
        warned_image_ = true;
        return RT_NO_TEXTURE;
    }
    int sampler = t.sampler >= 0 && (size_t)t.sampler < m_.samplers.size() ? t.sampler : -1;
    std::array<int, 3> key = {src, srgb, sampler};
    auto it = tex_by_key_.find(key);
    if (it != tex_by_key_.end())
        return it->second;

    const tinygltf::Image &im = m_.images[src];
    size_t npix = (size_t)im.width * (size_t)im.height;
    size_t bpc = im.bits / 8;
    if (im.image.size() < npix * im.component * bpc)
        fail("image %d: decoded data shorter than %dx%dx%d", src, im.width, im.height, im.component);
    uint8_t *rgba = static_cast<uint8_t *>(std::malloc(npix * 4));
    if (!rgba)
        throw std::bad_alloc();
    const unsigned char *p = im.image.data();
    for (size_t i = 0; i < npix; ++i) {
        uint8_t c[4] = {0, 0, 0, 255};
        for (int k = 0; k < im.component; ++k) {
            const unsigned char *q = p + (i * im.component + k) * bpc;
            if (bpc == 1) {
                c[k] = q[0];
            } else {
                uint16_t v;
                std::memcpy(&v, q, 2);
                c[k] = (uint8_t)((v * 255u + 32767u) / 65535u);
            }
        }
        if (im.component <= 2) { // grey (+ alpha)
            uint8_t a = im.component == 2 ? c[1] : 255;
            c[1] = c[2] = c[0];
            c[3] = a;
        }
        std::memcpy(rgba + 4 * i, c, 4);
    }
    rt_texture *tx = rt_scene_add_texture(s_);
    if (!tx) {
        std::free(rgba);
        throw std::bad_alloc();
    }
    tx->width = (uint32_t)im.width;
    tx->height = (uint32_t)im.height;
    tx->rgba8 = rgba;
    tx->srgb = srgb;
    tx->wrap_s = sampler >= 0 ? m_.samplers[sampler].wrapS : TINYGLTF_TEXTURE_WRAP_REPEAT;
    tx->wrap_t = sampler >= 0 ? m_.samplers[sampler].wrapT : TINYGLTF_TEXTURE_WRAP_REPEAT;
    tx->nearest = sampler >= 0 && m_.samplers[sampler].magFilter == TINYGLTF_TEXTURE_FILTER_NEAREST;
    int32_t id = (int32_t)(s_->num_textures - 1);
    tex_by_key_[key] = id;
    return id;
}

void Loader::convert_materials()
{
    for (size_t i = 0; i < m_.materials.size(); ++i) {
        const tinygltf::Material &gm = m_.materials[i];
        const tinygltf::PbrMetallicRoughness &pbr = gm.pbrMetallicRoughness;
        rt_material mat;
        rt_material_default(&mat);
        for (int k = 0; k < 4; ++k)
            mat.base_color[k] = pbr.baseColorFactor.size() == 4 ? (float)pbr.baseColorFactor[k] : 1.0f;
        mat.metallic = (float)pbr.metallicFactor;
        mat.roughness = (float)pbr.roughnessFactor;
        double strength = 1.0;
        auto es = gm.extensions.find("KHR_materials_emissive_strength");
        if (es != gm.extensions.end() && es->second.Has("emissiveStrength") &&
            es->second.Get("emissiveStrength").IsNumber())
            strength = es->second.Get("emissiveStrength").GetNumberAsDouble();
        for (int k = 0; k < 3; ++k)
            mat.emissive[k] = gm.emissiveFactor.size() == 3 ? (float)(gm.emissiveFactor[k] * strength) : 0.0f;
        int mi = (int)i;
        mat.base_color_tex = texture(pbr.baseColorTexture.index, pbr.baseColorTexture.texCoord,
                                     pbr.baseColorTexture.extensions, 1, "baseColor", mi);
        mat.metal_rough_tex = texture(pbr.metallicRoughnessTexture.index, pbr.metallicRoughnessTexture.texCoord,
                                      pbr.metallicRoughnessTexture.extensions, 0, "metallicRoughness", mi);
        mat.emissive_tex = texture(gm.emissiveTexture.index, gm.emissiveTexture.texCoord, gm.emissiveTexture.extensions,
                                   1, "emissive", mi);
        if (gm.normalTexture.index >= 0 || gm.occlusionTexture.index >= 0)
            has_normal_occ_ = true;
        if (gm.doubleSided)
            mat.flags |= RT_MAT_DOUBLE_SIDED;
        if (!gm.alphaMode.empty() && gm.alphaMode != "OPAQUE") {
            mat.flags |= RT_MAT_ALPHA_IGNORED;
            has_alpha_ = true;
        }
        rt_material *o = rt_scene_add_material(s_);
        if (!o)
            throw std::bad_alloc();
        *o = mat;
        o->name = dup_c(gm.name);
    }
    rt_material *d = rt_scene_add_material(s_);
    if (!d)
        throw std::bad_alloc();
    rt_material_default(d);
    d->name = dup_c("default");
    default_material_ = s_->num_materials - 1;
}

// All instances of one glTF mesh share its (instance, submesh) material list.
uint32_t Loader::material_offset(int gm)
{
    if (mat_offset_[gm] >= 0)
        return (uint32_t)mat_offset_[gm];
    const tinygltf::Mesh &mesh = m_.meshes[gm];
    uint32_t off = s_->num_instance_materials;
    size_t n = off + mesh.primitives.size();
    uint32_t *p = static_cast<uint32_t *>(std::realloc(s_->instance_materials, (n ? n : 1) * sizeof(uint32_t)));
    if (!p)
        throw std::bad_alloc();
    s_->instance_materials = p;
    for (size_t k = 0; k < mesh.primitives.size(); ++k) {
        int mi = mesh.primitives[k].material;
        if (mi >= 0 && (size_t)mi >= m_.materials.size())
            fail("mesh %d primitive %zu: material %d out of range (%zu materials)", gm, k, mi, m_.materials.size());
        p[off + k] = mi >= 0 ? (uint32_t)mi : default_material_;
    }
    s_->num_instance_materials = (uint32_t)n;
    mat_offset_[gm] = off;
    return off;
}

// Appends primitive p of glTF mesh gm: its vertices (shared with earlier primitives of the same
// attribute accessors through vcache), its triangles and their submesh number. With joints
// (a posed skin) each vertex is moved by its blended joint matrix.
void Loader::append_primitive(int gm, int p, MeshData &d, std::map<std::array<int, 3>, uint32_t> *vcache,
                              const std::vector<mat4> *joints)
{
    const tinygltf::Primitive &pr = m_.meshes[gm].primitives[p];
    int mode = pr.mode < 0 ? TINYGLTF_MODE_TRIANGLES : pr.mode;
    if (mode < TINYGLTF_MODE_TRIANGLES) {
        ++skipped_modes_[mode_name(mode)];
        return;
    }
    if (mode > TINYGLTF_MODE_TRIANGLE_FAN)
        fail("mesh %d primitive %d: unknown mode %d", gm, p, mode);
    auto attr = [&](const char *name) {
        auto it = pr.attributes.find(name);
        return it == pr.attributes.end() ? -1 : it->second;
    };
    int pa = attr("POSITION"), na = attr("NORMAL"), ta = attr("TEXCOORD_0");
    if (pa < 0)
        fail("mesh %d primitive %d has no POSITION attribute", gm, p);
    if (!pr.targets.empty() && !warned_morph_ && !d.deform) {
        warn("morph targets ignored (the base shape is used)");
        warned_morph_ = true;
    }
    char what[96];
    std::snprintf(what, sizeof what, "mesh %d primitive %d POSITION", gm, p);
    size_t nv = accessor(pa, what).count;

    uint32_t base;
    std::array<int, 3> vkey = {pa, na, ta};
    auto vit = vcache ? vcache->find(vkey) : std::map<std::array<int, 3>, uint32_t>::iterator();
    if (vcache && vit != vcache->end()) {
        base = vit->second;
    } else {
        base = (uint32_t)(d.pos.size() / 3);
        if (d.pos.size() / 3 + nv > 0xFFFFFFF0u)
            fail("mesh %d: too many vertices", gm);
        std::vector<float> pos, nrm, uv;
        read_floats(pa, what, TINYGLTF_TYPE_VEC3, pos);
        if (na >= 0) {
            std::snprintf(what, sizeof what, "mesh %d primitive %d NORMAL", gm, p);
            read_floats(na, what, TINYGLTF_TYPE_VEC3, nrm);
            if (nrm.size() != pos.size())
                fail("mesh %d primitive %d: NORMAL count differs from POSITION count", gm, p);
        }
        if (ta >= 0) {
            std::snprintf(what, sizeof what, "mesh %d primitive %d TEXCOORD_0", gm, p);
            read_floats(ta, what, TINYGLTF_TYPE_VEC2, uv);
            if (uv.size() / 2 != nv)
                fail("mesh %d primitive %d: TEXCOORD_0 count differs from POSITION count", gm, p);
        }
        if (d.deform)
            keep_deform(gm, p, nv, pos, nrm, d, joints ? joints->size() : 0);
        if (joints) {
            // vertex = sum_j w_j * J_j * v over every JOINTS_n/WEIGHTS_n set
            std::vector<double> blend(nv * 12, 0.0); // column-major 3x4 per vertex
            std::vector<double> jv, wv;
            for (int set = 0; read_skin_set(gm, p, set, nv, joints->size(), jv, wv); ++set)
                for (size_t v = 0; v < nv; ++v)
                    for (int k = 0; k < 4; ++k) {
                        double w = wv[v * 4 + k];
                        if (w == 0.0)
                            continue;
                        const mat4 &J = (*joints)[(size_t)jv[v * 4 + k]];
                        for (int e = 0; e < 12; ++e)
                            blend[v * 12 + e] += w * J[e + e / 3]; // skip row 3 of each column
                    }
            for (size_t v = 0; v < nv; ++v) {
                mat4 M{};
                for (int c = 0; c < 4; ++c)
                    for (int r = 0; r < 3; ++r)
                        M[c * 4 + r] = blend[v * 12 + c * 3 + r];
                M[15] = 1.0;
                double q[3] = {pos[3 * v], pos[3 * v + 1], pos[3 * v + 2]};
                for (int r = 0; r < 3; ++r)
                    pos[3 * v + r] = (float)(M[r] * q[0] + M[4 + r] * q[1] + M[8 + r] * q[2] + M[12 + r]);
                double N[9];
                if (!nrm.empty()) {
                    double n[3] = {nrm[3 * v], nrm[3 * v + 1], nrm[3 * v + 2]}, o[3];
                    if (normal_matrix(M, N)) {
                        for (int r = 0; r < 3; ++r)
                            o[r] = N[r] * n[0] + N[3 + r] * n[1] + N[6 + r] * n[2];
                        double l = std::sqrt(o[0] * o[0] + o[1] * o[1] + o[2] * o[2]);
                        for (int r = 0; r < 3; ++r)
                            nrm[3 * v + r] = l > 0 ? (float)(o[r] / l) : 0.0f;
                    } else {
                        nrm[3 * v] = nrm[3 * v + 1] = nrm[3 * v + 2] = 0.0f;
                    }
                }
            }
        }
        for (size_t v = 0; v < nv; ++v)
            if (!std::isfinite(pos[3 * v]) || !std::isfinite(pos[3 * v + 1]) || !std::isfinite(pos[3 * v + 2]))
                ++nonfinite_vertices_;
        // normals / texcoords for earlier vertices that had none are zero: "not given"
        if (!nrm.empty() && !d.has_nrm) {
            d.nrm.assign(d.pos.size(), 0.0f);
            d.has_nrm = true;
        }
        if (!uv.empty() && !d.has_uv) {
            d.uv.assign(d.pos.size() / 3 * 2, 0.0f);
            d.has_uv = true;
        }
        d.pos.insert(d.pos.end(), pos.begin(), pos.end());
        if (d.has_nrm) {
            if (nrm.empty())
                d.nrm.resize(d.pos.size(), 0.0f);
            else
                d.nrm.insert(d.nrm.end(), nrm.begin(), nrm.end());
        }
        if (d.has_uv) {
            if (uv.empty())
                d.uv.resize(d.pos.size() / 3 * 2, 0.0f);
            else
                d.uv.insert(d.uv.end(), uv.begin(), uv.end());
        }
        if (vcache)
            (*vcache)[vkey] = base;
    }

    std::vector<uint32_t> ix;
    if (pr.indices >= 0) {
        std::snprintf(what, sizeof what, "mesh %d primitive %d indices", gm, p);
        const tinygltf::Accessor &ia = accessor(pr.indices, what);
        if (ia.type != TINYGLTF_TYPE_SCALAR ||
            (ia.componentType != TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE &&
             ia.componentType != TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT &&
             ia.componentType != TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT))
            fail("%s: accessor %d must be SCALAR u8/u16/u32", what, pr.indices);
        std::vector<double> dv;
        read_accessor(pr.indices, what, TINYGLTF_TYPE_SCALAR, dv);
        ix.resize(dv.size());
        for (size_t k = 0; k < dv.size(); ++k) {
            if (!(dv[k] < (double)nv))
                fail("mesh %d%s%s%s primitive %d: index %.0f at position %zu of indices accessor %d out of range "
                     "(POSITION accessor %d has %zu vertices)",
                     gm, m_.meshes[gm].name.empty() ? "" : " \"", m_.meshes[gm].name.c_str(),
                     m_.meshes[gm].name.empty() ? "" : "\"", p, dv[k], k, pr.indices, pa, nv);
            ix[k] = (uint32_t)dv[k];
        }
    } else {
        ix.resize(nv);
        for (size_t k = 0; k < nv; ++k)
            ix[k] = (uint32_t)k;
    }
    auto tri = [&](uint32_t a, uint32_t b, uint32_t c) {
        d.idx.push_back(base + a);
        d.idx.push_back(base + b);
        d.idx.push_back(base + c);
        d.sub.push_back((uint32_t)p);
    };
    size_t n = ix.size();
    if (mode == TINYGLTF_MODE_TRIANGLES) {
        for (size_t k = 0; k + 2 < n; k += 3)
            tri(ix[k], ix[k + 1], ix[k + 2]);
    } else if (mode == TINYGLTF_MODE_TRIANGLE_STRIP) { // glTF: {v_i, v_{i+(1+i%2)}, v_{i+(2-i%2)}}
        for (size_t k = 0; k + 2 < n; ++k)
            tri(ix[k], ix[k + 1 + k % 2], ix[k + 2 - k % 2]);
    } else { // fan: {v_{i+1}, v_{i+2}, v_0}
        for (size_t k = 0; k + 2 < n; ++k)
            tri(ix[k + 1], ix[k + 2], ix[0]);
    }
}

// Moves the data into a new rt_mesh; an empty result is not stored (-1).
int64_t Loader::store_mesh(MeshData &d, const std::string &name)
{
    if (d.sub.empty())
        return -1;
    rt_mesh *o = rt_scene_add_mesh(s_);
    if (!o)
        throw std::bad_alloc();
    o->name = dup_c(name);
    o->num_vertices = (uint32_t)(d.pos.size() / 3);
    o->num_tris = (uint32_t)d.sub.size();
    o->positions = copy_c(d.pos);
    o->normals = d.has_nrm ? copy_c(d.nrm) : nullptr;
    o->texcoords = d.has_uv ? copy_c(d.uv) : nullptr;
    o->indices = copy_c(d.idx);
    o->tri_submesh = copy_c(d.sub);
    return (int64_t)s_->num_meshes - 1;
}

int64_t Loader::rigid_mesh(int gm)
{
    const tinygltf::Mesh &mesh = m_.meshes[gm];
    std::vector<int> key;
    for (const tinygltf::Primitive &pr : mesh.primitives) {
        auto it = pr.attributes.find("POSITION");
        key.push_back(it == pr.attributes.end() ? -1 : it->second);
        key.push_back(pr.indices);
        key.push_back(pr.mode < 0 ? TINYGLTF_MODE_TRIANGLES : pr.mode);
    }
    auto it = mesh_by_key_.find(key);
    if (it != mesh_by_key_.end())
        return it->second == UINT32_MAX ? -1 : (int64_t)it->second;
    MeshData d;
    std::map<std::array<int, 3>, uint32_t> vcache;
    for (size_t p = 0; p < mesh.primitives.size(); ++p)
        append_primitive(gm, (int)p, d, &vcache, nullptr);
    int64_t id = store_mesh(d, mesh.name.empty() ? "mesh " + std::to_string(gm) : mesh.name);
    if (id >= 0)
        s_->meshes[id].num_submeshes = (uint32_t)mesh.primitives.size();
    mesh_by_key_[key] = id < 0 ? UINT32_MAX : (uint32_t)id;
    return id;
}

// A deformed mesh's unposed data for primitive p (nv vertices, its POSITION and NORMAL as read):
// every JOINTS_n/WEIGHTS_n set (JOINTS values checked against the skin's joints where the weight
// is not zero, zero weights keep joint 0), and every morph target's POSITION deltas.
void Loader::keep_deform(int gm, int p, size_t nv, const std::vector<float> &pos, const std::vector<float> &nrm,
                         MeshData &d, size_t num_joints)
{
    const tinygltf::Primitive &pr = m_.meshes[gm].primitives[p];
    const size_t before = d.base_pos.size() / 3;
    char what[96];
    d.base_pos.insert(d.base_pos.end(), pos.begin(), pos.end());
    if (nrm.empty())
        d.base_nrm.resize(d.base_pos.size(), 0.0f);
    else
        d.base_nrm.insert(d.base_nrm.end(), nrm.begin(), nrm.end());
    if (p == 0) {
        d.deltas.assign(pr.targets.size(), std::vector<float>());
        d.ndeltas.assign(pr.targets.size(), std::vector<float>());
    } else if (pr.targets.size() != d.deltas.size()) {
        fail("mesh %d primitive %d: %zu morph targets, primitive 0 has %zu", gm, p, pr.targets.size(), d.deltas.size());
    }
    // POSITION and NORMAL deltas (TANGENT is not read: no tangent is used, normal maps are ignored)
    for (size_t t = 0; t < pr.targets.size(); ++t)
        for (int k = 0; k < 2; ++k) {
            const char *key = k == 0 ? "POSITION" : "NORMAL";
            std::vector<float> &dt = k == 0 ? d.deltas[t] : d.ndeltas[t];
            auto it = pr.targets[t].find(key);
            if (it == pr.targets[t].end()) {
                dt.resize(3 * (before + nv), 0.0f);
                continue;
            }
            std::snprintf(what, sizeof what, "mesh %d primitive %d target %zu %s", gm, p, t, key);
            std::vector<float> v;
            read_floats(it->second, what, TINYGLTF_TYPE_VEC3, v);
            if (v.size() != 3 * nv)
                fail("%s: %zu deltas for %zu vertices", what, v.size() / 3, nv);
            for (float x : v)
                if (!std::isfinite(x))
                    fail("%s: a delta is not finite", what);
            dt.insert(dt.end(), v.begin(), v.end());
            d.has_ndelta |= k == 1;
        }
    if (!num_joints)
        return;
    size_t set = 0;
    std::vector<double> jv, wv;
    for (; read_skin_set(gm, p, (int)set, nv, num_joints, jv, wv); ++set) {
        if (set == d.jnt.size()) { // a set earlier primitives lacked: zero weights for their vertices
            d.jnt.emplace_back(4 * before, 0u);
            d.jwt.emplace_back(4 * before, 0.0f);
        }
        for (size_t k = 0; k < 4 * nv; ++k) {
            d.jnt[set].push_back(wv[k] != 0.0 ? (uint32_t)jv[k] : 0u);
            d.jwt[set].push_back((float)wv[k]);
        }
    }
    for (; set < d.jnt.size(); ++set) { // sets this primitive lacks
        d.jnt[set].resize(4 * (before + nv), 0u);
        d.jwt[set].resize(4 * (before + nv), 0.0f);
    }
}

// JOINTS_set / WEIGHTS_set of primitive p as doubles (4 per vertex), checked where they are used:
// joints unsigned byte or short, both nv VEC4s, weights finite, a joint with a non-zero weight
// below num_joints. false when the primitive has no such set.
bool Loader::read_skin_set(int gm, int p, int set, size_t nv, size_t num_joints, std::vector<double> &jv,
                           std::vector<double> &wv)
{
    const tinygltf::Primitive &pr = m_.meshes[gm].primitives[p];
    const std::string js = "JOINTS_" + std::to_string(set), ws = "WEIGHTS_" + std::to_string(set);
    auto ji = pr.attributes.find(js), wi = pr.attributes.find(ws);
    if (ji == pr.attributes.end() || wi == pr.attributes.end())
        return false;
    char what[96];
    std::snprintf(what, sizeof what, "mesh %d primitive %d %s", gm, p, js.c_str());
    const tinygltf::Accessor &jacc = accessor(ji->second, what);
    if (jacc.componentType != TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE &&
        jacc.componentType != TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT)
        fail("%s: accessor %d must be unsigned byte or short", what, ji->second);
    read_accessor(ji->second, what, TINYGLTF_TYPE_VEC4, jv);
    std::snprintf(what, sizeof what, "mesh %d primitive %d %s", gm, p, ws.c_str());
    read_accessor(wi->second, what, TINYGLTF_TYPE_VEC4, wv);
    if (jv.size() != nv * 4 || wv.size() != nv * 4)
        fail("mesh %d primitive %d: %s/%s count differs from POSITION count", gm, p, js.c_str(), ws.c_str());
    for (size_t k = 0; k < 4 * nv; ++k) {
        if (!std::isfinite(wv[k]))
            fail("mesh %d primitive %d %s: weight %zu is not finite", gm, p, ws.c_str(), k);
        if (wv[k] != 0.0 && !(jv[k] < (double)num_joints))
            fail("mesh %d primitive %d: joint %.0f out of range (%zu joints)", gm, p, jv[k], num_joints);
    }
    return true;
}

// The skin's joints and inverse bind matrices, kept once per skin a placed mesh uses.
void Loader::keep_skin(int skin)
{
    rt_skin &o = s_->skins[skin];
    if (o.joints)
        return;
    const tinygltf::Skin &sk = m_.skins[skin];
    if (sk.joints.empty())
        fail("skin %d has no joints", skin);
    std::vector<double> ibm;
    if (sk.inverseBindMatrices >= 0) {
        read_accessor(sk.inverseBindMatrices, "skin inverseBindMatrices", TINYGLTF_TYPE_MAT4, ibm);
        if (ibm.size() < sk.joints.size() * 16)
            fail("skin %d: fewer inverseBindMatrices than joints", skin);
        for (size_t k = 0; k < sk.joints.size() * 16; ++k)
            if (!std::isfinite(ibm[k]))
                fail("skin %d: inverseBindMatrices value %zu is not finite", skin, k);
    }
    std::vector<int32_t> jn(sk.joints.size());
    std::vector<double> ib(16 * sk.joints.size());
    for (size_t j = 0; j < sk.joints.size(); ++j) {
        if (sk.joints[j] < 0 || (size_t)sk.joints[j] >= m_.nodes.size())
            fail("skin %d: joint node %d out of range", skin, sk.joints[j]);
        jn[j] = sk.joints[j];
        mat4 b = mat_identity();
        for (int k = 0; k < 16 && !ibm.empty(); ++k)
            b[k] = ibm[j * 16 + k];
        std::copy(b.begin(), b.end(), ib.begin() + 16 * j);
    }
    o.inverse_bind = copy_c(ib);
    o.joints = copy_c(jn);
    o.num_joints = (uint32_t)jn.size();
}

// A mesh of its own for one skinned or morphed node, with its unposed data (rt_deform). Without
// posing it reads as before: a skin at its rest pose, J_j = world(joint_j) * inverseBindMatrix_j
// (the node's own transform ignored), morph targets not applied.
int64_t Loader::deformed_mesh(int gm, int node, bool skinned)
{
    const int skin = skinned ? m_.nodes[node].skin : -1;
    std::vector<mat4> joints;
    if (skinned) {
        keep_skin(skin);
        const rt_skin &sk = s_->skins[skin];
        joints.resize(sk.num_joints);
        for (size_t j = 0; j < sk.num_joints; ++j) {
            mat4 b;
            std::copy(sk.inverse_bind + 16 * j, sk.inverse_bind + 16 * (j + 1), b.begin());
            joints[j] = mat_mul(world(sk.joints[j]), b);
        }
    }
    const tinygltf::Mesh &mesh = m_.meshes[gm];
    MeshData d;
    d.deform = true;
    for (size_t p = 0; p < mesh.primitives.size(); ++p)
        append_primitive(gm, (int)p, d, nullptr, skinned ? &joints : nullptr);
    std::string name = (mesh.name.empty() ? "mesh " + std::to_string(gm) : mesh.name) +
                       (skinned ? " (skin " + std::to_string(skin) + ", node " : " (morphed, node ") +
                       std::to_string(node) + ")";
    const std::vector<double> &w = m_.nodes[node].weights.empty() ? mesh.weights : m_.nodes[node].weights;
    if (!w.empty() && w.size() != d.deltas.size())
        fail("node %d: %zu morph weights for %zu targets", node, w.size(), d.deltas.size());
    for (double x : w)
        if (!std::isfinite(x))
            fail("node %d: a morph weight is not finite", node);
    int64_t id = store_mesh(d, name);
    if (id < 0)
        return id;
    rt_mesh &o = s_->meshes[id];
    o.num_submeshes = (uint32_t)mesh.primitives.size();
    rt_deform *df = static_cast<rt_deform *>(std::calloc(1, sizeof(rt_deform)));
    if (!df)
        throw std::bad_alloc();
    o.deform = df;
    df->skin = skin;
    df->node = node;
    df->base_positions = copy_c(d.base_pos);
    df->base_normals = d.has_nrm ? copy_c(d.base_nrm) : nullptr;
    df->num_targets = (uint32_t)d.deltas.size();
    std::vector<float> deltas;
    for (const std::vector<float> &dt : d.deltas)
        deltas.insert(deltas.end(), dt.begin(), dt.end());
    std::vector<double> wt(d.deltas.size(), 0.0);
    std::copy(w.begin(), w.end(), wt.begin());
    df->target_deltas = deltas.empty() ? nullptr : copy_c(deltas);
    if (d.has_ndelta && d.has_nrm) { // normal deltas need normals to move
        std::vector<float> nd;
        for (const std::vector<float> &dt : d.ndeltas)
            nd.insert(nd.end(), dt.begin(), dt.end());
        df->target_normal_deltas = copy_c(nd);
    }
    df->weights = wt.empty() ? nullptr : copy_c(wt);
    df->num_sets = (uint32_t)d.jnt.size();
    std::vector<uint32_t> jn;
    std::vector<float> jw;
    for (size_t k = 0; k < d.jnt.size(); ++k) {
        jn.insert(jn.end(), d.jnt[k].begin(), d.jnt[k].end());
        jw.insert(jw.end(), d.jwt[k].begin(), d.jwt[k].end());
    }
    df->joints = jn.empty() ? nullptr : copy_c(jn);
    df->joint_weights = jw.empty() ? nullptr : copy_c(jw);
    return id;
}

void Loader::add_instance(int64_t mesh, int gm, int node, const mat4 &w, const mat4 &local, bool skinned)
{
    if (mesh < 0) {
        ++empty_instances_;
        return;
    }
    double m34[12];
    mat_to_3x4(w, m34);
    rt_instance tmp;
    std::memset(&tmp, 0, sizeof tmp);
    if (!rt_instance_set_transform(&tmp, m34)) {
        ++singular_instances_;
        return;
    }
    tmp.mesh = (uint32_t)mesh;
    tmp.material_offset = material_offset(gm);
    tmp.node = node;
    tmp.skinned = skinned ? 1 : 0;
    mat_to_3x4(local, tmp.local);
    rt_instance *o = rt_scene_add_instance(s_);
    if (!o)
        throw std::bad_alloc();
    *o = tmp;
}

// Every glTF camera is kept by index (--camera K), placed by the first node that refers to it in
// depth-first order; the first camera node visited is the scene's camera, as before.
void Loader::take_camera(int node)
{
    int idx = m_.nodes[node].camera;
    rt_camera &cam = s_->cameras[idx];
    bool first = !camera_done_;
    camera_done_ = true;
    if (cam.node >= 0)
        return;
    cam.node = node;
    const tinygltf::Camera &c = m_.cameras[idx];
    if (c.type != "perspective") {
        cam.problem = "not a perspective camera (only perspective cameras are supported)";
        if (first)
            warn("first camera (node %d) is %s; only perspective cameras are supported, default camera used", node, c.type.c_str());
        return;
    }
    const mat4 &w = world(node);
    double f[3] = {-w[8], -w[9], -w[10]}, u[3] = {w[4], w[5], w[6]};
    double fl = std::sqrt(f[0] * f[0] + f[1] * f[1] + f[2] * f[2]);
    if (!(fl > 0) || !std::isfinite(fl) || !(c.perspective.yfov > 0 && c.perspective.yfov < 3.14159)) {
        cam.problem = "a degenerate transform or yfov";
        if (first)
            warn("camera node %d has a degenerate transform or yfov; default camera used", node);
        return;
    }
    for (int k = 0; k < 3; ++k)
        f[k] /= fl;
    double d = u[0] * f[0] + u[1] * f[1] + u[2] * f[2];
    for (int k = 0; k < 3; ++k)
        u[k] -= d * f[k];
    double ul = std::sqrt(u[0] * u[0] + u[1] * u[1] + u[2] * u[2]);
    if (!(ul > 0)) {
        cam.problem = "a degenerate up vector";
        if (first)
            warn("camera node %d has a degenerate up vector; default camera used", node);
        return;
    }
    for (int k = 0; k < 3; ++k) {
        cam.position[k] = w[12 + k];
        cam.forward[k] = f[k];
        cam.up[k] = u[k] / ul;
    }
    cam.yfov = c.perspective.yfov;
    cam.aspect = c.perspective.aspectRatio > 0 ? c.perspective.aspectRatio : 0.0;
    cam.znear = c.perspective.znear > 0 ? c.perspective.znear : 1e-3;
    cam.from_file = 1;
    cam.problem = nullptr;
    if (first)
        s_->camera = cam;
}

// Depth-first, children in order, with an explicit stack (deep hierarchies cannot overflow it).
void Loader::visit(int root)
{
    std::vector<int> stack(1, root);
    while (!stack.empty()) {
        int n = stack.back();
        stack.pop_back();
        const tinygltf::Node &nd = m_.nodes[n];
        if (nd.camera >= 0)
            take_camera(n);
        if (nd.mesh >= 0) {
            auto gi = nd.extensions.find("EXT_mesh_gpu_instancing");
            bool skinned = false, morphed = false;
            for (const tinygltf::Primitive &pr : m_.meshes[nd.mesh].primitives)
                morphed |= !pr.targets.empty();
            if (nd.skin >= 0) {
                for (const tinygltf::Primitive &pr : m_.meshes[nd.mesh].primitives)
                    skinned |= pr.attributes.count("JOINTS_0") && pr.attributes.count("WEIGHTS_0");
                if (!skinned && !warned_skin_) {
                    warn("node %d has a skin but its mesh has no JOINTS_0/WEIGHTS_0; placed rigidly", n);
                    warned_skin_ = true;
                }
            }
            if (gi != nd.extensions.end() && gi->second.Has("attributes")) {
                const tinygltf::Value &at = gi->second.Get("attributes");
                std::vector<double> t, r, s;
                size_t count = 0;
                auto get = [&](const char *name, int type, std::vector<double> &out) {
                    if (!at.Has(name) || !at.Get(name).IsNumber())
                        return;
                    char what[96];
                    std::snprintf(what, sizeof what, "node %d EXT_mesh_gpu_instancing %s", n, name);
                    read_accessor(at.Get(name).GetNumberAsInt(), what, type, out);
                    size_t c = out.size() / (type == TINYGLTF_TYPE_VEC4 ? 4 : 3);
                    if (count && c != count)
                        fail("node %d: EXT_mesh_gpu_instancing attribute counts differ", n);
                    count = c;
                };
                get("TRANSLATION", TINYGLTF_TYPE_VEC3, t);
                get("ROTATION", TINYGLTF_TYPE_VEC4, r);
                get("SCALE", TINYGLTF_TYPE_VEC3, s);
                int64_t mesh = rigid_mesh(nd.mesh);
                const mat4 w = world(n);
                for (size_t i = 0; i < count; ++i) {
                    double tt[3] = {0, 0, 0}, rr[4] = {0, 0, 0, 1}, ss[3] = {1, 1, 1};
                    for (int k = 0; k < 3 && !t.empty(); ++k)
                        tt[k] = t[3 * i + k];
                    for (int k = 0; k < 4 && !r.empty(); ++k)
                        rr[k] = r[4 * i + k];
                    for (int k = 0; k < 3 && !s.empty(); ++k)
                        ss[k] = s[3 * i + k];
                    const mat4 local = mat_trs(tt, rr, ss);
                    add_instance(mesh, nd.mesh, n, mat_mul(w, local), local, false);
                }
            } else if (skinned) {
                add_instance(deformed_mesh(nd.mesh, n, true), nd.mesh, n, mat_identity(), mat_identity(), true);
            } else if (morphed) {
                add_instance(deformed_mesh(nd.mesh, n, false), nd.mesh, n, world(n), mat_identity(), false);
            } else {
                add_instance(rigid_mesh(nd.mesh), nd.mesh, n, world(n), mat_identity(), false);
            }
        }
        for (size_t k = nd.children.size(); k-- > 0;)
            stack.push_back(nd.children[k]);
    }
}

void Loader::convert_animations()
{
    if (m_.animations.empty())
        return;
    s_->animations = static_cast<rt_animation *>(std::calloc(m_.animations.size(), sizeof(rt_animation)));
    if (!s_->animations)
        throw std::bad_alloc();
    for (size_t a = 0; a < m_.animations.size(); ++a) {
        const tinygltf::Animation &an = m_.animations[a];
        rt_animation &o = s_->animations[a];
        s_->num_animations = (uint32_t)a + 1;
        o.name = dup_c(an.name);
        o.channels = static_cast<rt_anim_channel *>(std::calloc(an.channels.size() + 1, sizeof(rt_anim_channel)));
        if (!o.channels)
            throw std::bad_alloc();
        for (size_t c = 0; c < an.channels.size(); ++c) {
            const tinygltf::AnimationChannel &ch = an.channels[c];
            int path = ch.target_path == "translation" ? 0
                       : ch.target_path == "rotation"  ? 1
                       : ch.target_path == "scale"     ? 2
                       : ch.target_path == "weights"   ? 3
                                                       : -1;
            if (ch.target_node < 0 || path < 0)
                continue; // not a node TRS/weights channel (e.g. KHR_animation_pointer)
            if ((size_t)ch.target_node >= m_.nodes.size())
                fail("animation %zu channel %zu: node %d out of range", a, c, ch.target_node);
            if (ch.sampler < 0 || (size_t)ch.sampler >= an.samplers.size())
                fail("animation %zu channel %zu: sampler %d out of range", a, c, ch.sampler);
            const tinygltf::AnimationSampler &sm = an.samplers[ch.sampler];
            char what[96];
            std::snprintf(what, sizeof what, "animation %zu sampler %d input", a, ch.sampler);
            std::vector<float> times, values;
            read_floats(sm.input, what, TINYGLTF_TYPE_SCALAR, times);
            std::snprintf(what, sizeof what, "animation %zu sampler %d output", a, ch.sampler);
            read_floats(sm.output, what, -1, values);
            if (times.empty() || values.size() % times.size() != 0)
                fail("animation %zu sampler %d: %zu output values do not divide into %zu keys", a, ch.sampler,
                     values.size(), times.size());
            rt_anim_channel &oc = o.channels[o.num_channels++];
            oc.node = ch.target_node;
            oc.path = path;
            oc.interpolation = sm.interpolation == "STEP"          ? 1
                               : sm.interpolation == "CUBICSPLINE" ? 2
                               : sm.interpolation == "LINEAR" || sm.interpolation.empty() ? 0
                                                                   : -1;
            oc.value_width = (uint32_t)tinygltf::GetNumComponentsInType((uint32_t)m_.accessors[sm.output].type);
            oc.num_keys = (uint32_t)times.size();
            oc.components = (uint32_t)(values.size() / times.size());
            oc.times = copy_c(times);
            oc.values = copy_c(values);
        }
    }
}

void Loader::report_warnings()
{
    for (const auto &kv : skipped_modes_)
        warn("%zu %s primitive(s) skipped (only triangles are traced)", kv.second, kv.first.c_str());
    if (has_normal_occ_)
        warn("normal and occlusion textures ignored");
    if (has_alpha_)
        warn("alpha MASK/BLEND treated as opaque");
    if (nonfinite_vertices_)
        warn("%zu vertices with non-finite positions (their triangles are left out of the BVH)",
                nonfinite_vertices_);
    if (singular_instances_)
        warn("%zu instance(s) with a singular transform skipped", singular_instances_);
}

void Loader::run()
{
    check_file();
    build_tree();
    convert_nodes();
    convert_materials();
    mat_offset_.assign(m_.meshes.size(), -1);

    std::vector<int> roots;
    if (!m_.scenes.empty() && m_.defaultScene >= 0 && (size_t)m_.defaultScene >= m_.scenes.size())
        fail("scene %d out of range (%zu scenes)", m_.defaultScene, m_.scenes.size());
    if (!m_.scenes.empty()) {
        roots = m_.scenes[m_.defaultScene >= 0 ? m_.defaultScene : 0].nodes;
        for (int r : roots)
            if (r < 0 || (size_t)r >= m_.nodes.size())
                fail("scene node %d out of range (%zu nodes)", r, m_.nodes.size());
    } else {
        warn("no scenes; using all root nodes");
        for (size_t i = 0; i < m_.nodes.size(); ++i)
            if (parent_[i] < 0)
                roots.push_back((int)i);
    }
    if (!m_.cameras.empty()) {
        s_->cameras = static_cast<rt_camera *>(std::calloc(m_.cameras.size(), sizeof(rt_camera)));
        if (!s_->cameras)
            throw std::bad_alloc();
        s_->num_cameras = (uint32_t)m_.cameras.size();
        for (uint32_t i = 0; i < s_->num_cameras; ++i) {
            s_->cameras[i].node = -1;
            s_->cameras[i].problem = "not placed by any node of the scene";
        }
    }
    if (!m_.skins.empty()) {
        s_->skins = static_cast<rt_skin *>(std::calloc(m_.skins.size(), sizeof(rt_skin)));
        if (!s_->skins)
            throw std::bad_alloc();
        s_->num_skins = (uint32_t)m_.skins.size();
    }
    for (int r : roots)
        visit(r);
    convert_animations();
    report_warnings();
    if (!warnings_.empty())
        rt_warn("%s: %s", path_, warnings_.c_str());
    if (!s_->camera.from_file)
        rt_scene_default_camera(s_);
}

// The GLB header, checked before tinygltf so a glTF 1.0 binary or a truncated file gets a precise
// message. Returns 1 for GLB, 0 for JSON (anything else), -1 after rt_fail.
int sniff_glb(const char *path)
{
    FILE *f = std::fopen(path, "rb");
    if (!f) {
        rt_fail(RT_ERR_INPUT, "%s: cannot open", path);
        return -1;
    }
    unsigned char h[12];
    size_t got = std::fread(h, 1, sizeof h, f);
    std::fseek(f, 0, SEEK_END);
    long size = std::ftell(f);
    std::fclose(f);
    size_t n = std::strlen(path);
    bool named_glb = n >= 4 && path[n - 4] == '.' && (path[n - 3] | 32) == 'g' && (path[n - 2] | 32) == 'l' &&
                     (path[n - 1] | 32) == 'b';
    if (got < 4 || std::memcmp(h, "glTF", 4) != 0) {
        if (named_glb && got >= 1 && h[0] != '{' && h[0] != ' ' && h[0] != '\n' && h[0] != '\t' && h[0] != '\r') {
            rt_fail(RT_ERR_INPUT, "%s: not a GLB file (the magic is not 'glTF')", path);
            return -1;
        }
        return 0;
    }
    if (got < 12) {
        rt_fail(RT_ERR_INPUT, "%s: truncated GLB header (%zu bytes)", path, got);
        return -1;
    }
    uint32_t version = h[4] | h[5] << 8 | h[6] << 16 | (uint32_t)h[7] << 24;
    uint32_t length = h[8] | h[9] << 8 | h[10] << 16 | (uint32_t)h[11] << 24;
    if (version != 2) {
        rt_fail(RT_ERR_INPUT, "%s: unsupported glTF version %u.0 (binary glTF %u; only 2.x is supported)", path,
                version, version);
        return -1;
    }
    if (size >= 0 && (uint64_t)length > (uint64_t)size) {
        rt_fail(RT_ERR_INPUT, "%s: truncated GLB: the header declares %u bytes, the file has %ld", path, length, size);
        return -1;
    }
    return 1;
}

} // namespace

extern "C" rt_status rt_gltf_load(const char *path, rt_scene *scene)
{
    try {
        int glb = sniff_glb(path); // by content, not by name: a .gltf may hold GLB and vice versa
        if (glb < 0)
            return rt_last_status();
        tinygltf::Model model;
        tinygltf::TinyGLTF loader;
        std::string err, warn;
        bool ok = glb ? loader.LoadBinaryFromFile(&model, &err, &warn, path)
                      : loader.LoadASCIIFromFile(&model, &err, &warn, path);
        if (!ok)
            return rt_fail(RT_ERR_INPUT, "%s: %s", path, err.empty() ? "tinygltf failed to load the file" : one_line(err).c_str());
        Loader ld(path, model, scene);
        if (!warn.empty())
            ld.warn("%s", warn.c_str());
        ld.run();
        return RT_OK;
    } catch (const load_failed &) {
        return rt_last_status();
    } catch (const std::bad_alloc &) {
        return rt_fail(RT_ERR_RUNTIME, "%s: out of memory", path);
    } catch (const std::exception &e) {
        return rt_fail(RT_ERR_INPUT, "%s: %s", path, e.what());
    }
}
