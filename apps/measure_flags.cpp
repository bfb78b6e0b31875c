#include "apps/measure_flags.hpp"

#include "apps/command.hpp"
#include "calib/layout.hpp"

namespace mother::apps {

void add_measure_flags(CLI::App* c, model::MeasureOptions* m) {
  c->add_option("--bead-diameter", m->bead_diameter_mm, "The beads' diameter, mm")
      ->capture_default_str();
  c->add_option("--merge-share", m->merge_share,
                "A named bead's blob within this share of a bead's image diameter of an unnamed "
                "bead's predicted image is refused as merged")
      ->capture_default_str();
  c->add_option("--max-residual", m->max_residual_px,
                "A direct/mirror blob pair is a candidate below this RMS reprojection error, px")
      ->capture_default_str();
  c->add_option("--mirror-weight", m->mirror_weight,
                "Weight of the mirror view's residuals when triangulating named beads, "
                "(sigma_direct/sigma_mirror)^2; 1 = unweighted")
      ->capture_default_str();
  c->add_option("--min-skin-share", m->min_skin_share,
                "Direct view, corpus: a blob whose surrounding ring is less than this share skin "
                "or blue lips is not a bead (the room behind the speaker; 0 keeps all)")
      ->check(CLI::Range(0.0, 0.95))
      ->capture_default_str();
  c->add_option("--min-radius-share", m->min_radius_share,
                "Blobs smaller than this share of the view's median bead radius are dropped as "
                "half hidden (0 keeps all)")
      ->capture_default_str();
  c->add_option("--min-seen-share", m->min_seen_share,
                "A bead named in fewer than this share of the posed frames is left missing in all")
      ->capture_default_str();
  c->add_flag("!--no-mirror-offset", m->mirror_offset,
              "Keep the mirror centres as fitted instead of subtracting the shading offset the "
              "calibration session measured");
  c->add_flag("!--no-average-segment", m->average_segment,
              "Labels given: keep each posture's central frame as measured instead of combining "
              "the measurements of all its held frames");
  c->add_flag("!--no-pose-from-pixels", m->pose_from_pixels,
              "Head pose by a rigid fit of the rigid beads' triangulations instead of their "
              "pixels in both views (mirror weighted by --mirror-weight)");
  c->add_flag("!--no-rigid-from-reference", m->rigid_from_reference,
              "A seen rigid bead's point is its triangulation in the frame instead of its "
              "calibration reference position");
  c->add_option("--chroma-guide-radius", m->chroma_guide_radius_px,
                "Window radius of the luma-guided filter of the bead chromaticity, px (0 = off)")
      ->capture_default_str();
  c->add_option("--jpeg-restore", m->jpeg_restore.iterations,
                "MJPEG frames: rounds of luma-guided chroma restoration within the stored "
                "coefficients' quantisation intervals, 0..20 (0 = plain decode)")
      ->capture_default_str();
  c->add_option("--disc-edge-blur", m->disc_edge_blur_px,
                "Edge blur sigma of the bead disc model, px (> 0)")
      ->capture_default_str();
  c->add_flag("!--no-disc-fit", m->disc_fit,
              "Bead centres by the weighted centroid instead of the disc fit (for comparison)");
}

void add_bead_reference_flags(CLI::App* c, BeadReferenceFlags* f, const BeadReferenceHelp& h) {
  c->add_option("--calib-rec", f->calib_rec, h.calib_rec);
  c->add_option("--layout", f->layout, h.layout);
  c->add_option("--head-beads", f->head_beads, h.head_beads);
  f->missing = h.missing;
}

int BeadReferenceFlags::load(const std::string& cmd, const calib::Rig& rig,
                             const model::MeasureOptions& m, model::HeadBeads* ref,
                             std::string* log) const {
  base::Status s;
  if (!head_beads.empty()) {
    s = model::HeadBeads::load(head_beads, ref);
  } else if (!calib_rec.empty()) {
    if (layout.empty()) return apps::fail(2, cmd, "--calib-rec needs --layout (the target's YAML)");
    calib::TargetLayout target;
    s = calib::TargetLayout::load(layout, &target);
    if (!s.ok()) return apps::fail(2, cmd, s.message);
    s = model::head_beads_from_calibration(calib_rec, rig, target, m, ref, log);
  } else {
    return apps::fail(2, cmd, missing);
  }
  if (!s.ok()) return apps::fail(s.exit_code(), cmd, s.message);
  return 0;
}

}  // namespace mother::apps
