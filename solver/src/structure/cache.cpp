// Influence-matrix cache files (cache.hpp).
#include "structure/cache.hpp"

#include "egm/gear.hpp"

#include <unistd.h>

#include <atomic>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <sstream>

namespace egm::structure_cache {

namespace {

constexpr char kMagic[8] = {'E', 'G', 'M', 'I', 'N', 'F', 'L', '\n'};
constexpr std::uint32_t kEndianMark = 0x01020304u;
// Changes whenever the FE model changes what it computes (mesh, element,
// supports, panels), so matrices of an older model are not reused: bump it
// by hand with every such change (r1 held the open LP half y > 0, r2 y >= 0).
constexpr const char* kModelRevision = "hex8-incompatible-modes/buffer-layer-mesh/closed-lp-support/r2";

std::string num(double v) {
  char b[40];
  std::snprintf(b, sizeof b, "%.17g", v);
  return b;
}

void options_key(std::ostringstream& k, const StructureOptions& o) {
  k << "|element_size_m=" << num(o.element_size_m) << "|layers=" << o.layers << "|panel_cells=" << o.panel_cells
    << "|layer_growth=" << num(o.layer_growth) << "|bushing_thermal_depth_m=" << num(o.bushing_thermal_depth_m)
    << "|gear_thermal_depth_m=" << num(o.gear_thermal_depth_m);
}

void material_key(std::ostringstream& k, const Material& m) {
  k << "E=" << num(m.youngs_modulus_pa) << ",nu=" << num(m.poisson_ratio) << ",alpha=" << num(m.thermal_expansion_per_k);
}

// Little byte writer / bounds-checked reader.
struct Writer {
  std::string b;
  void raw(const void* p, std::size_t n) { b.append(static_cast<const char*>(p), n); }
  template <class T> void put(T v) { raw(&v, sizeof v); }
  void str(const std::string& s) { put<std::uint64_t>(s.size()); raw(s.data(), s.size()); }
  void vec(const std::vector<double>& v) { put<std::uint64_t>(v.size()); raw(v.data(), v.size() * sizeof(double)); }
  void ivec(const std::vector<int>& v) { put<std::uint64_t>(v.size()); raw(v.data(), v.size() * sizeof(int)); }
  void mat(const Eigen::MatrixXd& m) {
    put<std::int64_t>(m.rows());
    put<std::int64_t>(m.cols());
    raw(m.data(), static_cast<std::size_t>(m.size()) * sizeof(double));
  }
  void grid(const PanelGrid& g) {
    put(g.origin_m.x); put(g.origin_m.y); put(g.panel_size_m);
    put<std::int32_t>(g.nx); put<std::int32_t>(g.ny);
    ivec(g.index);
    std::vector<double> c;
    for (Vec2 p : g.centre_m) { c.push_back(p.x); c.push_back(p.y); }
    vec(c);
    vec(g.area_m2);
  }
};

struct Reader {
  const char* p;
  std::size_t n, at = 0;
  bool ok = true;
  bool raw(void* out, std::size_t k) {
    if (!ok || k > n - at) return ok = false;
    if (k) std::memcpy(out, p + at, k);  // an empty vector's data() may be null (UB even for k = 0)
    at += k;
    return true;
  }
  template <class T> T get() { T v{}; raw(&v, sizeof v); return v; }
  bool count(std::uint64_t c, std::size_t elem) { return ok && c <= (n - at) / elem; }
  std::string str() {
    const auto c = get<std::uint64_t>();
    if (!count(c, 1)) { ok = false; return {}; }
    std::string s(p + at, c);
    at += c;
    return s;
  }
  std::vector<double> vec() {
    const auto c = get<std::uint64_t>();
    if (!count(c, sizeof(double))) { ok = false; return {}; }
    std::vector<double> v(c);
    raw(v.data(), c * sizeof(double));
    return v;
  }
  std::vector<int> ivec() {
    const auto c = get<std::uint64_t>();
    if (!count(c, sizeof(int))) { ok = false; return {}; }
    std::vector<int> v(c);
    raw(v.data(), c * sizeof(int));
    return v;
  }
  Eigen::MatrixXd mat() {
    const auto r = get<std::int64_t>(), c = get<std::int64_t>();
    if (!ok || r < 0 || c < 0 || (r > 0 && !count(static_cast<std::uint64_t>(c), sizeof(double) * r))) { ok = false; return {}; }
    Eigen::MatrixXd m(r, c);
    raw(m.data(), static_cast<std::size_t>(r * c) * sizeof(double));
    return m;
  }
  PanelGrid grid() {
    PanelGrid g;
    g.origin_m.x = get<double>(); g.origin_m.y = get<double>(); g.panel_size_m = get<double>();
    g.nx = get<std::int32_t>(); g.ny = get<std::int32_t>();
    g.index = ivec();
    const std::vector<double> c = vec();
    g.area_m2 = vec();
    if (!ok || g.nx < 0 || g.ny < 0 || g.index.size() != static_cast<std::size_t>(g.nx) * g.ny ||
        c.size() != 2 * g.area_m2.size()) { ok = false; return g; }
    for (std::size_t i = 0; i < g.area_m2.size(); ++i) g.centre_m.push_back({c[2 * i], c[2 * i + 1]});
    for (int id : g.index)
      if (id < -1 || id >= static_cast<int>(g.area_m2.size())) { ok = false; break; }
    if (ok) g.prepare_interpolation();  // derived data, not stored
    return g;
  }
};

}  // namespace

std::uint64_t fnv1a64(const void* data, std::size_t n, std::uint64_t h) {
  const auto* b = static_cast<const unsigned char*>(data);
  for (std::size_t i = 0; i < n; ++i) {
    h ^= b[i];
    h *= 1099511628211ull;
  }
  return h;
}

std::string bushing_key(const Design& d, const StructureOptions& o) {
  const GearPair pair(d.gears);
  std::ostringstream k;
  k << "egm influence cache|format=" << kFormatVersion << "|model=" << kModelRevision << "|kind=bushing";
  k << "|outline_m=";
  for (Vec2 p : d.bushing.outline_m.pts) k << num(p.x) << "," << num(p.y) << ";";
  k << "|thickness_m=" << num(d.bushing.thickness_m) << "|bore_radius_m=" << num(d.gears.bore_radius_m)
    << "|centre_distance_m=" << num(pair.centre_distance()) << "|rotation_sign=" << pair.rotation_sign()
    << "|constraint=" << d.bushing.constraint << "|materials=";
  for (const MaterialRegion& r : d.bushing.materials) {
    k << r.region << ":t=" << num(r.thickness_m) << ",";
    material_key(k, r.material);
    k << ";";
  }
  options_key(k, o);
  return k.str();
}

std::string gear_key(const Design& d, const StructureOptions& o) {
  const GearSpec& g = d.gears;
  std::ostringstream k;
  k << "egm influence cache|format=" << kFormatVersion << "|model=" << kModelRevision << "|kind=gear"
    << "|teeth=" << g.teeth << "|module_m=" << num(g.module_m) << "|pressure_angle_rad=" << num(g.pressure_angle_rad)
    << "|addendum=" << num(g.addendum_coeff) << "|dedendum=" << num(g.dedendum_coeff)
    << "|profile_shift=" << num(g.profile_shift) << "|face_width_m=" << num(g.face_width_m)
    << "|bore_radius_m=" << num(g.bore_radius_m) << "|material=";
  material_key(k, g.material);
  options_key(k, o);
  k << "|gear_cells_per_module=" << o.gear_cells_per_module;
  return k.str();
}

std::string file_for(const std::string& dir, const std::string& kind, const std::string& key) {
  if (dir.empty()) return "";
  char h[17];
  std::snprintf(h, sizeof h, "%016llx", static_cast<unsigned long long>(fnv1a64(key.data(), key.size())));
  return (std::filesystem::path(dir) / (kind + "-" + h + ".egminf")).string();
}

bool load(const std::string& file, const std::string& key, PanelGrid* face, PanelGrid* back, Eigen::MatrixXd* K_face,
          Eigen::MatrixXd* K_back, Eigen::MatrixXd* K_thermal, StructureSummary* s) {
  std::ifstream in(file, std::ios::binary);
  if (!in) return false;
  const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  if (bytes.size() < sizeof kMagic + 8 + 8) return false;
  std::uint64_t stored = 0;
  std::memcpy(&stored, bytes.data() + bytes.size() - 8, 8);
  if (fnv1a64(bytes.data(), bytes.size() - 8) != stored) return false;  // truncated or corrupted
  Reader r{bytes.data(), bytes.size() - 8};
  char magic[8];
  r.raw(magic, 8);
  if (!r.ok || std::memcmp(magic, kMagic, 8) != 0) return false;
  if (r.get<std::uint32_t>() != kEndianMark || r.get<std::uint32_t>() != kFormatVersion) return false;
  if (r.str() != key) return false;  // another design / options / model (hash collision or stale)
  PanelGrid f = r.grid(), b = r.grid();
  Eigen::MatrixXd kf = r.mat(), kb = r.mat(), kt = r.mat();
  StructureSummary sum;
  sum.nodes = r.get<std::int32_t>(); sum.elements = r.get<std::int32_t>(); sum.dofs = r.get<std::int32_t>();
  sum.face_panels = r.get<std::int32_t>(); sum.back_panels = r.get<std::int32_t>();
  sum.mesh_time_s = r.get<double>(); sum.factorization_time_s = r.get<double>();
  sum.influence_time_s = r.get<double>();
  sum.factor_nonzeros = r.get<double>(); sum.factor_memory_mb = r.get<double>();
  if (!r.ok || r.at != r.n) return false;
  if (kf.rows() != f.panels() || kf.cols() != f.panels() || kb.rows() != f.panels() || kb.cols() != b.panels() ||
      sum.face_panels != f.panels() || sum.back_panels != b.panels() || !kf.allFinite() || !kb.allFinite() ||
      kt.rows() != f.panels() || kt.cols() != f.panels() || !kt.allFinite())
    return false;
  *face = std::move(f);
  *back = std::move(b);
  *K_face = std::move(kf);
  *K_back = std::move(kb);
  *K_thermal = std::move(kt);
  sum.ok = true;
  *s = sum;
  return true;
}

bool save(const std::string& file, const std::string& key, const PanelGrid& face, const PanelGrid& back,
          const Eigen::MatrixXd& K_face, const Eigen::MatrixXd& K_back, const Eigen::MatrixXd& K_thermal,
          const StructureSummary& s, std::string* error) {
  Writer w;
  w.raw(kMagic, 8);
  w.put<std::uint32_t>(kEndianMark);
  w.put<std::uint32_t>(kFormatVersion);
  w.str(key);
  w.grid(face);
  w.grid(back);
  w.mat(K_face);
  w.mat(K_back);
  w.mat(K_thermal);
  w.put<std::int32_t>(s.nodes); w.put<std::int32_t>(s.elements); w.put<std::int32_t>(s.dofs);
  w.put<std::int32_t>(s.face_panels); w.put<std::int32_t>(s.back_panels);
  w.put(s.mesh_time_s); w.put(s.factorization_time_s); w.put(s.influence_time_s);
  w.put(s.factor_nonzeros); w.put(s.factor_memory_mb);
  w.put<std::uint64_t>(fnv1a64(w.b.data(), w.b.size()));
  try {
    const std::filesystem::path p(file);
    if (p.has_parent_path()) std::filesystem::create_directories(p.parent_path());
    static std::atomic<unsigned> counter{0};
    const std::string tmp = file + ".tmp." + std::to_string(::getpid()) + "." + std::to_string(counter++);
    {
      std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
      if (!out) { if (error) *error = "cannot write " + tmp; return false; }
      out.write(w.b.data(), static_cast<std::streamsize>(w.b.size()));
      if (!out.good()) { if (error) *error = "write failed: " + tmp; std::filesystem::remove(tmp); return false; }
    }
    std::filesystem::rename(tmp, p);
  } catch (const std::exception& e) {
    if (error) *error = e.what();
    return false;
  }
  return true;
}

}  // namespace egm::structure_cache
