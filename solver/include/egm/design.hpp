#pragma once
// A machine design as the solver sees it: SI units, already validated.
// Read from a TOML design file by egm::load_design (design_io.hpp); the file
// format is documented in designs/README.md.
#include <optional>
#include <string>
#include <vector>

#include "egm/fluid.hpp"
#include "egm/names.hpp"
#include "egm/types.hpp"

namespace egm {

struct Material {
  std::string name;
  double youngs_modulus_pa = 0;
  double poisson_ratio = 0;
  double hardness_pa = 0;               // for the elastic-plastic contact cap
  double thermal_conductivity_w_per_mk = 0;
  double thermal_expansion_per_k = 0;
};

// Identical spur gears (drive and driven), standard involute with profile shift.
struct GearSpec {
  int teeth = 0;
  double module_m = 0;
  double pressure_angle_rad = 20.0 * kPi / 180.0;
  double addendum_coeff = 1.0;          // addendum = coeff * module (before shift)
  double dedendum_coeff = 1.25;         // dedendum = coeff * module (before shift)
  double profile_shift = 0.0;           // x, same on both gears
  double face_width_m = 0;
  double bore_radius_m = 0;             // shaft radius = inner edge of the lateral film
  double centre_distance_m = 0;         // working centre distance d
  int rotation_sign = +1;               // drive gear: +1 counter-clockwise seen from the bushing (+z)
  Material material;
  double roughness_rq_m = 0;            // sigma1, RMS roughness of the gear face
};

enum class GrooveKind { HP, LP };
inline constexpr std::array<Named<GrooveKind>, 2> kGrooveKinds{{{"hp", GrooveKind::HP}, {"lp", GrooveKind::LP}}};

struct Groove {
  std::string name;
  GrooveKind kind = GrooveKind::HP;
  Polygon polygon_m;                    // bushing frame
};

enum class BushingType { PressurePlate, BearingBlock };
inline constexpr std::array<Named<BushingType>, 2> kBushingTypes{
    {{"pressure_plate", BushingType::PressurePlate}, {"bearing_block", BushingType::BearingBlock}}};

struct MaterialRegion {
  std::string region;                   // "body", "face"
  Material material;
  double thickness_m = 0;               // for a layered face; 0 = whole body
};

// Back side of the bushing (docs/model.md §1, seed 2.20-2.22).
struct Balance {
  double hp_area_m2 = 0;                // A, design variable
  Vec2 hp_point_m;                      // (X_bal, Y); Y is a design variable
  double lp_area_m2 = 0;
  Vec2 lp_point_m;
  // The seal-bounded regions on the back (bushing frame; egm/balance_region.hpp),
  // when the design draws them: then A and the point are the region's area
  // and centroid. Empty: the FE model loads a disk of area A about the point.
  Polygon hp_region_m, lp_region_m;
  // Pressure on the LP area (a floating bearing's "nose", seed §7.2.4):
  // p_in + fraction (p_out - p_in), fraction in [0, 1]; 0 = the inlet pressure.
  double lp_pressure_fraction = 0;
};

// Casing friction of a bearing block (docs/model.md §11, seed §3.4, Eqs.
// 3.41-3.42; the law in egm/friction.hpp). Design file: [bushing.friction].
struct FrictionSpec {
  double coefficient = 0;               // mu_f, [0, 1]
  double breakaway_velocity_m_per_s = 0;  // v_brk > 0
  double viscous_n_s_per_m = 0;         // f >= 0
  // Area_LP of Eq. 3.42: the area on which the delivery-suction pressure
  // difference presses the block radially onto the casing on its LP side.
  // Default (design file): the block's projected flank, thickness x the
  // outline's extent along x (the line of centres).
  double radial_area_m2 = 0;
  // F_Rd, F_Rs of Eq. 3.42: the drive and driven gear's journal loads on this
  // block per unit delivery-suction pressure difference (N/Pa), >= 0.
  double journal_load_drive_n_per_pa = 0, journal_load_driven_n_per_pa = 0;
};

struct BushingSpec {
  BushingType type = BushingType::PressurePlate;
  Polygon outline_m;                    // face outline, bushing frame
  double thickness_m = 0;
  std::vector<MaterialRegion> materials;  // first is the body
  std::string constraint = "lp_side";   // structural support (docs/model.md §9)
  double roughness_rq_m = 0;            // sigma2
  std::vector<Groove> grooves;
  Balance balance;
  std::optional<FrictionSpec> friction;  // bearing blocks only; absent = no casing friction
};

// Gear-face shaping (docs/model.md §1, seed Ch. 6).
struct Shaping {
  double step_fraction = 0;             // land fraction of the tooth's angular width, [0, 1)
  double wedge_depth_m = 0;             // recess depth at the leading edge
  bool on_drive = true, on_driven = true;
};

// Tooth-space pressure model (docs/model.md §6). Angles are the space's travel
// angle about its own gear centre, measured from the line of centres on the
// suction side in the direction of rotation (0 = just out of mesh, 2 pi = back in).
struct ToothSpacePressureModel {
  enum class Kind { Ramp, Table } kind = Kind::Ramp;
  static constexpr std::array<Named<Kind>, 2> kKinds{{{"ramp", Kind::Ramp}, {"table", Kind::Table}}};
  double seal_start_rad = 0;            // end of suction arc (LP until here)
  double seal_end_rad = 0;              // start of delivery arc (HP from here)
  double mesh_half_angle_rad = 0;       // |angle from line of centres| below this: meshing zone
  // Table: travel angle (rad) -> gauge above inlet, normalised p_norm in [0,1]:
  // p = p_in + p_norm (p_out - p_in). Read from a CSV file given in the design.
  std::string table_path;
  std::vector<double> table_angle_rad, table_p_norm;
};

// A tabulated contact law: rows of h_T / sigma (strictly increasing), the
// nominal contact pressure / E* and the real-area fraction (both in [0, 1]);
// linear between rows, held at both ends.
struct ContactTable {
  std::vector<double> h_over_sigma, p_over_estar, area_fraction;
};

// Asperity contact between gear and bushing faces (docs/model.md §8).
struct ContactSpec {
  std::string model = "greenwood_tripp";  // "greenwood_tripp" | "elastic_plastic" | "table"
  double eta_beta_sigma = 0.04;           // asperity density x radius x sigma
  double sigma_over_beta = 0.01;          // sigma / asperity radius
  double friction_coefficient = 0.1;      // mu_f (seed 3.26)
  std::string table_path;                 // model "table": the CSV h_over_sigma,p_over_Estar,area_fraction
  ContactTable table;                     // and its rows, read with the design
};

struct Design {
  std::string name;
  std::string source_path;              // file it was read from
  int interfaces = 2;                   // identical lateral interfaces in the machine
  // [machine] balance: "symmetric" (default: `interfaces` identical floating
  // bushings, each balanced on its own) or "asymmetric" (docs/model.md §11, Case
  // 2, seed Ch. 7): the bushing of this file floats on one side (gap A), a
  // solid bearing pressed on its cover on the other (gap B: flat, parallel to
  // the gear faces, the mirror image of the bushing's face with its grooves,
  // the bushing's roughness), the gears float axially between the two.
  // Needs interfaces = 2.
  enum class MachineBalance { Symmetric, Asymmetric } balance = MachineBalance::Symmetric;
  static constexpr std::array<Named<MachineBalance>, 2> kBalances{
      {{"symmetric", MachineBalance::Symmetric}, {"asymmetric", MachineBalance::Asymmetric}}};
  bool asymmetric() const { return balance == MachineBalance::Asymmetric; }
  double stated_displacement_m3 = 0;    // per revolution, as stated by the maker
  GearSpec gears;
  BushingSpec bushing;
  Fluid fluid;
  Shaping shaping;
  ToothSpacePressureModel tooth_space_pressure;
  ContactSpec contact;
};

// Conditions of one evaluation. Pressures absolute (Pa).
struct OperatingCondition {
  double outlet_pressure_pa = 0;        // delivery (HP)
  double inlet_pressure_pa = kAtmosphere_Pa;   // suction (LP)
  double case_pressure_pa = kAtmosphere_Pa;    // drain (bore)
  double speed_rad_per_s = 0;           // shaft speed, > 0
  double temperature_k = 323.15;        // inlet/fluid temperature (tooth spaces, grooves)
  // Case (drain) fluid temperature, also the bulk temperature of the solids
  // in the thermal model (egm/thermal.hpp); <= 0 = temperature_k.
  double case_temperature_k = 0;
  double case_temperature() const { return case_temperature_k > 0 ? case_temperature_k : temperature_k; }
};

}  // namespace egm
