// One design x one operating condition -> the periodic behaviour of the gap
// (egm/evaluate.hpp). Balance of the bushing, the implicit march over shaft
// angle, the periodic steady state and the metrics of the last period.
#include "egm/evaluate.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <cstdio>
#include <limits>

#include "egm/ehd.hpp"
#include "egm/flow_factors.hpp"
#include "egm/friction.hpp"

namespace egm {

bool ModelOptions::IsValid(std::string* e) const {
  auto bad = [&](const char* m) { if (e) *e = m; return false; };
  if (steps_per_period < 2) return bad("steps_per_period must be >= 2");
  if ((grid.cells_per_pitch << grid.refine) % steps_per_period != 0)
    return bad("steps_per_period must divide the grid's cells per pitch");
  if (max_periods < 1) return bad("max_periods must be >= 1");
  if (!(periodic_tolerance > 0)) return bad("periodic_tolerance must be > 0");
  if (max_step_iterations < 1) return bad("max_step_iterations must be >= 1");
  if (max_ehd_iterations < 1) return bad("max_ehd_iterations must be >= 1");
  if (!(step_tolerance > 0)) return bad("step_tolerance must be > 0");
  if (!(initial_gap_m > 0)) return bad("initial_gap_m must be > 0");
  // (h0, h1, h2 are the plane's heights at T0, T1, T2, which may lie off the
  // film: a tilted state can have one below zero with the film still open)
  if (initial_state && !(std::isfinite(initial_state->h0_m) && std::isfinite(initial_state->h1_m) &&
                         std::isfinite(initial_state->h2_m) && initial_state->h0_m + initial_state->h1_m + initial_state->h2_m > 0))
    return bad("initial_state: h0, h1, h2 must be finite with a positive sum");
  if (initial_state && !(std::isfinite(initial_state->dh0_m_per_s) && std::isfinite(initial_state->dh1_m_per_s) &&
                         std::isfinite(initial_state->dh2_m_per_s)))
    return bad("initial_state: rates must be finite");
  if (!(thermal_tolerance_k > 0)) return bad("thermal_tolerance_k must be > 0");
  if (max_thermal_settling < 1) return bad("max_thermal_settling must be >= 1");
  if (!(thermal_relaxation > 0 && thermal_relaxation <= 1)) return bad("thermal_relaxation must be in (0, 1]");
  if (!(thermal_deformation_tolerance_m > 0)) return bad("thermal_deformation_tolerance_m must be > 0");
  if (!thermal_options.IsValid(e)) return false;
  return film.IsValid(e);
}

namespace {

using Vec3 = Eigen::Vector3d;
using Mat3 = Eigen::Matrix3d;
// The march's state: N = 3 (h0, h1, h2 of the bushing; symmetric machines) or
// N = 4 (h0, h1, h2 of gap A and the solid side's uniform gap h_B; asymmetric).
template <int N> using VecN = Eigen::Matrix<double, N, 1>;
template <int N> using MatN = Eigen::Matrix<double, N, N>;
using Clock = std::chrono::steady_clock;

// Relative size (of the smallest gap) below which a Newton correction of an
// implicit step is accepted without re-evaluating the film.
constexpr double kAcceptCorrection = 1e-3;
// differences kept by the Anderson acceleration of the EHD update (Marcher::eval)
constexpr int kEhdAndersonDepth = 5;
// largest Anderson update, in multiples of the residual's max norm
constexpr double kEhdMaxExtrapolation = 10.0;
// the period-map Newton step's Levenberg-Marquardt damping, relative to |B|: its
// start (and value after a step that did not reduce |G|) and its least
constexpr double kLmDamping = 0.05, kLmDampingMin = 1e-3;
// half-way retreats of the EHD update after a failed evaluation, per implicit step
constexpr int kEhdRetreats = 4;
// halvings of a Newton correction of an implicit step whose evaluation failed
constexpr int kStepBacktracks = 6;
// Gaps beyond this are not a lateral lubricating film any more: lift-off.
constexpr double kLiftOffGap_m = 100e-6;
// The settling's switch from one step to the period average (relative residual).
constexpr double kCoarseSettling = 5e-3;

// Contact law tabulated in H = h / sigma (fast; any law behind the interface).
class ContactTable {
 public:
  ContactTable() = default;
  ContactTable(const ContactLaw& law, double sigma) : sigma_(sigma) {
    h0_ = -4.0;
    dH_ = (kHmax - h0_) / (kN - 1);
    p_.resize(kN);
    a_.resize(kN);
    for (int k = 0; k < kN; ++k) {
      const ContactState s = law.at((h0_ + k * dH_) * sigma);
      p_[k] = s.pressure_pa;
      a_[k] = s.area_fraction;
    }
  }
  bool active() const { return sigma_ > 0 && !p_.empty(); }
  // pressure, d pressure / d h, area fraction at nominal gap h
  void at(double h, double* p, double* dpdh, double* area) const {
    const double H = h / sigma_;
    if (H >= kHmax) { *p = *dpdh = *area = 0; return; }
    double t = (H - h0_) / dH_;
    int k = static_cast<int>(std::floor(t));
    if (k < 0) k = 0;  // below -4 sigma: extrapolate linearly
    if (k > kN - 2) k = kN - 2;
    t -= k;
    *p = p_[k] + t * (p_[k + 1] - p_[k]);
    *dpdh = (p_[k + 1] - p_[k]) / (dH_ * sigma_);
    *area = std::clamp(a_[k] + t * (a_[k + 1] - a_[k]), 0.0, 1.0);
  }

 private:
  static constexpr int kN = 4001;
  static constexpr double kHmax = 8.0;
  double sigma_ = 0, h0_ = 0, dH_ = 1;
  std::vector<double> p_, a_;
};

// Shape functions of the rigid plane (Eq. 2.14): h = sum_k N_k(x, y) h_k.
struct Plane {
  double d, R;
  std::array<double, 3> N(Vec2 p) const {
    const double ax = p.x / (2 * (d + R)), ay = p.y / (2 * R);
    return {0.5 - ax - ay, 0.5 - ax + ay, 2 * ax};
  }
};

// Everything at one step of the period that does not depend on the bushing state.
struct StepGeometry {
  double phi = 0;
  std::array<std::shared_ptr<GapGrid>, 2> gg;
  std::array<BoundaryPressures, 2> bp;
  std::array<std::vector<std::vector<double>>, 2> modes;  // dh/dt per unit rate of h_k, per cell
  std::array<std::vector<double>, 2> shape_h, shape_dhdt;  // gear-face shaping and its motion
  std::array<std::vector<std::vector<double>>, 2> mode_b;  // asymmetric: dh_B/dt per unit rate of h_B (ones)
  Vec3 ext = Vec3::Zero();  // tooth spaces and grooves under the face: [F, sum F y, sum F x]
};

// Loads of the face outside the film: tooth spaces (their pressure) and
// grooves (theirs), on a raster of the bushing face; every point counted once
// (gear material is film, or groove where a groove covers it; the lens where
// both tip circles overlap takes the drive gear's space).
Vec3 external_face_load(const Design& d, const GearPair& pair, const StepGeometry& sg, const OperatingCondition& op,
                        int grid_refine) {
  const Polygon& out = d.bushing.outline_m;
  const Bounds ob = out.bounds();
  const double xmin = ob.xmin, xmax = ob.xmax, ymin = ob.ymin, ymax = ob.ymax;
  // the grooves' bounding boxes: most raster points lie outside them, and a
  // point-in-polygon test for each was a third of this function's time
  std::vector<Bounds> gbox;
  for (const Groove& gr : d.bushing.grooves) gbox.push_back(gr.polygon_m.bounds());
  const Gear& g = pair.gear();
  const double R = g.tip_radius();
  // A raster of points R / 120 apart, halved with each refinement of the film
  // grid. Its error (Case 1B, 100 bar, against R / 960): 2-4 N of this load's
  // ~2830 N, varying from step to step by as much (6e-4 of the balance
  // force); at 4x the points the period's drain leakage moved by 2.6 %. A
  // quadtree on the regions' corners at the same cost was 2-3x more
  // accurate, and missed slivers (tried, not kept).
  const double step = R / (120 << grid_refine);
  const double dA = step * step;
  Vec3 F = Vec3::Zero();
  // pair.to_gear(k, phi, p) with its rotation computed once (not per point)
  std::array<Vec2, 2> centre;
  std::array<double, 2> ca{}, sa{};
  for (int k = 0; k < 2; ++k) {
    centre[k] = pair.centre(k);
    const double a = -pair.frame_angle(k, sg.phi);
    ca[k] = std::cos(a);
    sa[k] = std::sin(a);
  }
  const double R2 = R * R, rf2 = g.root_radius() * g.root_radius();
  for (double y = ymin + 0.5 * step; y < ymax; y += step)
    for (double x = xmin + 0.5 * step; x < xmax; x += step) {
      const Vec2 pb{x, y};
      bool material = false;
      int space_gear = -1, space_k = -1;
      for (int k = 0; k < 2; ++k) {
        const double dx = x - centre[k].x, dy = y - centre[k].y;
        const double r2 = dx * dx + dy * dy;
        if (r2 > R2) continue;
        if (r2 <= rf2) { material = true; continue; }  // (Gear::is_material below the root circle)
        const Vec2 q{ca[k] * dx - sa[k] * dy, sa[k] * dx + ca[k] * dy};
        const double t = std::atan2(q.y, q.x);
        if (g.is_material(std::sqrt(r2), t)) material = true;
        else if (space_gear < 0) { space_gear = k; space_k = g.space_index(t); }
      }
      double p = std::numeric_limits<double>::quiet_NaN();
      if (space_gear >= 0 && !material) {  // inside a tip circle: inside the outline (>= R)
        p = sg.bp[space_gear].patch_pa[sg.gg[space_gear]->space_patch(space_k)];
      } else {
        int groove = -1;
        for (std::size_t k = 0; k < d.bushing.grooves.size(); ++k) {
          if (gbox[k].contains(pb) && d.bushing.grooves[k].polygon_m.contains(pb)) { groove = static_cast<int>(k); break; }
        }
        if (groove < 0) continue;  // film (material) or no load
        if (!material && !out.contains(pb)) continue;
        p = sg.bp[0].patch_pa[sg.gg[0]->groove_patch(groove)];
      }
      const double f = (p - op.case_pressure_pa) * dA;
      F += Vec3(f, f * y, f * x);
    }
  return F;
}

AxialLoad axial_load(const Vec3& v) { return {v[0], v[1], v[2]}; }

// Per-cell fields of a step's deformable faces, on the gears' grids: gap A's
// drive and driven gear and, N = 4, gap B's (indices 2, 3).
template <int N>
using FaceFields = std::array<std::vector<double>, N == 4 ? 4 : 2>;

// The bushing at one step: films of both gears, contact, and the equilibrium residual.
// N = 4 (asymmetric): rows/columns 0-2 the floating bushing's equilibria and
// h0, h1, h2 (gap A), row/column 3 the gears' axial equilibrium and h_B.
template <int N>
struct StepEval {
  bool ok = false;
  std::string message;
  VecN<N> residual = VecN<N>::Zero();  // film + contact + external - balance (N = 4: [3] = F_A - F_B)
  MatN<N> damping = MatN<N>::Zero();   // d(film load)/d(rates)
  MatN<N> contact_stiffness = MatN<N>::Zero();
  MatN<N> film_stiffness = MatN<N>::Zero();   // d(film load)/dh, rates held
  // gap A's film and contact loads on the bushing: [F, sum F y, sum F x]
  Vec3 film_load = Vec3::Zero(), contact_load = Vec3::Zero();
  double contact_area = 0, contact_friction_power = 0;
  double friction_force = 0;     // casing friction F(dh0/dt), resisting the motion (Eq. 3.41)
  std::array<FilmProblem, 2> problem;
  std::array<FilmSolution, 2> film;
  std::array<std::vector<double>, 2> contact_p;
  double h_min = 0, h_avg = 0;  // h_min over the film cells' centres (the metrics': Marcher::film_range)
  double deformation_change = 0;  // max |u_new - u| of the EHD update (m)
  FaceFields<N> u_new;  // the deformation of this evaluation's pressures (EHD; N = 4: gap B's too)
  // gap B (N = 4 only): the solid bearing's films of both gears
  double film_force_b = 0, contact_force_b = 0, contact_area_b = 0, contact_friction_power_b = 0;
  std::array<FilmProblem, 2> problem_b;
  std::array<FilmSolution, 2> film_b;
  std::array<std::vector<double>, 2> contact_p_b;
  double h_min_b = 0, h_avg_b = 0;
  // the thinnest film of the step (both gaps): the Newton limiter's scale
  double gap_min() const {
    if constexpr (N == 4) return std::min(h_min, h_min_b);
    else return h_min;
  }
};

template <int N>
class Marcher {
 public:
  using Vec = VecN<N>;
  using Mat = MatN<N>;
  using Faces = FaceFields<N>;
  static constexpr int kFaces = N == 4 ? 4 : 2;
  static constexpr int kGaps = kFaces / 2;
  // a step's film temperatures, face by face as Faces (N = 4: gap B's at 2, 3)
  using Thermals = std::array<ThermalSolution, kFaces>;
  Marcher(const Design& d, const OperatingCondition& op, const ModelOptions& o)
      : d_(d), op_(op), o_(o), pair_(d.gears), plane_{pair_.centre_distance(), pair_.gear().tip_radius()} {
    // With elastic deformation the JFO's exact responses made the march
    // slower (Case 1B 200 bar 2000 rpm isothermal: 1975 film solves against
    // 1352, 100 bar 1000 rpm: 848 against 572, the same metrics; the period
    // map's residual stalled near its noise), and with the settling's changes
    // it could land on the bushing's other equilibrium: the elastic march
    // keeps the full-film responses, as before.
    if (o.deformation && o.elastic) o_.film.jfo_exact_responses = false;
    const double sig = std::hypot(d.gears.roughness_rq_m, d.bushing.roughness_rq_m);
    sigma_ = o.film.flow_factors ? sig : 0.0;
    if (o.contact && sig > 0) {
      law_ = design_contact_law(d);
      contact_ = ContactTable(*law_, sig);
    }
    const Balance& b = d.bushing.balance;
    const double fh = (op.outlet_pressure_pa - op.case_pressure_pa) * b.hp_area_m2;
    // the LP area at the inlet pressure, or part way to the outlet (a nose pressure, seed §7.2.4)
    const double p_lp = op.inlet_pressure_pa + b.lp_pressure_fraction * (op.outlet_pressure_pa - op.inlet_pressure_pa);
    const double fl = (p_lp - op.case_pressure_pa) * b.lp_area_m2;
    balance_ = Vec3(fh + fl, fh * b.hp_point_m.y + fl * b.lp_point_m.y, fh * b.hp_point_m.x + fl * b.lp_point_m.x);
    omega_ = op.speed_rad_per_s;
    // a film cell counts as in contact where asperities carry more than 1e-4
    // of the delivery pressure difference
    contact_threshold_ = 1e-4 * std::max(op.outlet_pressure_pa - op.case_pressure_pa, 1e5);
    const int z = pair_.gear().teeth();
    period_s_ = 2 * kPi / z / omega_;
    dt_ = period_s_ / o.steps_per_period;
    // force and moment scales for the residual norm
    const double arm = pair_.centre_distance() + pair_.gear().tip_radius();
    scale_.template head<3>() = Vec3(std::abs(balance_[0]), std::abs(balance_[0]) * arm, std::abs(balance_[0]) * arm);
    if constexpr (N == 4) scale_[3] = std::abs(balance_[0]);  // the gears' axial force balance
    for (int k = 0; k < N; ++k) scale_[k] = std::max(scale_[k], 1.0);
    steps_.resize(o.steps_per_period);
    u_.resize(o.steps_per_period);
    ehd_history_.assign(o.steps_per_period,
                        AndersonAccelerator(kEhdAndersonDepth, o.ehd_relaxation, kEhdMaxExtrapolation));
    u_good_.resize(o.steps_per_period);
    theta_.resize(o.steps_per_period);
    theta_b_.resize(o.steps_per_period);
    p_.resize(o.steps_per_period);
    p_b_.resize(o.steps_per_period);
    T_.resize(o.steps_per_period);
    uT_.resize(o.steps_per_period);
    if (o.deformation && o.thermal && o.thermal_deformation) {
      for (int gap = 0; gap < kGaps; ++gap) {
        qb_sum_[gap] = Eigen::VectorXd::Zero(bearing_face(gap).panels());
        dTb_[gap] = qb_sum_[gap];
      }
      for (int f = 0; f < kFaces; ++f) dTg_[f] = Eigen::VectorXd::Zero(o.deformation->gear().face.panels());
    }
    // casing friction of a bearing block (docs/model.md §11, Eqs. 3.41-3.42)
    if (d.bushing.type == BushingType::BearingBlock && d.bushing.friction) {
      friction_ = friction_law(*d.bushing.friction, op);
      const Vec2 c = d.bushing.outline_m.centroid();
      const auto Nc = plane_.N(c);
      friction_N_ = Vec3(Nc[0], Nc[1], Nc[2]);
      friction_w_ = Vec3(1.0, c.y, c.x);
    }
  }
  bool thermal_deformation() const { return qb_sum_[0].size() > 0; }

  const StepGeometry& geometry(int step) {
    StepGeometry& sg = steps_[step];
    if (sg.gg[0]) return sg;
    const double pitch = 2 * kPi / pair_.gear().teeth();
    sg.phi = pitch * (step + 1) / o_.steps_per_period;  // state at the end of the step
    for (int g = 0; g < 2; ++g) {
      sg.gg[g] = std::make_shared<GapGrid>(build_gap_grid(d_, pair_, g, sg.phi, o_.grid));
      sg.bp[g] = boundary_pressures(d_, pair_, *sg.gg[g], op_);
      const GapGrid& gg = *sg.gg[g];
      const int n = gg.grid.cells();
      sg.modes[g].assign(3, std::vector<double>(n, 0.0));
      sg.shape_h[g].assign(n, 0.0);
      sg.shape_dhdt[g].assign(n, 0.0);
      BushingState zero;
      std::vector<double> h, dh;
      film_thickness(d_, pair_, gg, zero, omega_, h, dh);  // shaping only
      sg.shape_h[g] = h;
      sg.shape_dhdt[g] = dh;
      for (int c = 0; c < n; ++c) {
        const auto Nc = plane_.N(gg.centre_bushing_m[c]);
        for (int k = 0; k < 3; ++k) sg.modes[g][k][c] = Nc[k];
      }
      if constexpr (N == 4) sg.mode_b[g].assign(1, std::vector<double>(n, 1.0));  // gap B: uniform
    }
    sg.ext = external_face_load(d_, pair_, sg, op_, o_.grid.refine);
    return sg;
  }

  // Film, contact and equilibrium residual at state h with rates r, at `step`.
  // With `relax_deformation` (the settling) the step's deformation moves by
  // ehd_relaxation towards the one of the new pressures; without (the
  // implicit step, which accelerates it itself) it is left as it is. Either
  // way E.deformation_change is the max |u_new - u| and E.u_new u_new.
  // Without `responses` the film's linear responses are not solved for, and
  // E's damping and film stiffness are left zero (for a film whose loads are
  // not balanced: the quasi-static temperatures).
  StepEval<N> eval(int step, const Vec& h, const Vec& r, bool relax_deformation = true, bool responses = true) {
    const StepGeometry& sg = geometry(step);
    StepEval<N> E;
    E.h_min = std::numeric_limits<double>::infinity();
    double hsum = 0, asum = 0;
    Vec3 film = Vec3::Zero(), contact = Vec3::Zero();
    // gap A's load derivatives (N = 4: the top-left block of E's matrices)
    Mat3 damping = Mat3::Zero(), film_stiffness = Mat3::Zero(), contact_stiffness = Mat3::Zero();
    for (int g = 0; g < 2; ++g) {
      const GapGrid& gg = *sg.gg[g];
      const int n = gg.grid.cells();
      FilmProblem& pr = E.problem[g];
      pr.grid = &gg.grid;
      pr.cell_patch = gg.cell_patch;
      pr.boundary_fraction = gg.boundary_fraction;
      pr.edge_xi_lo.assign(gg.grid.n_eta, GapGrid::kDrain);
      pr.edge_xi_hi.assign(gg.grid.n_eta, GapGrid::kTip);
      pr.patch_pressure_pa = sg.bp[g].patch_pa;
      pr.edge_xi_hi_pressure_pa = sg.bp[g].tip_face_pa;
      pr.h_m.resize(n);
      pr.dhdt_m_per_s.resize(n);
      pr.u_xi_m_per_s.assign(n, 0.0);
      pr.u_eta_m_per_s.resize(n);
      const double wg = pair_.angular_velocity(g, omega_);
      const bool def = o_.deformation && u_[step][g].size() == static_cast<std::size_t>(n);
      const bool tdef = uT_[step][g].size() == static_cast<std::size_t>(n);
      for (int c = 0; c < n; ++c) {
        const auto& M = sg.modes[g];
        pr.h_m[c] = M[0][c] * h[0] + M[1][c] * h[1] + M[2][c] * h[2] + sg.shape_h[g][c] + (def ? u_[step][g][c] : 0.0) +
                    (tdef ? uT_[step][g][c] : 0.0);
        pr.dhdt_m_per_s[c] = M[0][c] * r[0] + M[1][c] * r[1] + M[2][c] * r[2] + sg.shape_dhdt[g][c];
        pr.u_eta_m_per_s[c] = wg * gg.grid.xi_c(c % gg.grid.n_xi());
      }
      pr.fluid = d_.fluid;
      pr.temperature_k = op_.temperature_k;
      if (o_.thermal && T_[step][g].size() == static_cast<std::size_t>(n)) pr.temperature_k_cell = T_[step][g];
      pr.sigma1_m = d_.gears.roughness_rq_m;
      pr.sigma2_m = d_.bushing.roughness_rq_m;
      // JFO warm start: this step's own last solution (same angle: cavity and
      // pressure) if any, else the nearest step's turned with the gear
      if (theta_[step][g].size() == static_cast<std::size_t>(n)) {
        pr.initial_theta = theta_[step][g];
        pr.initial_pressure_pa = p_[step][g];
      } else {
        turned_film_guess(step, g, &pr.initial_theta, &pr.initial_pressure_pa);
      }
      E.film[g] = responses ? solve_film(pr, o_.film, &sg.modes[g], &sg.modes[g]) : solve_film(pr, o_.film);
      ++film_solves_;
      const FilmSolution& S = E.film[g];
      if (S.summary.ok() && o_.film.cavitation == CavitationModel::MassConserving) {
        theta_[step][g] = S.theta;
        p_[step][g] = S.p_pa;
      }
      if (!S.summary.ok()) {
        E.message = std::string(g == 0 ? "drive" : "driven") + " gear: " + S.summary.BriefReport();
        return E;
      }
      E.contact_p[g].assign(n, 0.0);
      for (int c = 0; c < n; ++c) {
        // The loads on the faces over each cell's exact film part (GapGrid::
        // film_load_area_m2): film cells and the film slivers of the patch
        // cells beside them, there at the patch pressure the film meets.
        const double AL = gg.film_load_area_m2[c];
        if (pr.cell_patch[c] != kFilmCell) {
          if (AL > 0) {
            const Vec2 pl = gg.film_load_centre_bushing_m[c];
            film += (S.p_pa[c] - op_.case_pressure_pa) * AL * Vec3(1.0, pl.y, pl.x);
          }
          continue;
        }
        const Vec2 pl = gg.film_load_centre_bushing_m[c];
        const Vec3 w(1.0, pl.y, pl.x);
        const double A = pr.film_area(c);
        film += (S.p_pa[c] - op_.case_pressure_pa) * AL * w;
        for (int k = 0; k < 3 && responses; ++k) {
          damping.col(k) += S.squeeze_response_pa[k][c] * AL * w;
          film_stiffness.col(k) += S.gap_response_pa[k][c] * AL * w;
        }
        if (contact_.active()) {
          double pc, dpc, ar;
          contact_.at(pr.h_m[c], &pc, &dpc, &ar);
          E.contact_p[g][c] = pc;
          contact += pc * AL * w;
          for (int k = 0; k < 3; ++k) contact_stiffness.col(k) += dpc * sg.modes[g][k][c] * AL * w;
          if (pc > contact_threshold_) E.contact_area += A;
          E.contact_friction_power += d_.contact.friction_coefficient * pc * std::abs(pr.u_eta_m_per_s[c]) * A;
        }
        E.h_min = std::min(E.h_min, pr.h_m[c]);
        hsum += pr.h_m[c] * A;
        asum += A;
      }
    }
    E.h_avg = hsum / asum;
    E.contact_area /= asum;
    if constexpr (N == 4) {
      if (!eval_gap_b(step, h[3], r[3], E)) return E;
    }
    if (o_.deformation && o_.elastic) {  // EHD: update this step's deformation from the new pressures (relaxed)
      Faces un;
      // The faces carry the film pressure and, where the asperities touch,
      // the contact pressure (nominal, as in the balance): both deform them.
      auto face_load = [](const FilmSolution& S, const std::vector<double>& pc) {
        std::vector<double> load = S.p_pa;
        if (!pc.empty())
          for (std::size_t c = 0; c < load.size(); ++c) load[c] += pc[c];
        return load;
      };
      // each gap's two faces (N = 4: gap B's, the solid bearing's and the gears' B faces)
      for (int gap = 0; gap < kGaps; ++gap) {
        const auto& films = gap == 0 ? E.film : E.film_b;
        const auto& pc = gap == 0 ? E.contact_p : E.contact_p_b;
        const std::array<std::vector<double>, 2> load{face_load(films[0], pc[0]), face_load(films[1], pc[1])};
        const std::array<const GapGrid*, 2> grids{sg.gg[0].get(), sg.gg[1].get()};
        std::array<std::vector<double>, 2> uf;
        if (gap == 0)
          o_.deformation->displacement(d_, pair_, grids, {&load[0], &load[1]}, op_, uf);
        else
          o_.deformation->displacement_gap_b(d_, pair_, grids, {&load[0], &load[1]}, op_, uf);
        un[2 * gap] = std::move(uf[0]);
        un[2 * gap + 1] = std::move(uf[1]);
      }
      E.deformation_change = 0;
      for (int g = 0; g < kFaces; ++g) {
        if (u_[step][g].size() != un[g].size()) u_[step][g].assign(un[g].size(), 0.0);
        for (std::size_t c = 0; c < un[g].size(); ++c) {
          const double du = un[g][c] - u_[step][g][c];
          E.deformation_change = std::max(E.deformation_change, std::abs(du));
          if (relax_deformation) u_[step][g][c] += o_.ehd_relaxation * du;
        }
      }
      E.u_new = std::move(un);
    }
    E.film_load = film;
    E.contact_load = contact;
    if constexpr (N == 3) {
      E.damping = damping;
      E.film_stiffness = film_stiffness;
      E.contact_stiffness = contact_stiffness;
      E.residual = film + contact + sg.ext - balance_;
    } else {
      // The gears' axial equilibrium (row 3): gap A's film + contact force on
      // their A faces against gap B's on their B faces. The tooth spaces push
      // on no axial face of the gears (they are voids through the width) and
      // the grooves, the same on both sides (the solid bearing mirrors the
      // bushing's face), push both faces equally over the same areas: they
      // cancel and do not appear. R_3 = F_A - F_B > 0 pushes the gears
      // towards the solid bearing (h_B closes, gap A opens).
      E.damping.template topLeftCorner<3, 3>() = damping;
      E.film_stiffness.template topLeftCorner<3, 3>() = film_stiffness;
      E.contact_stiffness.template topLeftCorner<3, 3>() = contact_stiffness;
      E.damping.row(3).template head<3>() = damping.row(0);
      E.film_stiffness.row(3).template head<3>() = film_stiffness.row(0);
      E.contact_stiffness.row(3).template head<3>() = contact_stiffness.row(0);
      E.damping(3, 3) = -damping_b_;
      E.film_stiffness(3, 3) = -film_stiffness_b_;
      E.contact_stiffness(3, 3) = -contact_stiffness_b_;
      E.residual.template head<3>() = film + contact + sg.ext - balance_;
      E.residual[3] = film[0] + contact[0] - (E.film_force_b + E.contact_force_b);
    }
    if (friction_) {
      // Casing friction on the block's axial motion: an axial force against
      // the velocity v of the block's face centroid c, applied there (force
      // and its moments about x and y: it resists the translation, not a tilt
      // about c). The seed's floating bearing only translates (1 DOF), where
      // this v is its dh0/dt; with our 3 DOFs, taking v = dh0/dt at T0 with a
      // pure force lets the block pivot freely about T0 while friction holds
      // h0 back (tested: h1 ran from 3 to 10 um in 14 periods). Its slope
      // -F'(v) w N^T joins the damping d(load)/d(rate): the implicit step's
      // Jacobian, the pseudo-transient settling and the monodromy.
      //
      // Asymmetric (N = 4): z normal to the faces, from the solid bearing
      // towards the floating block; the solid bearing's face at z = 0, the
      // gears' faces at z_g (B side) and z_g + W (A side, W the face width),
      // the block's face plane z_b(x, y). Then h_B = z_g and
      // h_A(x, y) = z_b(x, y) - z_g - W, so the block's absolute axial
      // velocity at c, what the casing friction sees, is
      //   v = dz_b/dt = dh_A(c)/dt + dz_g/dt = N(c) . (dh0, dh1, dh2)/dt + dh_B/dt
      // (gears moving towards the block with the block still: gap A closes as
      // fast as gap B opens, v = 0). The friction acts on the block only
      // (rows 0-2); dF/dr_B = F'(v) enters column 3 of those rows.
      const double v = block_velocity(r);
      E.friction_force = friction_->force_n(v);
      const double dF = friction_->derivative_n_s_per_m(v);
      if constexpr (N == 3) {
        E.residual -= E.friction_force * friction_w_;
        E.damping -= dF * friction_w_ * friction_N_.transpose();
      } else {
        E.residual.template head<3>() -= E.friction_force * friction_w_;
        E.damping.template topLeftCorner<3, 3>() -= dF * friction_w_ * friction_N_.transpose();
        E.damping.col(3).template head<3>() -= dF * friction_w_;
      }
    }
    E.ok = true;
    return E;
  }

  // The EHD update of an implicit step: u of `step` from u_new (the
  // deformation of the pressures evaluated at u) by Anderson acceleration of
  // the fixed point u <- D(p(u)) (AndersonAccelerator, egm/ehd.hpp; b =
  // ehd_relaxation). The map must be a function of u alone: the implicit step
  // brings h to its equilibrium at the current u before each update (a
  // secant through iterates at different h blames u for what h did).
  // The relaxed fixed point alone converged at 0.82 per iteration on Case 1B
  // at 160 bar (a bending mode of gain ~+0.7) and stalled at 2-40 nm where a
  // thin corner's stiff local mode wants a small factor: one factor cannot
  // serve both, the multi-secant update can.
  void accelerate_deformation(int step, const Faces& un) {
    u_good_[step] = u_[step];  // the last deformation whose evaluation succeeded
    std::size_t n = 0;
    for (int g = 0; g < kFaces; ++g) {
      if (u_[step][g].size() != un[g].size()) u_[step][g].assign(un[g].size(), 0.0);
      n += un[g].size();
    }
    Eigen::VectorXd x(static_cast<Eigen::Index>(n)), f(static_cast<Eigen::Index>(n));
    Eigen::Index k = 0;
    for (int g = 0; g < kFaces; ++g)
      for (std::size_t c = 0; c < un[g].size(); ++c, ++k) {
        x[k] = u_[step][g][c];
        f[k] = un[g][c] - u_[step][g][c];
      }
    const Eigen::VectorXd next = ehd_history_[step].next(x, f);
    k = 0;
    for (int g = 0; g < kFaces; ++g)
      for (double& v : u_[step][g]) v = next[k++];
  }

  // Gap B of an asymmetric machine at `step`: the solid bearing's films of
  // both gears at the uniform rigid gap hb (rate rb) plus the gears' face
  // shaping (the gears are shaped alike on both faces), on gap A's grids: the
  // solid bearing's face is taken as the mirror image of the floating block's
  // (outline, grooves), and the mirrored problem (the gear turning the other
  // way seen from that side) is the same Reynolds problem. Boundary, groove
  // and tooth-space pressures as gap A's; the bushing's roughness and
  // contact law; with the elastic deformation, the solid bearing's and the
  // gears' B faces' (u_[step][2 + g], DeformationModel::displacement_gap_b,
  // iterated with gap A's in the EHD updates); with the thermal model, its
  // own film temperatures (T_[step][2 + g], solve_thermal) and, with the
  // thermal deformation, the solid bearing's and the B faces' (uT_[step][2 + g]).
  // Fills E's gap-B fields and the members damping_b_, film_stiffness_b_,
  // contact_stiffness_b_ (d F_B / d rate, d F_B / d h_B); false on a failed solve.
  bool eval_gap_b(int step, double hb, double rb, StepEval<N>& E) {
    const StepGeometry& sg = geometry(step);
    damping_b_ = film_stiffness_b_ = contact_stiffness_b_ = 0;
    E.h_min_b = std::numeric_limits<double>::infinity();
    double hsum = 0, asum = 0, film = 0, contact = 0;
    for (int g = 0; g < 2; ++g) {
      const GapGrid& gg = *sg.gg[g];
      const int n = gg.grid.cells();
      FilmProblem& pr = E.problem_b[g];
      const FilmProblem& pa = E.problem[g];
      pr.grid = pa.grid;
      pr.cell_patch = pa.cell_patch;
      pr.boundary_fraction = pa.boundary_fraction;
      pr.edge_xi_lo = pa.edge_xi_lo;
      pr.edge_xi_hi = pa.edge_xi_hi;
      pr.patch_pressure_pa = pa.patch_pressure_pa;
      pr.edge_xi_hi_pressure_pa = pa.edge_xi_hi_pressure_pa;
      pr.u_xi_m_per_s = pa.u_xi_m_per_s;
      pr.u_eta_m_per_s = pa.u_eta_m_per_s;
      pr.h_m.resize(n);
      pr.dhdt_m_per_s.resize(n);
      const std::vector<double>& ub = u_[step][2 + g];  // gap B's elastic deformation (EHD), if any
      const std::vector<double>& ubT = uT_[step][2 + g];  // and thermal
      const bool def = o_.deformation && ub.size() == static_cast<std::size_t>(n);
      const bool tdef = ubT.size() == static_cast<std::size_t>(n);
      for (int c = 0; c < n; ++c) {
        pr.h_m[c] = hb + sg.shape_h[g][c] + (def ? ub[c] : 0.0) + (tdef ? ubT[c] : 0.0);
        pr.dhdt_m_per_s[c] = rb + sg.shape_dhdt[g][c];
      }
      pr.fluid = d_.fluid;
      pr.temperature_k = op_.temperature_k;
      if (o_.thermal && T_[step][2 + g].size() == static_cast<std::size_t>(n)) pr.temperature_k_cell = T_[step][2 + g];
      pr.sigma1_m = d_.gears.roughness_rq_m;
      pr.sigma2_m = d_.bushing.roughness_rq_m;
      if (theta_b_[step][g].size() == static_cast<std::size_t>(n)) {
        pr.initial_theta = theta_b_[step][g];
        pr.initial_pressure_pa = p_b_[step][g];
      }
      E.film_b[g] = solve_film(pr, o_.film, &sg.mode_b[g], &sg.mode_b[g]);
      ++film_solves_;
      const FilmSolution& S = E.film_b[g];
      if (S.summary.ok() && o_.film.cavitation == CavitationModel::MassConserving) {
        theta_b_[step][g] = S.theta;
        p_b_[step][g] = S.p_pa;
      }
      if (!S.summary.ok()) {
        E.message = std::string("gap B (solid bearing), ") + (g == 0 ? "drive" : "driven") + " gear: " + S.summary.BriefReport();
        return false;
      }
      E.contact_p_b[g].assign(n, 0.0);
      for (int c = 0; c < n; ++c) {
        const double AL = gg.film_load_area_m2[c];  // as in eval(): the exact film part
        if (pr.cell_patch[c] != kFilmCell) {
          film += (S.p_pa[c] - op_.case_pressure_pa) * AL;
          continue;
        }
        const double A = pr.film_area(c);
        film += (S.p_pa[c] - op_.case_pressure_pa) * AL;
        damping_b_ += S.squeeze_response_pa[0][c] * AL;
        film_stiffness_b_ += S.gap_response_pa[0][c] * AL;
        if (contact_.active()) {
          double pc, dpc, ar;
          contact_.at(pr.h_m[c], &pc, &dpc, &ar);
          E.contact_p_b[g][c] = pc;
          contact += pc * AL;
          contact_stiffness_b_ += dpc * AL;
          if (pc > contact_threshold_) E.contact_area_b += A;
          E.contact_friction_power_b += d_.contact.friction_coefficient * pc * std::abs(pr.u_eta_m_per_s[c]) * A;
        }
        E.h_min_b = std::min(E.h_min_b, pr.h_m[c]);
        hsum += pr.h_m[c] * A;
        asum += A;
      }
    }
    E.h_avg_b = hsum / asum;
    E.contact_area_b /= asum;
    E.film_force_b = film;
    E.contact_force_b = contact;
    return true;
  }
  // The floating block's absolute axial velocity at its face centroid (see eval).
  double block_velocity(const Vec& r) const {
    if constexpr (N == 3) return friction_N_.dot(r);
    else return friction_N_.dot(r.template head<3>()) + r[3];
  }

  double norm(const Vec& R) const { return R.cwiseQuotient(scale_).template lpNorm<Eigen::Infinity>(); }
  // the bushing's (rows 0-2) and, N = 4, the gears' (row 3) relative residuals
  double block_norm(const Vec& R) const {
    return R.template head<3>().cwiseQuotient(scale_.template head<3>()).template lpNorm<Eigen::Infinity>();
  }
  double gear_norm(const Vec& R) const { return N == 4 ? std::abs(R[N - 1]) / scale_[N - 1] : 0.0; }

  // One implicit (backward Euler) step from h_prev to the state at `step`'s end.
  // h on entry: the predictor; on return: the state at the end of the step.
  bool implicit_step(int step, double dt, const Vec& h_prev, Vec& h, StepEval<N>& E, int* iters, std::string* msg) {
    // Newton on h at the current deformation u; once h is in equilibrium
    // there, u moves (accelerate_deformation) and Newton resumes. Done when
    // both the balance and u hold.
    reset_ehd_acceleration(step);
    const bool ehd = o_.deformation && o_.elastic;
    // a failed step leaves the deformation it started from (its retries as
    // substeps start there, not from an iterate that failed)
    const Faces u_entry = ehd ? u_[step] : Faces{};
    auto fail = [&]() {
      if (ehd) u_[step] = u_entry;
      return false;
    };
    int newton = 0, updates = 0, retreats = 0, backtracks = 0;
    Vec last_dh = Vec::Zero();  // the last Newton correction (zero after an EHD update)
    for (int it = 0;; ++it) {
      const Vec r = (h - h_prev) / dt;
      E = eval(step, h, r, false);
      *iters = it + 1;
      if (!E.ok) {
        // A failed evaluation after a correction: the correction went too far
        // (a film solve that cannot converge where a corner of the gap has
        // nearly closed, a film pressure beyond 1 GPa): take half of it back.
        if (last_dh.template lpNorm<Eigen::Infinity>() > 0 && backtracks < kStepBacktracks) {
          last_dh *= 0.5;
          h -= last_dh;
          ++backtracks;
          continue;
        }
        if (updates > 0 && retreats < kEhdRetreats && retreat_deformation(step)) { ++retreats; newton = 0; continue; }
        *msg = E.message;
        return fail();
      }
      const bool balanced = norm(E.residual) <= o_.step_tolerance;
      const bool settled = !ehd || E.deformation_change <= o_.ehd_tolerance_m;
      if (balanced && settled) return true;
      if (balanced || newton >= o_.max_step_iterations) {
        if (!balanced || updates >= o_.max_ehd_iterations) break;
        accelerate_deformation(step, E.u_new);
        ++updates;
        newton = 0;
        last_dh.setZero();
        continue;
      }
      ++newton;
      // J = dR/dh + (1/dt) dR/dr
      const Mat J = E.film_stiffness + E.contact_stiffness + E.damping / dt;
      Vec dh = J.fullPivLu().solve(-E.residual);
      // keep the smallest film thickness from collapsing in one step
      const double hmin = std::max(E.gap_min(), 1e-9);
      double worst;
      if constexpr (N == 3) worst = std::max({-dh[0], -dh[1], -dh[2], 0.0});
      else worst = std::max({-dh[0], -dh[1], -dh[2], -dh[3], 0.0});
      if (worst > 0.5 * hmin + 2 * sigma_) dh *= (0.5 * hmin + 2 * sigma_) / worst;
      h += dh;
      last_dh = dh;
      // A correction this small is accepted without a new evaluation (the
      // linearised step is then exact to far below the step tolerance).
      if (dh.template lpNorm<Eigen::Infinity>() < kAcceptCorrection * std::max(hmin, sigma_)) {
        if (settled) return true;
        if (updates >= o_.max_ehd_iterations) break;
        accelerate_deformation(step, E.u_new);
        ++updates;
        newton = 0;
        last_dh.setZero();
      }
    }
    char b[240];
    if (ehd && updates >= o_.max_ehd_iterations)
      std::snprintf(b, sizeof b, "step at %.2f deg: the deformation did not settle in %d EHD updates (change %.2e m, "
                    "tolerance %.1e m)", geometry(step).phi * 180 / kPi, updates, E.deformation_change, o_.ehd_tolerance_m);
    else
      std::snprintf(b, sizeof b, "step at %.2f deg did not reach equilibrium in %d iterations (residual %.2e)",
                    geometry(step).phi * 180 / kPi, o_.max_step_iterations, norm(E.residual));
    *msg = b;
    return fail();
  }

  // Energy equation of both gears' films of an evaluated step (docs/model.md
  // §10); N = 4: gap B's too (out[2 + g]; the solid bearing is of the
  // bushing's material, so the same walls).
  bool solve_thermal(const StepEval<N>& E, Thermals& out, std::string* msg) {
    const auto t0 = Clock::now();
    bool ok = true;
    for (int f = 0; f < kFaces; ++f) {
      const int g = f % 2;
      const bool gap_b = f >= 2;
      const FilmProblem& pr = gap_b ? E.problem_b[g] : E.problem[g];
      const FilmSolution& S = gap_b ? E.film_b[g] : E.film[g];
      const std::vector<double>& pc = gap_b ? E.contact_p_b[g] : E.contact_p[g];
      std::vector<double> heat;
      if (contact_.active()) {
        heat.assign(pc.size(), 0.0);
        for (std::size_t c = 0; c < heat.size(); ++c)
          heat[c] = d_.contact.friction_coefficient * pc[c] * std::abs(pr.u_eta_m_per_s[c]);
      }
      const ThermalProblem tp =
          make_gap_thermal_problem(d_, op_, pr, S, o_.film, heat.empty() ? nullptr : &heat, o_.thermal_options);
      out[f] = solve_film_temperature(tp, o_.thermal_options);
      if (!gap_b) {
        bushing_conductance_ = tp.bushing_conductance_w_per_m2k;
        gear_conductance_ = tp.gear_conductance_w_per_m2k;
      }
      if (!out[f].ok()) {  // the first failure is the one reported
        if (ok)
          *msg = std::string(gap_b ? "gap B (solid bearing), " : "") + (g == 0 ? "drive" : "driven") +
                 " gear thermal: " + out[f].message;
        ok = false;
      }
    }
    thermal_time_ += std::chrono::duration<double>(Clock::now() - t0).count();
    return ok;
  }
  // Replace step s's temperature fields by the solutions' film temperatures
  // (non-film cells keep the inlet value); returns the max change (K).
  double set_temperature(int step, const Thermals& T, double relax = 1.0) {
    double dT = 0;
    for (int f = 0; f < kFaces; ++f) {
      const GapGrid& gg = *geometry(step).gg[f % 2];
      const std::size_t n = gg.cell_patch.size();
      std::vector<double>& cur = T_[step][f];
      if (cur.size() != n) cur.assign(n, op_.temperature_k);
      for (std::size_t c = 0; c < n; ++c) {
        if (gg.cell_patch[c] != kFilmCell || !std::isfinite(T[f].temperature_k[c])) continue;
        dT = std::max(dT, std::abs(T[f].temperature_k[c] - cur[c]));
        cur[c] += relax * (T[f].temperature_k[c] - cur[c]);
      }
    }
    return dT;
  }
  double thermal_time() const { return thermal_time_; }
  // The unrelaxed change set_temperature(step, T) would make, cell by cell
  // (film cells, in its order), appended to r.
  void append_temperature_change(int step, const Thermals& T, std::vector<double>* r) {
    for (int f = 0; f < kFaces; ++f) {
      const GapGrid& gg = *geometry(step).gg[f % 2];
      const std::vector<double>& cur = T_[step][f];
      for (std::size_t c = 0; c < gg.cell_patch.size(); ++c) {
        if (gg.cell_patch[c] != kFilmCell || !std::isfinite(T[f].temperature_k[c])) continue;
        r->push_back(T[f].temperature_k[c] - (cur.size() == gg.cell_patch.size() ? cur[c] : op_.temperature_k));
      }
    }
  }

  // Thermal deformation: heat fluxes into the solids of the steps of one
  // update round, then the new face temperature rises and displacements.
  // N = 4: gap B's films heat the solid bearing's face and the gears' B faces
  // (faces 2, 3), as gap A's the block's and the A faces.
  void add_solid_heat(const StepEval<N>& E, int step, const Thermals& T) {
    if (!thermal_deformation()) return;
    for (int f = 0; f < kFaces; ++f) {
      const int g = f % 2, gap = f / 2;
      const PanelGrid& F = bearing_face(gap);
      const FilmProblem& pr = gap == 0 ? E.problem[g] : E.problem_b[g];
      const GapGrid& gg = *geometry(step).gg[g];
      const StructuredGrid& G = gg.grid;
      if (qg_sum_[f].size() != static_cast<std::size_t>(G.n_xi())) {
        qg_sum_[f].assign(G.n_xi(), 0.0);
        ag_sum_[f].assign(G.n_xi(), 0.0);
      }
      for (int c = 0; c < G.cells(); ++c) {
        const int pch = gg.cell_patch[c];
        const bool film = pch == kFilmCell;
        // gear material: film cells and those under the grooves (no film heat there)
        if (!film && !(pch >= 0 && gg.patches[pch].kind == PatchKind::Groove)) continue;
        const int i = c % G.n_xi();
        const double A = film ? pr.film_area(c) : G.area(i);
        ag_sum_[f][i] += A;
        if (!film) continue;
        if (std::isfinite(T[f].gear_heat_flux_w_per_m2[c])) qg_sum_[f][i] += T[f].gear_heat_flux_w_per_m2[c] * A;
        const int k = F.locate(gg.centre_bushing_m[c]);
        if (k >= 0 && std::isfinite(T[f].bushing_heat_flux_w_per_m2[c]))
          qb_sum_[gap][k] += T[f].bushing_heat_flux_w_per_m2[c] * A;
      }
    }
    ++heat_steps_;
  }
  // The film thickness's range over both gears' films of a step's evaluation
  // (gap A, or gap B's), with the film's boundary (film_thickness_range, the
  // gear's shaping held): the metrics' h min and max, for the recorded steps.
  FilmThicknessRange film_range(const StepEval<N>& E, int step, bool gap_b) const {
    FilmThicknessRange r{std::numeric_limits<double>::infinity(), -std::numeric_limits<double>::infinity()};
    for (int g = 0; g < 2; ++g) {
      const FilmThicknessRange f = film_thickness_range(gap_b ? E.problem_b[g] : E.problem[g], steps_[step].shape_h[g]);
      r.min_m = std::min(r.min_m, f.min_m);
      r.max_m = std::max(r.max_m, f.max_m);
    }
    return r;
  }
  // The face panels of gap `gap`'s bearing: the block's (gap A) or the solid bearing's (gap B).
  const PanelGrid& bearing_face(int gap) const {
    return gap == 0 ? o_.deformation->bushing().face : o_.deformation->solid_bearing()->face;
  }
  // Face temperature rises from the accumulated fluxes (relaxed), the
  // displacements at every step; returns the largest change of a cell's
  // thermal displacement (m). Resets the accumulators. closure: the largest
  // closing change of a film cell (any gap).
  // With apply false: only the change the update would make (unrelaxed), nothing changed.
  double update_thermal_deformation(double relax, Metrics* m, double* closure = nullptr, bool apply = true) {
    if (closure) *closure = 0;
    if (!thermal_deformation() || heat_steps_ == 0) return 0;
    if (!apply) relax = 1;
    const PanelGrid& Gp = o_.deformation->gear().face;
    const double kb = bushing_conductance_ > 0 ? 1 / bushing_conductance_ : 0.0;
    const double kg = gear_conductance_ > 0 ? 1 / gear_conductance_ : 0.0;
    std::array<Eigen::VectorXd, kGaps> nb = dTb_;
    std::array<Eigen::VectorXd, kFaces> ng = dTg_;
    for (int gap = 0; gap < kGaps; ++gap) {
      const PanelGrid& F = bearing_face(gap);
      for (int k = 0; k < F.panels(); ++k) {
        const double rise = qb_sum_[gap][k] / (F.area_m2[k] * heat_steps_) * kb;
        nb[gap][k] += relax * (rise - nb[gap][k]);
      }
      qb_sum_[gap].setZero();
    }
    for (int f = 0; f < kFaces; ++f) {
      const StructuredGrid& G = geometry(0).gg[f % 2]->grid;
      std::vector<double> ring(G.n_xi(), 0.0);
      for (int i = 0; i < G.n_xi(); ++i)
        if (i < static_cast<int>(ag_sum_[f].size()) && ag_sum_[f][i] > 0) ring[i] = qg_sum_[f][i] / ag_sum_[f][i] * kg;
      for (int k = 0; k < Gp.panels(); ++k) {
        const double r = Gp.centre_m[k].norm();
        const auto it = std::upper_bound(G.xi_faces.begin(), G.xi_faces.end(), r);
        const int i = std::clamp(static_cast<int>(it - G.xi_faces.begin()) - 1, 0, G.n_xi() - 1);
        ng[f][k] += relax * (ring[i] - ng[f][k]);
      }
      qg_sum_[f].assign(qg_sum_[f].size(), 0.0);
      ag_sum_[f].assign(ag_sum_[f].size(), 0.0);
    }
    heat_steps_ = 0;
    double change = 0;
    for (int s = 0; s < o_.steps_per_period; ++s) {
      const StepGeometry& sg = geometry(s);
      for (int gap = 0; gap < kGaps; ++gap) {
        std::array<std::vector<double>, 2> un;
        const std::array<const GapGrid*, 2> grids{sg.gg[0].get(), sg.gg[1].get()};
        if (gap == 0)
          o_.deformation->thermal_displacement(grids, nb[0], {ng[0], ng[1]}, un);
        else
          o_.deformation->thermal_displacement_gap_b(grids, nb[1], {ng[2], ng[3]}, un);
        for (int g = 0; g < 2; ++g) {
          std::vector<double>& cur = uT_[s][2 * gap + g];
          for (std::size_t c = 0; c < un[g].size(); ++c) {
            const double du = un[g][c] - (cur.empty() ? 0.0 : cur[c]);
            change = std::max(change, std::abs(du));
            if (closure && geometry(s).gg[g]->cell_patch[c] == kFilmCell) *closure = std::max(*closure, -du);
          }
          if (apply) cur = std::move(un[g]);
        }
      }
    }
    if (!apply) return change;
    dTb_ = nb;
    dTg_ = ng;
    m->bushing_face_rise_max_k = dTb_[0].size() ? dTb_[0].maxCoeff() : 0.0;
    m->gear_face_rise_max_k = std::max(dTg_[0].size() ? dTg_[0].maxCoeff() : 0.0, dTg_[1].size() ? dTg_[1].maxCoeff() : 0.0);
    m->thermal_deformation_change_m = change;
    return change;
  }
  const std::vector<Faces>& thermal_deformation_field() const { return uT_; }
  // The gear-grid cells gear g turns through in `steps` march steps (signed
  // with its rotation): how far a bushing-fixed field moves in its frame.
  int turn_cells(int g, const StructuredGrid& G, int steps) const {
    const int cps = G.n_eta / pair_.gear().teeth() / o_.steps_per_period;
    return (pair_.angular_velocity(g, 1.0) > 0 ? 1 : -1) * steps * cps;
  }
  // A step's first JFO solve starts from the nearest step's solution (the
  // last before it in the period, else the first after it), its film fraction
  // and pressure turned with the gear as copy_temperature turns a field: a
  // full warm start (no full-film solve first), which the film solver
  // abandons for the full-film start if it does not converge from there.
  // Cold, a step's first solve took ~3x a warm one (Case 1B: 30 against 10 ms,
  // 32 of an evaluation's 110 solves). False if no step has a solution yet.
  bool turned_film_guess(int to, int g, std::vector<double>* theta, std::vector<double>* p) const {
    const int nsteps = o_.steps_per_period;
    int from = -1;
    for (int s = to - 1; s >= 0 && from < 0; --s)
      if (!theta_[s][g].empty()) from = s;
    for (int s = to + 1; s < nsteps && from < 0; ++s)
      if (!theta_[s][g].empty()) from = s;
    if (from < 0) return false;
    const GapGrid& gt = *steps_[to].gg[g];
    const StructuredGrid& G = gt.grid;
    const std::vector<double>& ts = theta_[from][g];
    const std::vector<double>& ps = p_[from][g];
    if (ts.size() != static_cast<std::size_t>(G.cells()) || ps.size() != ts.size()) return false;
    const int shift = turn_cells(g, G, to - from);
    turned(ts, G, shift, theta);
    turned(ps, G, shift, p);
    return true;
  }
  // A per-cell field of the gear grid G turned by `shift` cells in eta.
  static void turned(const std::vector<double>& src, const StructuredGrid& G, int shift, std::vector<double>* dst) {
    dst->resize(src.size());
    for (int j = 0; j < G.n_eta; ++j) {
      const int jn = ((j - shift) % G.n_eta + G.n_eta) % G.n_eta;
      for (int i = 0; i < G.n_xi(); ++i) (*dst)[G.index(i, jn)] = src[G.index(i, j)];
    }
  }

  // Step `to`'s temperature from step `from`'s, turned with the gear: a
  // bushing-fixed field seen from the gear frame moves against the rotation
  // by the cells the gear turns between the two steps.
  void copy_temperature(int to, int from) {
    for (int f = 0; f < kFaces; ++f) {
      const int g = f % 2;
      const GapGrid& gt = *geometry(to).gg[g];
      const StructuredGrid& G = gt.grid;
      const std::vector<double>& src = T_[from][f];
      if (src.size() != static_cast<std::size_t>(G.cells())) continue;
      std::vector<double>& dst = T_[to][f];
      turned(src, G, turn_cells(g, G, to - from), &dst);
      for (int c = 0; c < G.cells(); ++c)
        if (gt.cell_patch[c] != kFilmCell) dst[c] = op_.temperature_k;
    }
  }

  // Step `to`'s elastic deformation from step `from`'s, turned with the gear
  // like copy_temperature (the bushing's bending, bushing-fixed, dominates
  // it). A film cell of `to` whose turned source is not a film cell (a groove
  // or outline edge has moved across it) takes the nearest film cell of its
  // row in `from`. Does nothing without a deformation at `from`.
  void copy_deformation(int to, int from) {
    for (int f = 0; f < kFaces; ++f) {
      const int g = f % 2;  // (gap B's faces on gap A's grids)
      const GapGrid& gt = *geometry(to).gg[g];
      const GapGrid& gf = *geometry(from).gg[g];
      const StructuredGrid& G = gt.grid;
      const std::vector<double>& src = u_[from][f];
      if (src.size() != static_cast<std::size_t>(G.cells())) continue;
      const int shift = turn_cells(g, G, to - from);
      std::vector<double>& dst = u_[to][f];
      dst.assign(G.cells(), 0.0);
      for (int j = 0; j < G.n_eta; ++j)
        for (int i = 0; i < G.n_xi(); ++i) {
          const int jn = ((j - shift) % G.n_eta + G.n_eta) % G.n_eta;
          if (gt.cell_patch[G.index(i, jn)] != kFilmCell) continue;
          int js = j;
          for (int k = 1; gf.cell_patch[G.index(i, js)] != kFilmCell && k < G.n_eta; ++k) {
            const int a = ((j + k) % G.n_eta + G.n_eta) % G.n_eta, b = ((j - k) % G.n_eta + G.n_eta) % G.n_eta;
            js = gf.cell_patch[G.index(i, a)] == kFilmCell ? a : b;
            if (gf.cell_patch[G.index(i, js)] != kFilmCell) js = j;
            else break;
          }
          dst[G.index(i, jn)] = src[G.index(i, js)];
        }
    }
  }
  bool has_deformation(int step) const { return !u_[step][0].empty(); }

  // What the steps carry from one period to the next (MarchState): each
  // step's elastic deformation, temperatures and thermal deformation, and
  // the face temperature rises behind the thermal deformation.
  void export_fields(MarchState* st) const {
    const int nsteps = o_.steps_per_period;
    st->elastic_deformation_m.assign(nsteps, {});
    st->film_temperature_k.assign(nsteps, {});
    st->thermal_deformation_m.assign(nsteps, {});
    for (int s = 0; s < nsteps; ++s)
      for (int f = 0; f < kFaces; ++f) {
        st->elastic_deformation_m[s][f] = u_[s][f];
        st->film_temperature_k[s][f] = T_[s][f];
        st->thermal_deformation_m[s][f] = uT_[s][f];
      }
    for (int gap = 0; gap < kGaps; ++gap) st->bearing_face_rise_k[gap].assign(dTb_[gap].begin(), dTb_[gap].end());
    for (int f = 0; f < kFaces; ++f) st->gear_face_rise_k[f].assign(dTg_[f].begin(), dTg_[f].end());
  }
  // The same back, for a restart; "" if it fits this march, else why not.
  std::string import_fields(const MarchState& st) {
    const int nsteps = o_.steps_per_period;
    for (const auto* field : {&st.elastic_deformation_m, &st.film_temperature_k, &st.thermal_deformation_m})
      if (static_cast<int>(field->size()) != nsteps)
        return "the state has " + std::to_string(field->size()) + " steps per period, the options " + std::to_string(nsteps);
    for (int s = 0; s < nsteps; ++s)
      for (int f = 0; f < 4; ++f) {
        const std::size_t cells = f < kFaces ? geometry(s).gg[f % 2]->grid.cells() : 0;
        for (const auto* field : {&st.elastic_deformation_m, &st.film_temperature_k, &st.thermal_deformation_m}) {
          const std::size_t k = (*field)[s][f].size();
          if (k != 0 && k != cells) return "a step's field has " + std::to_string(k) + " cells, its grid " + std::to_string(cells);
        }
      }
    for (int gap = 0; gap < kGaps; ++gap)
      if (st.bearing_face_rise_k[gap].size() != static_cast<std::size_t>(dTb_[gap].size()))
        return "the bearing's face temperature rises do not fit its panels (another model?)";
    for (int f = 0; f < kFaces; ++f)
      if (st.gear_face_rise_k[f].size() != static_cast<std::size_t>(dTg_[f].size()))
        return "the gears' face temperature rises do not fit their panels (another model?)";
    for (int s = 0; s < nsteps; ++s)
      for (int f = 0; f < kFaces; ++f) {
        if (o_.deformation && o_.elastic) u_[s][f] = st.elastic_deformation_m[s][f];
        if (o_.thermal) T_[s][f] = st.film_temperature_k[s][f];
        if (thermal_deformation()) uT_[s][f] = st.thermal_deformation_m[s][f];
      }
    for (int gap = 0; gap < kGaps; ++gap)
      dTb_[gap] = Eigen::Map<const Eigen::VectorXd>(st.bearing_face_rise_k[gap].data(), dTb_[gap].size());
    for (int f = 0; f < kFaces; ++f)
      dTg_[f] = Eigen::Map<const Eigen::VectorXd>(st.gear_face_rise_k[f].data(), dTg_[f].size());
    return "";
  }
  // After an EHD update whose evaluation failed (a film solve that does not
  // converge where the update closed a corner of the gap): go half way back
  // to the last deformation that evaluated, and restart the acceleration
  // from there. False once there is nothing to go back to.
  // Back to the deformation before the last update (the last one evaluated).
  void undo_deformation_update(int step) {
    if (!u_good_[step][0].empty()) u_[step] = u_good_[step];
  }
  bool retreat_deformation(int step) {
    if (u_good_[step][0].empty()) return false;
    for (int g = 0; g < kFaces; ++g)
      for (std::size_t c = 0; c < u_[step][g].size(); ++c) u_[step][g][c] = 0.5 * (u_[step][g][c] + u_good_[step][g][c]);
    ehd_history_[step].reset();
    return true;
  }
  // a new iteration (an implicit step, a settling) starts its EHD relaxation afresh
  void reset_ehd_acceleration(int step) {
    ehd_history_[step].reset();
    for (auto& v : u_good_[step]) v.clear();
  }

  const GearPair& pair() const { return pair_; }
  // casing friction at rates r (0 without): at the step's final rates, which a
  // last small Newton correction may have moved from the evaluated ones
  double friction_force(const Vec& r) const { return friction_ ? friction_->force_n(block_velocity(r)) : 0.0; }
  // (1, y, x) of the point the casing friction acts at (zero without it)
  const Vec3& friction_lever() const { return friction_w_; }
  double dt() const { return dt_; }
  double period() const { return period_s_; }
  int film_solves() const { return film_solves_; }
  const Vec3& balance() const { return balance_; }
  const std::vector<Faces>& deformation() const { return u_; }
  double sigma() const { return sigma_; }
  StepGeometry& step_geometry(int s) { return steps_[s]; }

 private:
  const Design& d_;
  OperatingCondition op_;
  ModelOptions o_;
  GearPair pair_;
  Plane plane_;
  double sigma_ = 0;
  std::unique_ptr<ContactLaw> law_;
  ContactTable contact_;
  std::optional<StribeckFriction> friction_;  // bearing block with [bushing.friction]
  Vec3 friction_N_ = Vec3::Zero(), friction_w_ = Vec3::Zero();  // plane weights and (1, y, x) of the face centroid
  Vec3 balance_;
  Vec scale_;
  double damping_b_ = 0, film_stiffness_b_ = 0, contact_stiffness_b_ = 0;  // gap B, of the last eval
  double omega_ = 0, period_s_ = 0, dt_ = 0, contact_threshold_ = 0;
  std::vector<StepGeometry> steps_;
  std::vector<Faces> u_;  // EHD deformation per step of the period (N = 4: gap B's too)
  std::vector<AndersonAccelerator> ehd_history_;  // of the EHD update, per step
  std::vector<Faces> u_good_;  // u before the last EHD update, per step
  std::vector<std::array<std::vector<double>, 2>> theta_;  // last JFO fluid fraction per step (warm starts)
  std::vector<std::array<std::vector<double>, 2>> theta_b_;  // the same for gap B (asymmetric)
  std::vector<std::array<std::vector<double>, 2>> p_, p_b_;  // and their pressures (every cell), with them
  std::vector<Faces> T_;  // film temperature per step of the period (thermal; N = 4: gap B's films too)
  double thermal_time_ = 0;
  // thermal deformation: per step displacements; the fluxes of the current
  // round (bushing face panels, W; gear rings, W and m^2); face rises (K)
  std::vector<Faces> uT_;
  std::array<Eigen::VectorXd, kGaps> qb_sum_, dTb_;  // per gap's bearing (N = 4: the solid bearing's at 1)
  std::array<std::vector<double>, kFaces> qg_sum_, ag_sum_;
  std::array<Eigen::VectorXd, kFaces> dTg_;
  int heat_steps_ = 0;
  double bushing_conductance_ = 0, gear_conductance_ = 0;
  int film_solves_ = 0;
};

}  // namespace

// The evaluation with an N-dimensional state (N = 3 symmetric, N = 4 asymmetric; see Marcher).
template <int N>
Result evaluate_n(const Design& d, const OperatingCondition& op, const ModelOptions& o) {
  using Vec = VecN<N>;
  using Mat = MatN<N>;
  const auto t0 = Clock::now();
  Result res;
  std::string err;
  if (!o.IsValid(&err)) { res.message = "options: " + err; return res; }
  if (!(op.speed_rad_per_s > 0)) { res.message = "operating condition: speed must be > 0"; return res; }
  try {
    if constexpr (N == 4) {
      if (o.initial_state && !(std::isfinite(o.initial_state->hb_m) && o.initial_state->hb_m > 0 &&
                               std::isfinite(o.initial_state->dhb_m_per_s))) {
        res.message = "options: initial_state: an asymmetric machine needs a finite solid-side gap hb > 0 and rate";
        return res;
      }
      if (o.deformation && !o.deformation->solid_bearing()) {
        res.message = "options: deformation: the structure model has no solid bearing (build it from this asymmetric design)";
        return res;
      }
    }
    Marcher<N> M(d, op, o);
    const int nsteps = o.steps_per_period;
    // where the march starts: a restart's state, the given initial state, or the uniform gap
    const std::optional<BushingState> start = o.restart ? std::optional<BushingState>(o.restart->bushing) : o.initial_state;
    if (o.restart) {
      const std::string why = M.import_fields(*o.restart);
      if (!why.empty()) { res.message = "options: restart: " + why; return res; }
    }
    // the quasi-static settling before the march (not from a restart, which is where a march stopped)
    const bool settle = o.quasi_static_start && !o.restart;
    Vec h_start;
    h_start.template head<3>() = start ? Vec3(start->h0_m, start->h1_m, start->h2_m) : Vec3::Constant(o.initial_gap_m);
    if constexpr (N == 4) h_start[3] = start ? start->hb_m : o.initial_gap_m;
    Vec h = h_start;
    Mat B = Mat::Zero();
    Vec last_G = Vec::Zero(), last_start = Vec::Zero();
    // line search on the period map: the last accepted start, its residual and the correction taken from it
    double accepted_gnorm = std::numeric_limits<double>::infinity();
    Vec accepted_start = Vec::Zero(), accepted_step = Vec::Zero();
    int halvings = 0;
    double lm_damping = kLmDamping;  // the period-map step's damping, relative to |B|
    Vec last_period_G = Vec::Zero();  // h_end - h_start of the last period marched
    double thermal_omega = std::sqrt(o.thermal_relaxation);
    // the temperature (and thermal shape) fields: how many updates were
    // applied, and which of them the accepted start's period was marched with
    int thermal_version = 0, accepted_version = -1, last_version = -1;
    std::vector<double> aitken_r;  // the last period's temperature changes (Aitken)
    bool thermal_frozen = false;
    std::vector<StepRecord> period;
    // the period's solved films (gap A's two gears, then gap B's), kept for
    // the mesh zones' refinement of the leakage power once the period is the last
    std::vector<std::array<std::pair<FilmProblem, FilmSolution>, 4>> period_films;
    StepEval<N> E;
    // Phase 1: the period-averaged quasi-static equilibrium (rates zero) on a
    // quarter of the steps, by pseudo-transient continuation: backward-Euler
    // steps of the averaged motion (C/dtau + K) dh = -R with dtau doubling
    // while the residual does not grow, i.e. the physical
    // settling of the bushing at first and Newton's method at the end. At the
    // periodic steady state the mean squeeze load is small, so this lands
    // close to it.
    const int stride = nsteps % 4 == 0 ? nsteps / 4 : 1;
    const double navg = static_cast<double>(nsteps / stride);
    // Thermal: settle, solve the temperature at every step at the settled
    // state (quasi-static), settle again, until the temperatures change less
    // than the tolerance (or max_thermal_settling rounds).
    const int rounds = !settle ? 0 : o.thermal ? o.max_thermal_settling : 1;
    std::vector<StepEval<N>> settled(nsteps);  // the settling steps' last evaluations (thermal)
    for (int round = 0; round < rounds; ++round) {
    // after a temperature update the state is near its equilibrium: start
    // with a long pseudo step (Newton-like) instead of the physical settling
    double dtau = round == 0 ? M.period() : 64 * M.period(), last_norm = -1;
    // The long approach from the uniform start (the clipped steps of the
    // physical settling) is taken on one step of the period (the last of
    // the settling set) instead of the average of four: a quarter of the film
    // solves. Its equilibrium differs from the average's by the load's
    // fluctuation over the period, so the settling goes on to the average
    // once one step's residual is below kCoarseSettling (or at once after a
    // temperature update, which starts near the equilibrium). Not with
    // elastic deformation: the settling relaxes the deformation of the steps
    // it evaluates, and the elastic bushing has more than one equilibrium
    // (Case 1B 100 bar 1000 rpm: 17.2 W with T1 thin, 12.3 W with T2 thin):
    // settled this way it landed on the other one.
    bool coarse = round == 0 && stride > 1 && !(o.deformation && o.elastic);
    for (int it = 0; it < 60; ++it) {
      Vec Rbar = Vec::Zero();
      Mat Kbar = Mat::Zero(), Cbar = Mat::Zero();
      double hmin = 1e9;
      bool ok = true;
      const int first = coarse ? nsteps - 1 : stride - 1;
      const double nset = coarse ? 1.0 : navg;
      for (int s = first; s < nsteps; s += stride) {
        StepEval<N> Es = M.eval(s, h, Vec::Zero());
        if (!Es.ok) { ok = false; break; }
        if (o.thermal) settled[s] = Es;
        Rbar += Es.residual / nset;
        Kbar += (Es.film_stiffness + Es.contact_stiffness) / nset;
        Cbar += Es.damping / nset;
        hmin = std::min(hmin, Es.gap_min());
      }
      if (!ok) {  // back off towards the last good state with a smaller pseudo step
        h = 0.5 * (h + h_start);
        dtau *= 0.25;
        continue;
      }
      h_start = h;
      const double nrm = M.norm(Rbar);
      if (coarse && nrm <= kCoarseSettling) {  // on to the period average from here
        coarse = false;
        last_norm = -1;
        // near its equilibrium now: Newton-like steps, as after a temperature
        // update (Case 1B 100 bar 1000 rpm: 3 settling rounds of the average
        // instead of 4, 8 film solves fewer)
        dtau = std::max(dtau, 64 * M.period());
        --it;
        continue;
      }
      if (h.maxCoeff() > kLiftOffGap_m && Rbar[0] > 0) {
        char b[240];
        std::snprintf(b, sizeof b, "no equilibrium: the bushing lifts off (gap beyond %.0f um and the face load still "
                      "exceeds the balance force by %.3g N); a larger HP balance area is needed", kLiftOffGap_m * 1e6,
                      Rbar[0]);
        res.status = EvalStatus::Failed;
        res.message = b;
        res.film_solves = M.film_solves();
        res.wall_time_in_seconds = std::chrono::duration<double>(Clock::now() - t0).count();
        return res;
      }
      // Balanced, and in state too: with the elastic faces the equilibrium has
      // a nearly force-free tilt mode (Case 1B, 100 bar: h0 down and h2 up by
      // 1 um change the load by < 1 N, ~1e-4 of the balance force), along
      // which a small residual still leaves the state far from its root
      // (refine 1: settled at h0 4.6 instead of 5.8 um, and the march did not
      // find the periodic state in 10 periods). Also ask Newton's correction
      // to be below the periodic tolerance (of the mean gap).
      if (nrm <= o.step_tolerance) {
        const Vec dn = Kbar.fullPivLu().solve(-Rbar);
        if (!dn.allFinite() || dn.template lpNorm<Eigen::Infinity>() <= o.periodic_tolerance * h.template head<3>().mean())
          break;
        dtau = std::max(dtau, 64 * M.period());  // near the root: Newton-like steps
      }
      // grow the pseudo step while the residual does not blow up
      if (last_norm > 0) dtau *= nrm < 1.5 * last_norm ? 2.0 : 0.25;
      last_norm = nrm;
      if constexpr (N == 4) {
        // Gap B is uniform (rigid, unshaped): until its asperities touch, its load is what the
        // boundary pressures impose (no wedge), the same at any h_B, and its
        // computed stiffness d F_B / d h_B is noise that may take either sign.
        // With the wrong sign (K33 against the squeeze term C33) the long
        // pseudo steps would march h_B away from the equilibrium (tested:
        // Case 2, 62 bar, from 5 to 13.5 um, where gap B's contact takes the
        // load at 1.2 um); drop it there, so that h_B moves as the settling
        // motion (squeeze-limited, clipped by lim) until contact gives it a
        // stiffness. (The settling only: the march's steps are dominated by
        // C / dt.)
        if (Kbar(3, 3) * Cbar(3, 3) < 0) Kbar(3, 3) = 0;
      }
      Vec dh = (Cbar / dtau + Kbar).fullPivLu().solve(-Rbar);
      if (!dh.allFinite()) break;
      const double lim = 0.5 * std::max(hmin, M.sigma());
      if (dh.template lpNorm<Eigen::Infinity>() > lim) dh *= lim / dh.template lpNorm<Eigen::Infinity>();
      h += dh;
      if (o.on_progress) o.on_progress(std::min(0.2, 0.01 * (it + 1)), "settling the bushing");
    }
    if (!o.thermal) break;
    // (only the settling steps: the others get theirs turned from the
    // nearest settling step below, and their own from the first period)
    double dT = 0;
    for (int s = stride - 1; s < nsteps; s += stride) {
      const StepEval<N>& Es = settled[s];  // evaluated at the settled state
      typename Marcher<N>::Thermals Ts;
      std::string msg;
      if (!Es.ok || !M.solve_thermal(Es, Ts, &msg)) { dT = 0; break; }  // the march reports what fails
      dT = std::max(dT, M.set_temperature(s, Ts, round == 0 ? 1.0 : std::sqrt(o.thermal_relaxation)));
      M.add_solid_heat(Es, s, Ts);
    }
    // a new thermal shape closes the gap in places: start the next settling
    // from the bushing lifted by the largest closure (no cell thinner than
    // before), and let the settling close it again
    double closure = 0;
    M.update_thermal_deformation(round == 0 ? 1.0 : std::sqrt(o.thermal_relaxation), &res.metrics, &closure);
    // both gaps' planes by the largest closure of either (on purpose: a
    // lift of both only opens the gaps, which the settling closes again)
    h.template head<3>() += Vec3::Constant(closure);
    if constexpr (N == 4) h[3] += closure;
    h_start = h;
    res.metrics.thermal_updates++;
    res.metrics.temperature_change_k = dT;
    if (o.on_progress) o.on_progress(0.2, "thermal settling, change " + std::to_string(dT) + " K");
    // the march's once-per-period updates finish the coupling
    if (dT <= 4 * o.thermal_tolerance_k) break;
    }
    if (o.thermal && stride > 1 && settle) {
      // the other steps: from the nearest settling step, turned with the gear,
      // then one quasi-static solve of their own at the settled state
      for (int s = 0; s < nsteps; ++s)
        if ((s + 1) % stride != 0) M.copy_temperature(s, std::min(nsteps - 1, (s / stride + 1) * stride - 1));
      for (int s = 0; s < nsteps; ++s) {
        if ((s + 1) % stride == 0) continue;
        // (its film alone: the energy equation needs no load derivatives)
        const StepEval<N> Es = M.eval(s, h, Vec::Zero(), true, false);
        typename Marcher<N>::Thermals Ts;
        std::string msg;
        if (!Es.ok || !M.solve_thermal(Es, Ts, &msg)) break;  // the march reports what fails
        M.set_temperature(s, Ts);
      }
    }
    if (o.deformation && o.elastic && stride > 1 && settle) {
      // The settling computed the deformation of its steps only. The others
      // start from the nearest settling step's, turned with the gear: a
      // bushing bent open by ~10 um lets the rigid plane settle below zero at
      // a corner, and a step marched from an undeformed face would find its
      // gap closed there. With the thermal model on, the quasi-static
      // thermal pass above has already given each step one relaxed update
      // from its undeformed face (its evaluations relax u); those steps keep
      // it: handing them the neighbour's deformation instead was measured
      // slower to a periodic state (Case 1B 100 bar 1000 rpm TEHD: 8 periods
      // against 5; 200 bar 2000 rpm: not periodic in 25 against 12). Steps
      // that pass left without one (a thermal failure stops it) are handed
      // over here.
      for (int s = 0; s < nsteps; ++s) {
        if ((s + 1) % stride == 0 || M.has_deformation(s)) continue;
        const int above = std::min(nsteps - 1, (s / stride + 1) * stride - 1), below = s - 1;
        M.copy_deformation(s, below >= 0 && M.has_deformation(below) ? below : above);
        M.reset_ehd_acceleration(s);
        bool pending = false;  // the last update has not been evaluated
        for (int it = 0; it < 8; ++it) {  // (h held: the Anderson map is u's alone)
          const StepEval<N> Es = M.eval(s, h, Vec::Zero(), false);
          if (!Es.ok && M.retreat_deformation(s)) continue;
          pending = false;
          if (!Es.ok || Es.deformation_change <= o.ehd_tolerance_m) break;
          M.accelerate_deformation(s, Es.u_new);
          pending = true;
        }
        if (pending) M.undo_deformation_update(s);  // march from the last deformation that evaluated
      }
    }
    h_start = h;
    res.start_state.h0_m = h_start[0];
    res.start_state.h1_m = h_start[1];
    res.start_state.h2_m = h_start[2];
    if constexpr (N == 4) res.start_state.hb_m = h_start[3];
    // Phase 2: march full periods by backward Euler; Newton/Broyden on the
    // period map G(h_start) = h_end - h_start until periodic.
    Vec rate = Vec::Zero();
    if (start && !settle) {  // the carried state's motion predicts the first step
      rate.template head<3>() = Vec3(start->dh0_m_per_s, start->dh1_m_per_s, start->dh2_m_per_s);
      if constexpr (N == 4) rate[3] = start->dhb_m_per_s;
    }
    for (int per = 0; per < o.max_periods; ++per) {
      res.periods = per + 1;
      const int march_version = thermal_version;  // the fields this period is marched with
      period.clear();
      period_films.assign(o.zoom.enabled ? nsteps : 0, {});
      const double dt = M.dt();
      Vec hp = h_start;
      h = h_start;
      Mat monodromy = Mat::Identity();  // d h_end / d h_start along the march
      // bushing-frame period averages, accumulated on the end-angle grids
      std::array<std::vector<double>, 2> acc_h, acc_p, acc_c, acc_t, acc_n, acc_np, acc_T;
      for (int g = 0; g < 2; ++g) {
        const int nc = M.step_geometry(nsteps - 1).gg[g] ? M.step_geometry(nsteps - 1).gg[g]->grid.cells()
                                                         : M.geometry(nsteps - 1).gg[g]->grid.cells();
        for (auto* v : {&acc_h, &acc_p, &acc_c, &acc_t, &acc_n, &acc_np, &acc_T}) (*v)[g].assign(nc, 0.0);
      }
      std::vector<typename Marcher<N>::Thermals> period_T(o.thermal ? nsteps : 0);
      for (int s = 0; s < nsteps; ++s) {
        int iters = 0;
        std::string msg;
        h = hp + dt * rate;  // predictor
        bool stepped = M.implicit_step(s, dt, hp, h, E, &iters, &msg);
        // A step that does not reach equilibrium is retried as 2, then 4
        // substeps (the forcing held at the step's end angle).
        for (int sub = 2; !stepped && sub <= 4; sub *= 2) {
          Vec hs = hp;
          stepped = true;
          for (int k = 0; k < sub && stepped; ++k) {
            Vec h_prev_sub = hs;
            stepped = M.implicit_step(s, dt / sub, h_prev_sub, hs, E, &iters, &msg);
          }
          if (stepped) h = hs;
        }
        if (!stepped) {
          res.status = EvalStatus::Failed;
          res.message = "period " + std::to_string(per + 1) + ": " + msg;
          res.film_solves = M.film_solves();
          res.wall_time_in_seconds = std::chrono::duration<double>(Clock::now() - t0).count();
          return res;
        }
        rate = (h - hp) / dt;
        if (o.thermal && !M.solve_thermal(E, period_T[s], &msg)) {
          res.status = EvalStatus::Failed;
          res.message = "period " + std::to_string(per + 1) + ": " + msg;
          res.film_solves = M.film_solves();
          res.wall_time_in_seconds = std::chrono::duration<double>(Clock::now() - t0).count();
          return res;
        }
        if (o.thermal) M.add_solid_heat(E, s, period_T[s]);
        // backward Euler R(h1, (h1 - h0)/dt) = 0  =>  dh1/dh0 = J^-1 C / dt
        {
          const Mat J = E.film_stiffness + E.contact_stiffness + E.damping / dt;
          monodromy = J.fullPivLu().solve(E.damping / dt) * monodromy;
        }
        for (int g = 0; g < 2; ++g) {  // accumulate the bushing-frame averages
          const StructuredGrid& G = *E.problem[g].grid;
          const int cps = G.n_eta / M.pair().gear().teeth() / nsteps;  // cells turned per step
          const int dir = M.pair().angular_velocity(g, 1.0) > 0 ? 1 : -1;
          const int back = dir * (nsteps - 1 - s) * cps;
          for (int j = 0; j < G.n_eta; ++j) {
            const int je = ((j - back) % G.n_eta + G.n_eta) % G.n_eta;
            for (int i = 0; i < G.n_xi(); ++i) {
              const int c = G.index(i, j), ce = G.index(i, je);
              acc_p[g][ce] += E.film[g].p_pa[c];
              acc_np[g][ce] += 1;
              if (E.problem[g].cell_patch[c] != kFilmCell) continue;
              acc_h[g][ce] += E.problem[g].h_m[c];
              acc_c[g][ce] += E.contact_p[g][c];
              acc_t[g][ce] += E.film[g].theta.empty() ? 1.0 : E.film[g].theta[c];
              if (o.thermal) acc_T[g][ce] += period_T[s][g].temperature_k[c];
              acc_n[g][ce] += 1;
            }
          }
        }
        StepRecord rec;
        rec.period = per + 1;
        rec.phi_deg = M.step_geometry(s).phi * 180 / kPi;
        for (int k = 0; k < 3; ++k) { rec.h_m[k] = h[k]; rec.dh_m_per_s[k] = rate[k]; }
        rec.film = axial_load(E.film_load);
        rec.contact = axial_load(E.contact_load);
        rec.face = axial_load(M.step_geometry(s).ext);
        rec.balance = axial_load(M.balance());
        rec.friction = axial_load(M.friction_force(rate) * M.friction_lever());
        rec.residual = M.norm(E.residual);
        if (o.verify_step_equilibrium) {
          // the equilibrium at the step's final state and rates (E is the
          // last evaluation, before a last small accepted correction); its
          // loads are the record's
          const StepEval<N> V = M.eval(s, h, rate, false);  // (a check: the deformation stays)
          if (V.ok) {
            rec.verified_residual = M.norm(V.residual);
            rec.block_residual = M.block_norm(V.residual);
            rec.gear_residual = M.gear_norm(V.residual);
            rec.film = axial_load(V.film_load);
            rec.contact = axial_load(V.contact_load);
            if constexpr (N == 4) {
              rec.film_force_b_n = V.film_force_b;
              rec.contact_force_b_n = V.contact_force_b;
            }
          } else {
            rec.verified_residual = std::numeric_limits<double>::infinity();
          }
        }
        rec.iterations = iters;
        const FilmThicknessRange range = M.film_range(E, s, false);
        rec.h_min_m = range.min_m;
        rec.h_max_m = range.max_m;
        rec.h_avg_m = E.h_avg;
        rec.gni = (range.max_m - range.min_m) / (2 * E.h_avg);
        rec.contact_area_fraction = E.contact_area;
        // gap metrics of this step (gap A; gap B alike for an asymmetric machine)
        auto summarize = [&](const std::array<FilmProblem, 2>& problems, const std::array<FilmSolution, 2>& films) {
          FixedGapResult f;
          f.interfaces = d.interfaces;
          for (int g = 0; g < 2; ++g) {
            GearGapResult& G = f.gears[g];
            G.gap = M.step_geometry(s).gg[g];
            G.problem = problems[g];
            G.film = films[g];
            summarize_gear_gap(M.pair(), op, o.film, G);
          }
          combine_gears(f);
          return f;
        };
        FixedGapResult fr = summarize(E.problem, E.film);
        rec.drain_leakage_m3_per_s = fr.drain_leakage_m3_per_s;
        rec.leakage_power_w = rec.face_grid_leakage_power_w = fr.leakage_power_w;
        // (copies: E's films are still the next step's warm start)
        auto keep = [&](int slot, const FilmProblem& pr, const FilmSolution& sol) {
          if (!o.zoom.enabled) return;
          period_films[s][slot] = kept_for_zoom(pr, sol);
        };
        for (int g = 0; g < 2; ++g) keep(g, E.problem[g], E.film[g]);
        rec.shear_power_w = fr.shear_power_w + E.contact_friction_power;
        rec.contact_friction_power_w = E.contact_friction_power;
        rec.torque_nm = fr.torque_nm + E.contact_friction_power / op.speed_rad_per_s;
        rec.cavitated_area_fraction = fr.cavitated_area_fraction;
        rec.net_flow_error = fr.net_flow_error;
        if constexpr (N == 4) {  // gap B and the gears' balance
          rec.hb_m = h[3];
          rec.dhb_m_per_s = rate[3];
          if (!o.verify_step_equilibrium) {  // (else the verifying evaluation's, above)
            rec.film_force_b_n = E.film_force_b;
            rec.contact_force_b_n = E.contact_force_b;
          }
          if (!o.verify_step_equilibrium) {
            rec.block_residual = M.block_norm(E.residual);
            rec.gear_residual = M.gear_norm(E.residual);
          }
          const FilmThicknessRange range_b = M.film_range(E, s, true);
          rec.h_min_b_m = range_b.min_m;
          rec.h_max_b_m = range_b.max_m;
          rec.h_avg_b_m = E.h_avg_b;
          rec.contact_area_fraction_b = E.contact_area_b;
          const FixedGapResult fb = summarize(E.problem_b, E.film_b);
          for (int g = 0; g < 2; ++g) keep(2 + g, E.problem_b[g], E.film_b[g]);
          rec.drain_leakage_b_m3_per_s = fb.drain_leakage_m3_per_s;
          rec.leakage_power_b_w = fb.leakage_power_w;
          rec.shear_power_b_w = fb.shear_power_w + E.contact_friction_power_b;
          rec.contact_friction_power_b_w = E.contact_friction_power_b;
          rec.torque_b_nm = fb.torque_nm + E.contact_friction_power_b / op.speed_rad_per_s;
          rec.cavitated_area_fraction_b = fb.cavitated_area_fraction;
          rec.net_flow_error = std::max(rec.net_flow_error, fb.net_flow_error);
          if (s == nsteps - 1) {
            res.snapshot_b = fb;
            res.snapshot_contact_b_pa = E.contact_p_b;
          }
        }
        if (o.thermal) {
          double area = 0, tsum = 0;
          for (int g = 0; g < 2; ++g) {
            const ThermalSolution& Ts = period_T[s][g];
            fr.gears[g].thermal = Ts;
            double a = 0;
            for (int c = 0; c < static_cast<int>(E.problem[g].cell_patch.size()); ++c)
              if (E.problem[g].cell_patch[c] == kFilmCell) a += E.problem[g].film_area(c);
            area += a;
            tsum += a * Ts.mean_temperature_k;
            rec.max_film_temperature_k = std::max(rec.max_film_temperature_k, Ts.max_temperature_k);
            rec.heat_generated_w += Ts.generated_w();
            rec.heat_convected_w += Ts.enthalpy_outflow_w + Ts.squeeze_enthalpy_w;
            rec.heat_to_solids_w += Ts.bushing_heat_w + Ts.gear_heat_w;
          }
          rec.mean_film_temperature_k = area > 0 ? tsum / area : 0;
          if constexpr (N == 4) {  // gap B's films
            double area_b = 0, tsum_b = 0;
            for (int g = 0; g < 2; ++g) {
              const ThermalSolution& Ts = period_T[s][2 + g];
              double a = 0;
              for (int c = 0; c < static_cast<int>(E.problem_b[g].cell_patch.size()); ++c)
                if (E.problem_b[g].cell_patch[c] == kFilmCell) a += E.problem_b[g].film_area(c);
              area_b += a;
              tsum_b += a * Ts.mean_temperature_k;
              rec.max_film_temperature_b_k = std::max(rec.max_film_temperature_b_k, Ts.max_temperature_k);
              if (s == nsteps - 1) res.snapshot_b.gears[g].thermal = Ts;
            }
            rec.mean_film_temperature_b_k = area_b > 0 ? tsum_b / area_b : 0;
          }
        }
        period.push_back(rec);
        res.history.push_back(rec);
        if (s == nsteps - 1) {
          const double nan = std::numeric_limits<double>::quiet_NaN();
          for (int g = 0; g < 2; ++g) {
            const std::size_t nc = acc_h[g].size();
            res.mean_h_m[g].assign(nc, nan);
            res.mean_contact_pa[g].assign(nc, nan);
            res.mean_theta[g].assign(nc, nan);
            res.mean_p_pa[g].assign(nc, nan);
            for (std::size_t c = 0; c < nc; ++c) {
              if (acc_np[g][c] > 0) res.mean_p_pa[g][c] = acc_p[g][c] / acc_np[g][c];
              if (acc_n[g][c] == 0) continue;
              res.mean_h_m[g][c] = acc_h[g][c] / acc_n[g][c];
              res.mean_contact_pa[g][c] = acc_c[g][c] / acc_n[g][c];
              res.mean_theta[g][c] = acc_t[g][c] / acc_n[g][c];
            }
            res.snapshot_contact_pa[g] = E.contact_p[g];
            if (o.thermal) {
              res.mean_temperature_k[g].assign(nc, nan);
              for (std::size_t c = 0; c < nc; ++c)
                if (acc_n[g][c] > 0) res.mean_temperature_k[g][c] = acc_T[g][c] / acc_n[g][c];
            }
          }
          res.snapshot = std::move(fr);
          res.snapshot_phi_rad = M.step_geometry(s).phi;
          res.snapshot_state.h0_m = h[0];
          res.snapshot_state.h1_m = h[1];
          res.snapshot_state.h2_m = h[2];
          res.snapshot_state.dh0_m_per_s = rate[0];
          res.snapshot_state.dh1_m_per_s = rate[1];
          res.snapshot_state.dh2_m_per_s = rate[2];
          if constexpr (N == 4) {
            res.snapshot_state.hb_m = h[3];
            res.snapshot_state.dhb_m_per_s = rate[3];
          }
        }
        hp = h;
        if (o.on_progress)
          o.on_progress(std::min(1.0, 0.2 + 0.8 * (per * nsteps + s + 1.0) / (o.max_periods * nsteps)),
                        "period " + std::to_string(per + 1) + ", step " + std::to_string(s + 1) + "/" + std::to_string(nsteps));
      }
      // Newton on the period map G(h_start) = h_end - h_start = 0.
      // The bushing settles slowly (squeeze damping >> stiffness x period),
      // so G itself is small even far from the periodic state: convergence is
      // judged on the Newton correction, the estimated distance to it.
      // Its Jacobian is the monodromy matrix M - I, propagated exactly (to
      // the linearisation) through the implicit steps.
      const Vec G = h - h_start;
      const double hbar = std::max(h.mean(), 1e-9);
      if (o.periodic_solver == ModelOptions::PeriodicSolver::PlainMarch) {
        // the motion in time: the next period starts where this one ended
        res.periodic_error = G.template lpNorm<Eigen::Infinity>() / hbar;
        last_period_G = G;
        double dT = 0, dU = 0;
        if (o.thermal) {
          for (int s = 0; s < nsteps; ++s) dT = std::max(dT, M.set_temperature(s, period_T[s], o.thermal_relaxation));
          dU = M.update_thermal_deformation(o.thermal_relaxation, &res.metrics);
          res.metrics.thermal_updates++;
          res.metrics.temperature_change_k = dT;
        }
        // how far the periodic state still is: the Newton correction the
        // monodromy predicts (reported, not taken: a slowly creeping block
        // drifts little per period yet may be far from it)
        {
          const Mat Bm = monodromy - Mat::Identity();
          const double mu = 0.05 * std::max(Bm.norm(), 1e-12);
          const Vec est = (Bm.transpose() * Bm + mu * mu * Mat::Identity()).ldlt().solve(-Bm.transpose() * G);
          char b[200];
          std::snprintf(b, sizeof b, "plain march: drift %.2e of the mean gap in the last period; the periodic state is "
                        "an estimated %.3g um away (largest of h0, h1, h2%s)", res.periodic_error,
                        est.allFinite() ? est.template lpNorm<Eigen::Infinity>() * 1e6 : std::numeric_limits<double>::infinity(),
                        N == 4 ? ", h_B" : "");
          res.message = b;
        }
        if (res.periodic_error <= o.periodic_tolerance && dT <= o.thermal_tolerance_k &&
            dU <= o.thermal_deformation_tolerance_m) {
          res.status = EvalStatus::Converged;
          break;
        }
        h_start = h;
        continue;
      }
      B = monodromy - Mat::Identity();
      // plus the secant condition of the last period-map step (Broyden), which
      // corrects what the linearisation misses along that direction
      // (both periods through the same map: a temperature update between them
      // would be read as the map's slope)
      if (per > 0 && march_version == last_version) {
        const Vec ds = h_start - last_start, dG = G - last_G;
        if (ds.squaredNorm() > 0) B += (dG - B * ds) * ds.transpose() / ds.squaredNorm();
      }
      last_start = h_start;
      last_G = G;
      last_version = march_version;
      // Levenberg-Marquardt-regularised Newton step: along nearly neutral
      // directions of the period map (B ~ 0: the bushing drifts for many
      // periods, e.g. with a low-viscosity fluid) it falls back to a
      // damped plain march instead of an unbounded correction.
      // The damping adapts as in Levenberg-Marquardt: it shrinks (down to
      // 1e-3 |B|) while the corrections keep reducing |G| through the same
      // map, and is restored (0.05 |B|) when one does not, so that a slowly
      // settling neutral direction is followed at a growing pace.
      const double mu = lm_damping * std::max(B.norm(), 1e-12);
      Vec step = (B.transpose() * B + mu * mu * Mat::Identity()).ldlt().solve(-B.transpose() * G);
      if (!step.allFinite()) step = G;  // plain march
      res.periodic_error = std::max(G.template lpNorm<Eigen::Infinity>(), step.template lpNorm<Eigen::Infinity>()) / hbar;
      // once per period: the temperatures of this period's films for the next
      double dT = 0, dU = 0;
      if (o.thermal) {
        // Adaptive relaxation: the full update while the temperature changes
        // contract, halved (down to o.thermal_relaxation) when they stop
        // shrinking, i.e. when the coupling starts to overshoot.
        // Aitken's dynamic relaxation of the fixed point T = F(T) over the
        // periods (Irons & Tuck 1969; Kuettler & Wall 2008): with r_n = F(T_n) - T_n,
        // omega_n = -omega_{n-1} r_{n-1}.(r_n - r_{n-1}) / |r_n - r_{n-1}|^2,
        // clipped to [thermal_relaxation / 2, 1]; the first update relaxed by
        // sqrt(thermal_relaxation) (a full one overshoots at high load: Case 1B
        // 200 bar 2000 rpm, 7 periods instead of 6).
        // Once the temperatures (and the thermal shape) hold still they are
        // frozen, so that the period-map Newton converges on a fixed map; a
        // frozen field is still checked every period against that period's
        // films (the unrelaxed change must stay within the tolerances), and
        // thawed if it moved.
        std::vector<double> r;
        for (int s = 0; s < nsteps; ++s) M.append_temperature_change(s, period_T[s], &r);
        for (double v : r) dT = std::max(dT, std::abs(v));
        if (thermal_frozen) {
          dU = M.update_thermal_deformation(1.0, &res.metrics, nullptr, false);
          if (dT > o.thermal_tolerance_k || dU > o.thermal_deformation_tolerance_m) thermal_frozen = false;
        }
        if (!thermal_frozen) {
        dT = 0;
        if (aitken_r.size() == r.size() && !r.empty()) {
          double num = 0, den = 0;
          for (std::size_t k = 0; k < r.size(); ++k) {
            const double dr = r[k] - aitken_r[k];
            num += aitken_r[k] * dr;
            den += dr * dr;
          }
          if (den > 0) thermal_omega = std::clamp(-thermal_omega * num / den, 0.5 * o.thermal_relaxation, 1.0);
        }
        aitken_r = std::move(r);
        ++thermal_version;  // the next period marches through a changed map
        for (int s = 0; s < nsteps; ++s) dT = std::max(dT, M.set_temperature(s, period_T[s], thermal_omega));
        dU = M.update_thermal_deformation(thermal_omega, &res.metrics);
        thermal_frozen = dT <= o.thermal_tolerance_k && dU <= o.thermal_deformation_tolerance_m;
        }
        res.metrics.thermal_updates++;
        res.metrics.temperature_change_k = dT;
      }
      if (res.periodic_error <= o.periodic_tolerance && dT <= o.thermal_tolerance_k &&
          dU <= o.thermal_deformation_tolerance_m) {
        res.status = EvalStatus::Converged;
        break;
      }
      // Safeguard, a backtracking line search on the period map: if the last
      // correction made the residual |G| grow (Newton overshoots on this
      // non-smooth map, where contact and cavitation switch on and off, and
      // can cycle), go back along that correction by halves, at most twice,
      // before accepting a worse start.
      const double gnorm = G.template lpNorm<Eigen::Infinity>();
      last_period_G = G;
      // (only if both periods were marched with the same temperatures: an
      // update changes the map, and the residuals of two maps do not compare)
      if (gnorm > accepted_gnorm && halvings < 2 && march_version == accepted_version) {
        ++halvings;
        lm_damping = kLmDamping;
        accepted_step *= 0.5;
        h_start = accepted_start + accepted_step;
        continue;
      }
      if (march_version == accepted_version && gnorm < 0.9 * accepted_gnorm)
        lm_damping = std::max(kLmDampingMin, 0.3 * lm_damping);
      else
        lm_damping = kLmDamping;
      halvings = 0;
      accepted_gnorm = gnorm;
      accepted_version = march_version;
      accepted_start = h_start;
      // never much further than the march itself went (a strongly contracting
      // period map makes the step the plain march h_start <- h_end)
      const double lim = std::max(0.5 * hbar, 1.5 * G.template lpNorm<Eigen::Infinity>());
      if (step.template lpNorm<Eigen::Infinity>() > lim) step *= lim / step.template lpNorm<Eigen::Infinity>();
      accepted_step = step;
      h_start += step;
    }
    if (res.status != EvalStatus::Converged) {
      res.status = EvalStatus::NotPeriodic;
      const std::string plain = res.message;  // the plain march's estimate, if any
      char b[200];
      std::snprintf(b, sizeof b, "no periodic steady state after %d periods (period-map residual %.2e of the mean gap, "
                    "temperature change %.3g K)", res.periods, res.periodic_error, res.metrics.temperature_change_k);
      res.message = b;
      // Where it is still moving: a gap that keeps opening (or closing) at one
      // corner period after period is a moment the balance does not hold.
      int k = 0;
      for (int i = 1; i < N; ++i)
        if (std::abs(last_period_G[i]) > std::abs(last_period_G[k])) k = i;
      if (k < 3)
        std::snprintf(b, sizeof b, "; the gap at T%d still %s by %.3g um per period", k,
                      last_period_G[k] > 0 ? "opens" : "closes", std::abs(last_period_G[k]) * 1e6);
      else
        std::snprintf(b, sizeof b, "; the solid side's gap h_B still %s by %.3g um per period",
                      last_period_G[k] > 0 ? "opens" : "closes", std::abs(last_period_G[k]) * 1e6);
      res.message += b;
      if (!plain.empty()) res.message += "; " + plain;
    }
    // The leakage power with the mesh zones refined, step by step of the last
    // period (egm/zoom.hpp); a step whose refinement fails keeps the face
    // grid's value and is counted.
    if (o.zoom.enabled && period_films.size() == period.size()) {
      const auto t_zoom = std::chrono::steady_clock::now();
      std::string zoom_msg;
      for (std::size_t s = 0; s < period.size(); ++s)
        for (int slot = 0; slot < (N == 4 ? 4 : 2); ++slot) {
          const auto& [pr, sol] = period_films[s][slot];
          if (sol.p_pa.empty()) continue;
          const GapGrid& gg = *M.step_geometry(static_cast<int>(s)).gg[slot % 2];
          const ZoomResult z = zoom_leakage_power(d, M.pair(), gg, pr, sol, o.film, op.speed_rad_per_s, o.zoom);
          res.metrics.zoom_levels = std::max(res.metrics.zoom_levels, z.levels);
          res.metrics.zoom_fine_solves += z.fine_solves;
          res.metrics.zoom_cavitated_edge_cells += z.cavitated_edge_cells;
          if (!z.ok) {
            ++res.metrics.zoom_failures;
            if (zoom_msg.empty()) zoom_msg = "step " + std::to_string(s + 1) + ": " + z.message;
            continue;
          }
          (slot < 2 ? period[s].leakage_power_w : period[s].leakage_power_b_w) += z.correction_w;
          if (s + 1 == period.size()) {
            FixedGapResult& snap = slot < 2 ? res.snapshot : res.snapshot_b;
            snap.gears[slot % 2].zoom = z;
            snap.gears[slot % 2].leakage_power_w += z.correction_w;
            snap.leakage_power_w += z.correction_w;
          }
        }
      period_films.clear();
      // the history's last period alike
      if (res.history.size() >= period.size())
        std::copy(period.begin(), period.end(), res.history.end() - static_cast<std::ptrdiff_t>(period.size()));
      if (res.metrics.zoom_failures)
        res.message += (res.message.empty() ? "" : "; ") + std::string("the mesh zones' refinement of the leakage power failed at ") +
                       std::to_string(res.metrics.zoom_failures) + " gear step(s), the face grid's value kept (" + zoom_msg + ")";
      res.metrics.zoom_time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t_zoom).count();
    }
    res.last_period = period;
    res.film_solves = M.film_solves();
    {
      auto end = std::make_shared<MarchState>();
      end->bushing = res.snapshot_state;  // the last step's state and rates: the end of the last period
      M.export_fields(end.get());
      res.end_state = std::move(end);
    }

    // Metrics over the last period.
    Metrics& m = res.metrics;
    const double n = static_cast<double>(period.size());
    m.h_min_m = 1e9;
    for (const StepRecord& r : period) {
      m.shear_power_w += r.shear_power_w / n;
      m.contact_friction_power_w += r.contact_friction_power_w / n;
      m.leakage_power_w += r.leakage_power_w / n;
      m.face_grid_leakage_power_w += r.face_grid_leakage_power_w / n;
      m.drain_leakage_m3_per_s += r.drain_leakage_m3_per_s / n;
      m.gni += r.gni / n;
      m.gni_max = std::max(m.gni_max, r.gni);
      m.h_min_m = std::min(m.h_min_m, r.h_min_m);
      m.h_avg_m += r.h_avg_m / n;
      m.h_max_m = std::max(m.h_max_m, r.h_max_m);
      m.contact_area_percent += 100 * r.contact_area_fraction / n;
      m.cavitated_area_percent += 100 * r.cavitated_area_fraction / n;
      m.net_flow_error = std::max(m.net_flow_error, r.net_flow_error);
      m.torque_lateral_nm += r.torque_nm / n;
      m.max_film_temperature_k = std::max(m.max_film_temperature_k, r.max_film_temperature_k);
      m.mean_film_temperature_k += r.mean_film_temperature_k / n;
      m.heat_generated_w += r.heat_generated_w / n;
      m.heat_convected_w += r.heat_convected_w / n;
      m.heat_to_solids_w += r.heat_to_solids_w / n;
    }
    if (m.heat_generated_w > 0)
      m.heat_balance_error = std::abs(m.heat_generated_w - m.heat_convected_w - m.heat_to_solids_w) / m.heat_generated_w;
    res.thermal_time_in_seconds = M.thermal_time();
    // Range over the film cells of the period of a per-step field (elastic or
    // thermal deformation); 0, 0 if it has none.
    // over the film cells of faces f0, f0 + 1 (N = 4 elastic: 2 for gap B's)
    auto film_range = [&](const auto& field, double* lo, double* hi, int f0 = 0) {
      *lo = std::numeric_limits<double>::infinity();
      *hi = -*lo;
      for (int s = 0; s < nsteps; ++s)
        for (int g = 0; g < 2; ++g) {
          const std::vector<double>& u = field[s][f0 + g];
          const std::vector<int>& patch = M.step_geometry(s).gg[g]->cell_patch;
          for (std::size_t c = 0; c < u.size() && c < patch.size(); ++c)
            if (patch[c] == kFilmCell) {
              *lo = std::min(*lo, u[c]);
              *hi = std::max(*hi, u[c]);
            }
        }
      if (!std::isfinite(*lo)) *lo = *hi = 0;
    };
    if (o.deformation && o.elastic) {
      film_range(M.deformation(), &m.elastic_deformation_min_m, &m.elastic_deformation_max_m);
      res.snapshot_elastic_deformation_m = {M.deformation()[nsteps - 1][0], M.deformation()[nsteps - 1][1]};
      if constexpr (N == 4) {
        m.gap_a.elastic_deformation_min_m = m.elastic_deformation_min_m;
        m.gap_a.elastic_deformation_max_m = m.elastic_deformation_max_m;
        film_range(M.deformation(), &m.gap_b.elastic_deformation_min_m, &m.gap_b.elastic_deformation_max_m, 2);
        res.snapshot_elastic_deformation_b_m = {M.deformation()[nsteps - 1][2], M.deformation()[nsteps - 1][3]};
      }
    }
    if (M.thermal_deformation()) {
      film_range(M.thermal_deformation_field(), &m.thermal_deformation_min_m, &m.thermal_deformation_max_m);
      res.snapshot_thermal_deformation_m = {M.thermal_deformation_field()[nsteps - 1][0],
                                            M.thermal_deformation_field()[nsteps - 1][1]};
      if constexpr (N == 4) {
        m.gap_a.thermal_deformation_min_m = m.thermal_deformation_min_m;
        m.gap_a.thermal_deformation_max_m = m.thermal_deformation_max_m;
        film_range(M.thermal_deformation_field(), &m.gap_b.thermal_deformation_min_m,
                   &m.gap_b.thermal_deformation_max_m, 2);
      }
    }
    m.total_power_w = m.shear_power_w + m.leakage_power_w;
    m.machine_total_power_w = m.total_power_w * d.interfaces;
    m.machine_drain_leakage_m3_per_s = m.drain_leakage_m3_per_s * d.interfaces;
    m.machine_torque_lateral_nm = m.torque_lateral_nm * d.interfaces;
    if constexpr (N == 4) {
      // per gap over the last period; the machine = gap A + gap B
      m.asymmetric = true;
      GapMetrics& a = m.gap_a;
      GapMetrics& b = m.gap_b;
      a.h_min_m = b.h_min_m = 1e9;
      for (const StepRecord& r : period) {
        a.h_min_m = std::min(a.h_min_m, r.h_min_m);
        a.h_avg_m += r.h_avg_m / n;
        a.h_max_m = std::max(a.h_max_m, r.h_max_m);
        a.film_force_n += r.film.force_n / n;
        a.contact_force_n += r.contact.force_n / n;
        b.h_min_m = std::min(b.h_min_m, r.h_min_b_m);
        b.h_avg_m += r.h_avg_b_m / n;
        b.h_max_m = std::max(b.h_max_m, r.h_max_b_m);
        b.shear_power_w += r.shear_power_b_w / n;
        b.contact_friction_power_w += r.contact_friction_power_b_w / n;
        b.leakage_power_w += r.leakage_power_b_w / n;
        b.drain_leakage_m3_per_s += r.drain_leakage_b_m3_per_s / n;
        b.torque_nm += r.torque_b_nm / n;
        b.film_force_n += r.film_force_b_n / n;
        b.contact_force_n += r.contact_force_b_n / n;
        b.contact_area_percent += 100 * r.contact_area_fraction_b / n;
        b.cavitated_area_percent += 100 * r.cavitated_area_fraction_b / n;
        b.max_film_temperature_k = std::max(b.max_film_temperature_k, r.max_film_temperature_b_k);
        b.mean_film_temperature_k += r.mean_film_temperature_b_k / n;
      }
      a.max_film_temperature_k = m.max_film_temperature_k;
      a.mean_film_temperature_k = m.mean_film_temperature_k;
      a.shear_power_w = m.shear_power_w;
      a.contact_friction_power_w = m.contact_friction_power_w;
      a.leakage_power_w = m.leakage_power_w;
      a.total_power_w = m.total_power_w;
      a.drain_leakage_m3_per_s = m.drain_leakage_m3_per_s;
      a.torque_nm = m.torque_lateral_nm;
      a.contact_area_percent = m.contact_area_percent;
      a.cavitated_area_percent = m.cavitated_area_percent;
      b.total_power_w = b.shear_power_w + b.leakage_power_w;
      m.machine_total_power_w = a.total_power_w + b.total_power_w;
      m.machine_drain_leakage_m3_per_s = a.drain_leakage_m3_per_s + b.drain_leakage_m3_per_s;
      m.machine_torque_lateral_nm = a.torque_nm + b.torque_nm;
    }
    const double sig = std::hypot(d.gears.roughness_rq_m, d.bushing.roughness_rq_m);
    m.lambda = sig > 0 ? m.h_min_m / sig : std::numeric_limits<double>::infinity();
    const GearPair pair(d.gears);
    const double dp = op.outlet_pressure_pa - op.inlet_pressure_pa;
    m.torque_ideal_nm = dp * pair.displacement_m3() / (2 * kPi);
    m.torque_gear_contact_nm = (1 - 0.94) / 0.94 * 0.5 * m.torque_ideal_nm;
    m.eta_hm = m.torque_ideal_nm / (m.torque_ideal_nm + m.machine_torque_lateral_nm + m.torque_gear_contact_nm);
    m.eta_lat = m.machine_drain_leakage_m3_per_s / (pair.displacement_m3() * op.speed_rad_per_s / (2 * kPi));
    // T_nd = mean shear stress on the gear faces / (mu omega) (Eq. 9.1)
    double film_area = 0, r_moment = 0;
    for (const GearGapResult& G : res.snapshot.gears) {
      if (!G.gap) continue;
      const StructuredGrid& SG = G.gap->grid;
      for (int c = 0; c < SG.cells(); ++c)
        if (G.problem.cell_patch[c] == kFilmCell) {
          film_area += G.problem.film_area(c);
          r_moment += SG.xi_c(c % SG.n_xi()) * G.problem.film_area(c);
        }
    }
    const double mu0 = d.fluid.viscosity_pa_s(op.case_pressure_pa, op.temperature_k);
    if (r_moment > 0) m.t_nd = (m.torque_lateral_nm / r_moment) / (mu0 * op.speed_rad_per_s);
    (void)film_area;
  } catch (const std::exception& e) {
    res.status = EvalStatus::Failed;
    res.message = std::string("evaluation aborted: ") + e.what();
  }
  res.wall_time_in_seconds = std::chrono::duration<double>(Clock::now() - t0).count();
  return res;
}

Result evaluate(const Design& d, const OperatingCondition& op, const ModelOptions& o) {
  return d.asymmetric() ? evaluate_n<4>(d, op, o) : evaluate_n<3>(d, op, o);
}

}  // namespace egm
