#include "march/march.hpp"

namespace egm::march {

ModelOptions march_options(const ModelOptions& o) {
  ModelOptions m = o;
  if (o.deformation && o.elastic) m.film.jfo_exact_responses = false;
  return m;
}

template <int N>
March<N>::March(const Design& design, const OperatingCondition& condition, const ModelOptions& options)
    : d(design),
      op(condition),
      o(march_options(options)),
      pair(design.gears),
      plane{pair.centre_distance(), pair.gear().tip_radius()},
      nsteps(o.steps_per_period),
      period_s(2 * kPi / pair.gear().teeth() / condition.speed_rad_per_s),
      dt(period_s / o.steps_per_period),
      geometry(design, pair, condition, o, plane, N == 4),
      warm(o.steps_per_period, kFaces<N>),
      deformation(o.steps_per_period, o.ehd_relaxation),
      thermal(design, condition, o, o.steps_per_period),
      shape(o, o.steps_per_period),
      balance(design, condition, plane, pair.centre_distance() + pair.gear().tip_radius()),
      steps(design, condition, o, pair, geometry, warm, deformation, thermal, shape, balance) {}

template <int N>
void March<N>::export_fields(MarchState* st) const {
  st->elastic_deformation_m.assign(nsteps, {});
  st->film_temperature_k.assign(nsteps, {});
  st->thermal_deformation_m.assign(nsteps, {});
  for (int s = 0; s < nsteps; ++s)
    for (int f = 0; f < kFaces<N>; ++f) {
      st->elastic_deformation_m[s][f] = deformation.at(s)[f];
      st->film_temperature_k[s][f] = thermal.at(s, f);
      st->thermal_deformation_m[s][f] = shape.at(s, f);
    }
  const auto bearing = shape.bearing_rises();
  const auto gears = shape.gear_rises();
  for (int gap = 0; gap < kGaps<N>; ++gap) st->bearing_face_rise_k[gap] = bearing[gap];
  for (int f = 0; f < kFaces<N>; ++f) st->gear_face_rise_k[f] = gears[f];
}

template <int N>
std::string March<N>::import_fields(const MarchState& st) {
  for (const auto* field : {&st.elastic_deformation_m, &st.film_temperature_k, &st.thermal_deformation_m})
    if (static_cast<int>(field->size()) != nsteps)
      return "the state has " + std::to_string(field->size()) + " steps per period, the options " + std::to_string(nsteps);
  for (int s = 0; s < nsteps; ++s)
    for (int f = 0; f < 4; ++f) {
      const std::size_t cells = f < kFaces<N> ? geometry.at(s).gg[f % 2]->grid.cells() : 0;
      for (const auto* field : {&st.elastic_deformation_m, &st.film_temperature_k, &st.thermal_deformation_m}) {
        const std::size_t k = (*field)[s][f].size();
        if (k != 0 && k != cells) return "a step's field has " + std::to_string(k) + " cells, its grid " + std::to_string(cells);
      }
    }
  for (int gap = 0; gap < kGaps<N>; ++gap)
    if (st.bearing_face_rise_k[gap].size() != static_cast<std::size_t>(shape.bearing_rise(gap).size()))
      return "the bearing's face temperature rises do not fit its panels (another model?)";
  for (int f = 0; f < kFaces<N>; ++f)
    if (st.gear_face_rise_k[f].size() != static_cast<std::size_t>(shape.gear_rise(f).size()))
      return "the gears' face temperature rises do not fit their panels (another model?)";
  for (int s = 0; s < nsteps; ++s)
    for (int f = 0; f < kFaces<N>; ++f) {
      if (o.deformation && o.elastic) deformation.at(s)[f] = st.elastic_deformation_m[s][f];
      if (o.thermal) thermal.at(s)[f] = st.film_temperature_k[s][f];
      if (shape.enabled()) shape.at(s)[f] = st.thermal_deformation_m[s][f];
    }
  for (int gap = 0; gap < kGaps<N>; ++gap) {
    Eigen::VectorXd& rise = shape.bearing_rise(gap);
    rise = Eigen::Map<const Eigen::VectorXd>(st.bearing_face_rise_k[gap].data(), rise.size());
  }
  for (int f = 0; f < kFaces<N>; ++f) {
    Eigen::VectorXd& rise = shape.gear_rise(f);
    rise = Eigen::Map<const Eigen::VectorXd>(st.gear_face_rise_k[f].data(), rise.size());
  }
  return "";
}

template struct March<3>;
template struct March<4>;

}  // namespace egm::march
