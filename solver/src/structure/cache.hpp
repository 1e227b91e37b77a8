#pragma once
// On-disk cache of influence matrices (egm/structure.hpp). A file holds a
// magic word, the format version, the full key text (everything the matrices
// depend on: geometry, materials, constraint, options, element, format), the
// panel grids, the matrices and the summary, then an FNV-1a 64-bit checksum
// of all preceding bytes. The file name carries a 64-bit hash of the key; a
// file is used only if it parses completely, its checksum matches and its
// stored key equals the requested one, so a stale, truncated or corrupted
// file is never used (the caller rebuilds it and overwrites it atomically:
// write to a temporary file, then rename).
#include <Eigen/Dense>
#include <cstdint>
#include <string>

#include "egm/design.hpp"
#include "egm/structure.hpp"

namespace egm::structure_cache {

inline constexpr std::uint32_t kFormatVersion = 2;  // 2: + K_thermal

std::uint64_t fnv1a64(const void* data, std::size_t n, std::uint64_t h = 1469598103934665603ull);
std::string bushing_key(const Design& d, const StructureOptions& o);
std::string gear_key(const Design& d, const StructureOptions& o);
// "" if dir is "" (no cache).
std::string file_for(const std::string& dir, const std::string& kind, const std::string& key);

bool load(const std::string& file, const std::string& key, PanelGrid* face, PanelGrid* back, Eigen::MatrixXd* K_face,
          Eigen::MatrixXd* K_back, Eigen::MatrixXd* K_thermal, StructureSummary* summary);
bool save(const std::string& file, const std::string& key, const PanelGrid& face, const PanelGrid& back,
          const Eigen::MatrixXd& K_face, const Eigen::MatrixXd& K_back, const Eigen::MatrixXd& K_thermal,
          const StructureSummary& summary, std::string* error);

}  // namespace egm::structure_cache
