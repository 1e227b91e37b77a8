#pragma once
// The CSV tables a design file may name: the asperity contact law's
// ([contact] model = "table") and the tooth-space pressures'
// ([tooth_space_pressure] model = "table"). Each bad row is an InputError
// naming the file and the line.
#include <string>
#include <string_view>

#include "egm/contact.hpp"
#include "egm/design.hpp"

namespace egm {

// h_over_sigma,p_over_Estar,area_fraction under a header naming them (any
// order, other columns ignored): h_over_sigma strictly increasing, the other
// two in [0, 1], at least 2 rows. `path` names the file in messages.
ContactTable parse_contact_table(std::string_view csv, const std::string& path);

// travel_angle_deg,p_norm rows (strictly increasing angles in [0, 360], p_norm
// in [-0.5, 1.5]: 0 the inlet, 1 the outlet), at least 2, into m's table.
void parse_tooth_space_pressure_table(std::string_view csv, const std::string& path, ToothSpacePressureModel& m);

}  // namespace egm
