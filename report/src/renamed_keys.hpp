#pragma once
// Keys of summary.json renamed for their units (N m was "nm", which reads as
// nanometres). A user's script may read the old name, so each is written
// under both names; the old ones go in a later release (README, "Using it").
#include <array>
#include <nlohmann/json.hpp>
#include <utility>

namespace egm::io {

// (new, old)
inline constexpr std::array<std::pair<const char*, const char*>, 5> kRenamedKeys{{
    {"torque_n_m", "torque_nm"},
    {"lateral_torque_n_m", "lateral_torque_nm"},
    {"torque_ideal_n_m", "torque_ideal_nm"},
    {"torque_lateral_gaps_n_m", "torque_lateral_gaps_nm"},
    {"torque_gear_contact_n_m", "torque_gear_contact_nm"},
}};

// j with each renamed key of its objects (at any depth) also under its old name.
inline nlohmann::json with_old_keys(nlohmann::json j) {
  if (!j.is_object() && !j.is_array()) return j;
  for (auto it = j.begin(); it != j.end(); ++it) *it = with_old_keys(*it);
  if (j.is_array()) return j;
  for (const auto& [now, old] : kRenamedKeys)
    if (j.contains(now)) j[old] = j[now];
  return j;
}

}  // namespace egm::io
