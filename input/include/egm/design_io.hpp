#pragma once
// Reading design files (TOML; format in designs/README.md) into a validated,
// SI-unit egm::Design. Every failure is an egm::InputError with a one-line
// message "file:line: key: what was expected".
#include <string>
#include <string_view>

#include "egm/design.hpp"
#include "egm/input_error.hpp"
#include "egm/table_readers.hpp"  // the CSV tables a design names

namespace egm {

Design load_design(const std::string& path);

// The same from the design file's text: path names it in messages and anchors
// relative table paths. load_design reads the file (at most 16 MiB) and calls this.
Design load_design_text(std::string_view toml_text, const std::string& path);

// Cross-checks that need the geometry (pointed teeth, contact ratio, grooves
// inside the outline, ...). Called by load_design; public so that code that
// changes a design (the optimizer) can re-check it. Throws InputError naming
// design.source_path.
void validate_design(const Design& design);

// A balanced bushing (a full evaluation, a study, an operating-point sweep)
// needs [bushing.balance]; a design may leave it out to get a nominal one from
// `egmopt geometry` (which, like a fixed-gap evaluation, needs none). Throws
// an InputError that says so if the design has none.
void require_balance(const Design& design);

// Twin-circle bushing outline: union of two circles of radius rb about the
// gear centres (0,0) and (d,0), as one polygon with n points per circle.
Polygon twin_circle_outline(double d, double rb, int n = 180);

}  // namespace egm
