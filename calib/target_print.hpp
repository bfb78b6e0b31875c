// calib/target_print.hpp — print the bite-plane target (or a plain tag grid) at true scale, so a
// user can build it: each face of the target (coplanar tags) becomes one outlined panel, seen
// from the front, with a scale bar to check the printer did not rescale.
//
//   calib::TargetLayout layout;  calib::TargetLayout::load("fixtures/target.yaml", &layout);
//   calib::PrintOptions opt;     // A4, 600 dpi
//   base::Status s = calib::print_target(layout, "target.pdf", opt);   // vector PDF
//   s = calib::print_target(layout, "target-600dpi.png", opt);             // raster, pHYs = dpi
//
// The PDF draws every black tag cell as a filled path (exact at any printer resolution, no
// libraries); the PNG is rendered at `dpi` and carries it in its pHYs chunk. Sizes are the
// layout's, mm. The functions keep no state.
//
// Pitfalls: print at 100 % ("actual size", never "fit to page") and measure the scale bar. Tag
// size = black square edge; the white margin around each tag (one cell) is part of the tag and
// must stay white.
// Threads: no shared state; any thread may call these, one writer per object at a time.
#pragma once

#include <string>

#include "calib/layout.hpp"
#include "base/status.hpp"

namespace mother::calib {

struct PrintOptions {
  double page_w_mm = 210;  // page size (A4 portrait); grows when the panels do not fit
  double page_h_mm = 297;
  double margin_mm = 12;  // page margin, 5..50 (printers cannot print to the edge)
  double dpi = 600;       // PNG resolution, 72..2400 (≥ 300 keeps tag edges sharp)
  std::string title;      // printed at the top; empty: the layout file name

  bool check(std::string* why) const;
};

// Writes FILE.pdf or FILE.png (by extension).
base::Status print_target(const TargetLayout& layout, const std::string& path,
                             const PrintOptions& options);

}  // namespace mother::calib
