#pragma once
// A study file's [study] name and paths: the design and the output folder,
// relative to the study file's folder; without `output`, out/<name>.
#include <filesystem>
#include <string>

#include "egm/toml_reader.hpp"

namespace egmopt {

struct StudyPaths {
  std::string name, design, out_dir;
};

inline StudyPaths read_study_paths(const egm::TomlReader& t, const std::filesystem::path& base) {
  StudyPaths p;
  p.name = t.string("name", "study name");
  p.design = (base / t.string("design", "design file, relative to the study file")).lexically_normal().string();
  p.out_dir = t.has("output")
                  ? (base / t.string("output", "output folder, relative to the study file")).lexically_normal().string()
                  : "out/" + p.name;
  return p;
}

}  // namespace egmopt
