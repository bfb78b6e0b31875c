#include "apps/detector_flags.hpp"

namespace mother::apps {

calib::DetectorOptions CornerRefinementFlags::apply(calib::DetectorOptions d) const {
  d.refine_corners = !no_refine;
  d.refine_grid = !no_grid;
  d.check_occlusion = !no_occlusion;
  return d;
}

void add_corner_refinement_flags(CLI::App* c, CornerRefinementFlags* f,
                                 const char* occlusion_help) {
  c->add_flag("--no-refine", f->no_refine,
              "Keep apriltag's corners (no edge-based corner refinement), for comparison");
  c->add_flag("--no-occlusion-check", f->no_occlusion, occlusion_help);
  c->add_flag("--no-grid", f->no_grid,
              "Refine corners from the black border's edges only, not from every edge of the "
              "tag (grid fit), for comparison");
}

}  // namespace mother::apps
