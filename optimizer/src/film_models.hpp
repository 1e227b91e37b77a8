#pragma once
// The film models a study names ([model] film, [sweep] models): "mixed" (the
// average-flow model's flow factors with asperity contact) or "full_film"
// (smooth surfaces, no contact).
#include <array>

#include "egm/names.hpp"

namespace egmopt {

enum class FilmModel { Mixed, FullFilm };
inline constexpr std::array<egm::Named<FilmModel>, 2> kFilmModels{
    {{"mixed", FilmModel::Mixed}, {"full_film", FilmModel::FullFilm}}};

}  // namespace egmopt
