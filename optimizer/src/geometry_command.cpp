// `egmopt geometry`: both gear faces' gap grids at a shaft angle (PNG, VTK),
// the tooth spaces' areas and centroids over one pitch (CSV), and a printed
// check of the gears against the design's stated displacement.
#include <cstdio>
#include <fstream>
#include <vector>

#include "egm/design_io.hpp"
#include "egm/face_load.hpp"
#include "egm/input_error.hpp"
#include "egm/gap.hpp"
#include "egm/gear.hpp"
#include "egm/io.hpp"
#include "egmopt/commands.hpp"
#include "output_dir.hpp"
#include "refine_option.hpp"

namespace egmopt {

namespace {

// Tooth-space areas and centroids over one pitch (seed Fig. 2.6).
void write_tooth_spaces_csv(const GeometryArgs& a, const egm::GearPair& pair) {
  std::ofstream csv(a.out_dir + "/tooth_spaces.csv");
  csv << "shaft_angle_deg,gear,space,area_mm2,centroid_x_mm,centroid_y_mm\n";
  const int z = pair.gear().teeth();
  const double pitch_deg = 360.0 / z;
  for (int s = 0; s <= 60; ++s) {
    const double ang = a.angle_deg + pitch_deg * s / 60.0;
    for (int g = 0; g < 2; ++g) {
      const auto v = pair.tooth_space_areas(g, ang * egm::kPi / 180);
      for (int k = 0; k < z; ++k)
        csv << ang << ',' << g << ',' << k << ',' << v[k].area_m2 * 1e6 << ',' << v[k].centroid_m.x * 1e3 << ','
            << v[k].centroid_m.y * 1e3 << '\n';
    }
  }
}

// The balance areas on the back: drawn as seal regions, or an area about a point.
void print_balance(const egm::Balance& b, std::ostream& out) {
  auto line = [&out](const char* name, const egm::Polygon& region, double area_m2, egm::Vec2 point_m) {
    char buf[256];
    std::snprintf(buf, sizeof buf, "%s A = %.2f mm^2 at (%.3f, %.3f) mm%s", name, area_m2 * 1e6, point_m.x * 1e3,
                  point_m.y * 1e3, region.pts.empty() ? " (an area about its force point)" : "");
    out << buf;
    if (!region.pts.empty()) out << " (seal region, " << region.pts.size() << " vertices: its area and centroid)";
    out << '\n';
  };
  line("balance HP   ", b.hp_region_m, b.hp_area_m2, b.hp_point_m);
  if (b.lp_area_m2 > 0) line("balance LP   ", b.lp_region_m, b.lp_area_m2, b.lp_point_m);
}

// The face's hydrostatic load over a pitch and the balance that carries it,
// as the design file's lines.
void print_nominal_balance(const GeometryArgs& a, const egm::Design& d, std::ostream& out) {
  if (!(a.balance_gap_um > 0) || !(a.over_balance_percent > -100))
    throw egm::InputError("geometry: --balance-gap-um: expected > 0; --over-balance-percent: expected > -100");
  const egm::OperatingCondition op = parse_operating_condition(a.balance_op);
  constexpr int kAngles = 8;
  const egm::FaceLoad f = egm::hydrostatic_face_load(d, op, a.balance_gap_um * 1e-6, kAngles);
  if (!f.ok) {
    out << "face load     not computed: " << f.message << '\n';
    return;
  }
  const double A = f.equivalent_area_m2 * (1 + a.over_balance_percent / 100);
  char buf[600];
  std::snprintf(buf, sizeof buf,
                "face load     hydrostatic, uniform %.3g um gap, %d angles of a pitch at %s: %.2f mm^2 x delivery "
                "pressure at (%.3f, %.3f) mm (%.2f .. %.2f mm^2 over the pitch)\n"
                "              a nominal balance at %.3g %% over-balance, for [bushing.balance]:\n"
                "              hp_area_mm2 = %.1f\n"
                "              hp_force_point_mm = [%.3f, %.3f]\n",
                a.balance_gap_um, kAngles, a.balance_op.c_str(), f.equivalent_area_m2 * 1e6, f.centre_m.x * 1e3,
                f.centre_m.y * 1e3, f.min_area_m2 * 1e6, f.max_area_m2 * 1e6, a.over_balance_percent, A * 1e6,
                f.centre_m.x * 1e3, f.centre_m.y * 1e3);
  out << buf;
}

void print_geometry(const GeometryArgs& a, const egm::Design& d, const egm::GearPair& pair,
                    const std::vector<const egm::GapGrid*>& grids, std::ostream& out) {
  const int z = pair.gear().teeth();
  const egm::Gear& gear = pair.gear();
  char buf[512];
  out << "design        " << d.name << "  (" << d.source_path << ")\n";
  std::snprintf(buf, sizeof buf,
                "gears         z = %d, m = %.3f mm, r_p = %.3f, r_b = %.3f, R = %.3f, r_f = %.3f, r_s = %.3f mm\n"
                "              centre distance %.3f mm, contact ratio %.3f\n"
                "displacement  %.3f cc/rev from the geometry, %.3f stated (%+.2f %%)\n",
                z, d.gears.module_m * 1e3, gear.pitch_radius() * 1e3, gear.base_radius() * 1e3,
                gear.tip_radius() * 1e3, gear.root_radius() * 1e3, gear.bore_radius() * 1e3,
                pair.centre_distance() * 1e3, pair.contact_ratio(), pair.displacement_m3() * 1e6,
                d.stated_displacement_m3 * 1e6,
                100 * (pair.displacement_m3() / d.stated_displacement_m3 - 1));
  out << buf;
  for (const egm::GapGrid* gg : grids) {
    std::snprintf(buf, sizeof buf, "gear %d        grid %d x %d, film %d cells, film area %.1f mm^2, tooth spaces %.1f mm^2\n",
                  gg->gear, gg->grid.n_xi(), gg->grid.n_eta, gg->film_cells(), gg->area_of(egm::GapGrid::kFilm) * 1e6,
                  [&] { double s = 0; for (int k = 0; k < z; ++k) s += gg->area_of(gg->space_patch(k)); return s; }() * 1e6);
    out << buf;
  }
  print_balance(d.bushing.balance, out);
  print_nominal_balance(a, d, out);
  out << "wrote         " << a.out_dir << "/geometry.png, geometry.vtk, tooth_spaces.csv\n";
}

}  // namespace

int run_geometry(const GeometryArgs& a, std::ostream& out) {
  const egm::Design d = egm::load_design(a.design);
  egm::GridOptions opt;
  opt.refine = a.refine;
  check_refine_option(opt);
  make_dir(a.out_dir);
  const egm::GearPair pair(d.gears);
  const double phi = a.angle_deg * egm::kPi / 180;
  const egm::GapGrid g0 = egm::build_gap_grid(d, pair, 0, phi, opt);
  const egm::GapGrid g1 = egm::build_gap_grid(d, pair, 1, phi, opt);
  const std::vector<const egm::GapGrid*> grids{&g0, &g1};
  egm::io::write_geometry_png(a.out_dir + "/geometry.png", d, pair, grids);
  egm::io::write_gap_vtk(a.out_dir + "/geometry.vtk", grids, {});
  write_tooth_spaces_csv(a, pair);
  print_geometry(a, d, pair, grids, out);
  return 0;
}

}  // namespace egmopt
