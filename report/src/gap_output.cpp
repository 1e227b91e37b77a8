#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <limits>
#include <stdexcept>

#include "egm/image.hpp"
#include "egm/io.hpp"

namespace egm::io {

void write_gap_vtk(const std::string& path, const std::vector<const GapGrid*>& grids,
                   const std::vector<CellField>& fields) {
  std::ofstream out(path);
  if (!out) throw std::runtime_error("cannot write VTK file '" + path + "'");
  std::size_t ncell = 0;
  for (const GapGrid* g : grids) ncell += g->grid.cells();
  out << "# vtk DataFile Version 3.0\negmopt lateral gap\nASCII\nDATASET UNSTRUCTURED_GRID\n";
  out << "POINTS " << 4 * ncell << " double\n";
  for (const GapGrid* gg : grids) {
    const StructuredGrid& G = gg->grid;
    for (int j = 0; j < G.n_eta; ++j)
      for (int i = 0; i < G.n_xi(); ++i) {
        const double r0 = G.xi_faces[i], r1 = G.xi_faces[i + 1];
        const double ta = G.eta0 + j * G.d_eta(), tb = ta + G.d_eta();
        for (auto [r, t] : {std::pair{r0, ta}, std::pair{r1, ta}, std::pair{r1, tb}, std::pair{r0, tb}}) {
          const Vec2 p = gg->to_bushing({r * std::cos(t), r * std::sin(t)});
          out << p.x << ' ' << p.y << " 0\n";
        }
      }
  }
  out << "CELLS " << ncell << ' ' << 5 * ncell << '\n';
  for (std::size_t c = 0; c < ncell; ++c)
    out << "4 " << 4 * c << ' ' << 4 * c + 1 << ' ' << 4 * c + 2 << ' ' << 4 * c + 3 << '\n';
  out << "CELL_TYPES " << ncell << '\n';
  for (std::size_t c = 0; c < ncell; ++c) out << "9\n";
  out << "CELL_DATA " << ncell << "\nSCALARS patch int 1\nLOOKUP_TABLE default\n";
  for (const GapGrid* gg : grids)
    for (int v : gg->cell_patch) out << v << '\n';
  out << "SCALARS gear int 1\nLOOKUP_TABLE default\n";
  for (const GapGrid* gg : grids)
    for (int c = 0; c < gg->grid.cells(); ++c) out << gg->gear << '\n';
  for (const CellField& f : fields) {
    out << "SCALARS " << f.name << " double 1\nLOOKUP_TABLE default\n";
    for (std::size_t g = 0; g < grids.size(); ++g)
      for (int c = 0; c < grids[g]->grid.cells(); ++c) {
        const double v = g < f.per_gear.size() && c < static_cast<int>(f.per_gear[g].size()) ? f.per_gear[g][c] : 0.0;
        out << (std::isfinite(v) ? v : 0.0) << '\n';
      }
  }
  if (!out) throw std::runtime_error("error while writing VTK file '" + path + "'");
}

namespace {

// The field maps' size and the width kept for the colour bar on their right.
constexpr int kMapWidthPx = 1400, kMapHeightPx = 900, kMapRightMarginPx = 260;

// Which gear's cell is under bushing point p: prefer a film cell.
struct Hit { int gear = -1; int cell = -1; };

Hit locate(const GearPair& pair, const std::vector<const GapGrid*>& grids, Vec2 p) {
  Hit best;
  for (const GapGrid* gg : grids) {
    const Vec2 q = pair.to_gear(gg->gear, gg->phi_rad, p);
    const double r = q.norm();
    const StructuredGrid& G = gg->grid;
    if (r < G.xi_faces.front() || r > G.xi_faces.back()) continue;
    const double t = wrap_2pi(std::atan2(q.y, q.x));
    const int j = std::min(G.n_eta - 1, static_cast<int>(t / G.d_eta()));
    const auto it = std::upper_bound(G.xi_faces.begin(), G.xi_faces.end(), r);
    const int i = std::clamp(static_cast<int>(it - G.xi_faces.begin()) - 1, 0, G.n_xi() - 1);
    const int c = G.index(i, j);
    if (best.gear < 0 || gg->cell_patch[c] == GapGrid::kFilm) best = {gg->gear, c};
    if (gg->cell_patch[c] == GapGrid::kFilm) break;
  }
  return best;
}

void setup_view(img::Canvas& cv, const GearPair& pair, const Design& d, int right_margin) {
  double xmin = 1e9, xmax = -1e9, ymin = 1e9, ymax = -1e9;
  for (Vec2 v : d.bushing.outline_m.pts) {
    xmin = std::min(xmin, v.x); xmax = std::max(xmax, v.x);
    ymin = std::min(ymin, v.y); ymax = std::max(ymax, v.y);
  }
  const double m = 0.04 * (xmax - xmin);
  (void)pair;
  cv.set_view(xmin - m, xmax + m, ymin - m, ymax + m, 10, 40, cv.width() - right_margin, cv.height() - 30);
}

void draw_overlays(img::Canvas& cv, const Design& d, const GearPair& pair, bool markers) {
  std::vector<img::Point> pts;
  for (Vec2 v : d.bushing.outline_m.pts) pts.push_back({v.x, v.y});
  cv.polyline(pts, {60, 60, 60}, true, 2);
  for (const Groove& g : d.bushing.grooves) {
    pts.clear();
    for (Vec2 v : g.polygon_m.pts) pts.push_back({v.x, v.y});
    cv.polyline(pts, g.kind == GrooveKind::HP ? img::Rgb{200, 0, 0} : img::Rgb{0, 0, 200}, true, 2);
  }
  const double R = pair.gear().tip_radius(), dd = pair.centre_distance();
  for (int g = 0; g < 2; ++g) cv.circle(pair.centre(g).x, pair.centre(g).y, R, {120, 120, 120}, 1);
  if (!markers) return;
  const Vec2 T[3] = {{0, -R}, {0, R}, {dd + R, 0}};
  const char* names[3] = {"T0", "T1", "T2"};
  for (int k = 0; k < 3; ++k) {
    cv.marker(T[k].x, T[k].y, {0, 0, 0}, 9);
    const auto px = cv.to_px(T[k].x, T[k].y);
    cv.text_px(static_cast<int>(px[0]) + 7, static_cast<int>(px[1]) - 7, names[k], {0, 0, 0}, 2);
  }
  for (const Polygon* region : {&d.bushing.balance.hp_region_m, &d.bushing.balance.lp_region_m}) {
    pts.clear();  // the seal regions on the back, as seen through the bushing
    for (Vec2 v : region->pts) pts.push_back({v.x, v.y});
    if (!pts.empty()) cv.polyline(pts, region == &d.bushing.balance.hp_region_m ? img::Rgb{230, 120, 0} : img::Rgb{0, 150, 150}, true, 3);
  }
  const Vec2 b = d.bushing.balance.hp_point_m;
  cv.marker(b.x, b.y, {230, 120, 0}, 11);
  const auto pb = cv.to_px(b.x, b.y);
  cv.text_px(static_cast<int>(pb[0]) + 8, static_cast<int>(pb[1]) + 2, "A (X,Y)", {180, 80, 0}, 2);
}

void write_or_throw(const img::Canvas& cv, const std::string& path) {
  std::string err;
  if (!cv.write_png(path, &err)) throw std::runtime_error(err);
}

}  // namespace

void write_geometry_png(const std::string& path, const Design& d, const GearPair& pair,
                        const std::vector<const GapGrid*>& grids) {
  img::Canvas cv(1400, 900);
  setup_view(cv, pair, d, 250);
  const img::Rgb film{225, 215, 170}, space{150, 190, 235}, groove_hp{240, 150, 150},
      groove_lp{150, 150, 240}, uncovered{200, 200, 200};
  cv.fill_by([&](double x, double y) -> std::optional<img::Rgb> {
    const Hit h = locate(pair, grids, {x, y});
    if (h.gear < 0) return std::nullopt;
    const GapGrid& gg = *grids[h.gear == grids[0]->gear ? 0 : 1];
    const int label = gg.cell_patch[h.cell];
    if (label == GapGrid::kFilm) {
      // alternate shades by radial ring to show the grid
      const int i = h.cell % gg.grid.n_xi(), j = h.cell / gg.grid.n_xi();
      const bool odd = ((i + j) & 1) != 0;
      return odd ? film : img::Rgb{215, 203, 150};
    }
    const Patch& p = gg.patches[label];
    if (p.kind == PatchKind::ToothSpace) {
      const int mask = gg.space_groove_mask[p.index];
      if (mask & 1) return img::Rgb{235, 180, 180};
      if (mask & 2) return img::Rgb{180, 180, 240};
      return space;
    }
    if (p.kind == PatchKind::Groove)
      return d.bushing.grooves[p.index].kind == GrooveKind::HP ? groove_hp : groove_lp;
    return uncovered;
  });
  draw_overlays(cv, d, pair, true);
  char title[256];
  std::snprintf(title, sizeof title, "%s  -  lateral gap geometry at shaft angle %.2f deg", d.name.c_str(),
                grids[0]->phi_rad * 180 / kPi);
  cv.text_px(12, 10, title, {0, 0, 0}, 2);
  // legend
  const int lx = cv.width() - 235;
  int ly = 60;
  auto item = [&](img::Rgb c, const std::string& s) {
    cv.rect_px(lx, ly, lx + 22, ly + 16, c, true);
    cv.rect_px(lx, ly, lx + 22, ly + 16, {0, 0, 0}, false);
    cv.text_px(lx + 30, ly + 2, s, {0, 0, 0}, 1);
    ly += 26;
  };
  item(film, "film cells");
  item(space, "tooth space");
  item({235, 180, 180}, "space open to HP groove");
  item({180, 180, 240}, "space open to LP groove");
  item(groove_hp, "HP relief groove");
  item(groove_lp, "LP relief groove");
  item({230, 120, 0}, "HP balance force point");
  if (!d.bushing.balance.hp_region_m.pts.empty()) item({230, 120, 0}, "HP balance seal (back)");
  if (!d.bushing.balance.lp_region_m.pts.empty()) item({0, 150, 150}, "LP balance seal (back)");
  item({0, 0, 0}, "tracking points T0,T1,T2");
  char info[128];
  std::snprintf(info, sizeof info, "grid %d x %d per gear", grids[0]->grid.n_xi(), grids[0]->grid.n_eta);
  cv.text_px(lx, ly + 10, info, {0, 0, 0}, 1);
  cv.text_px(lx, ly + 26, pair.rotation_sign() > 0 ? "drive gear (left): ccw" : "drive gear (left): cw", {0, 0, 0}, 1);
  write_or_throw(cv, path);
}

void write_field_png(const std::string& path, const Design& d, const GearPair& pair,
                     const std::vector<const GapGrid*>& grids, const CellField& field,
                     const std::string& title, const std::string& unit, double scale) {
  write_field_pngs(d, pair, grids, {FieldMap{path, &field, title, unit, scale}});
}

void write_field_pngs(const Design& d, const GearPair& pair, const std::vector<const GapGrid*>& grids,
                      const std::vector<FieldMap>& maps) {
  // the cell under each pixel of the plot box (the same box in every map)
  std::vector<Hit> hits;
  {
    img::Canvas cv(kMapWidthPx, kMapHeightPx);
    setup_view(cv, pair, d, kMapRightMarginPx);
    hits.resize(cv.plot_box_pixels());
    cv.fill_by_index([&](std::size_t k, double x, double y) -> std::optional<img::Rgb> {
      hits[k] = locate(pair, grids, {x, y});
      return std::nullopt;
    });
  }
  for (const FieldMap& m : maps) {
    if (!m.field) throw std::invalid_argument("field map '" + m.path + "' has no field");
    const CellField& field = *m.field;
    const double scale = m.scale;
    double vmin = std::numeric_limits<double>::infinity(), vmax = -vmin;
    for (std::size_t g = 0; g < grids.size(); ++g)
      for (int c = 0; c < grids[g]->grid.cells(); ++c)
        if (std::isfinite(field.per_gear[g][c])) {
          vmin = std::min(vmin, field.per_gear[g][c] * scale);
          vmax = std::max(vmax, field.per_gear[g][c] * scale);
        }
    if (!(vmax > vmin)) { vmax = vmin + 1; }
    img::Canvas cv(kMapWidthPx, kMapHeightPx);
    setup_view(cv, pair, d, kMapRightMarginPx);
    cv.fill_by_index([&](std::size_t k, double, double) -> std::optional<img::Rgb> {
      const Hit h = hits[k];
      if (h.gear < 0) return std::nullopt;
      const std::size_t gi = h.gear == grids[0]->gear ? 0 : 1;
      const double v = field.per_gear[gi][h.cell] * scale;
      if (grids[gi]->cell_patch[h.cell] != GapGrid::kFilm) {
        // Patch cells (tooth spaces, grooves): their value, washed out, if the
        // field has one there; grey otherwise.
        if (!std::isfinite(v) || v < vmin || v > vmax) return img::Rgb{205, 205, 205};
        const img::Rgb c = img::colormap((v - vmin) / (vmax - vmin));
        auto wash = [](std::uint8_t ch) { return static_cast<std::uint8_t>((ch + 2 * 235) / 3); };
        return img::Rgb{wash(c.r), wash(c.g), wash(c.b)};
      }
      return img::colormap((v - vmin) / (vmax - vmin));
    });
    draw_overlays(cv, d, pair, true);
    char t[300];
    std::snprintf(t, sizeof t, "%s  -  %s at %.2f deg", d.name.c_str(), m.title.c_str(), grids[0]->phi_rad * 180 / kPi);
    cv.text_px(12, 10, t, {0, 0, 0}, 2);
    cv.colorbar_px(cv.width() - 220, 80, cv.width() - 185, cv.height() - 80, vmin, vmax, m.unit);
    cv.text_px(cv.width() - 240, cv.height() - 50, "washed colours: patch cells", {80, 80, 80}, 1);
    write_or_throw(cv, m.path);
  }
}

}  // namespace egm::io
