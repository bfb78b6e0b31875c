#include "model/measure.hpp"

#include <Eigen/Dense>
#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <opencv2/calib3d.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <optional>

#include "calib/calibrate.hpp"
#include "calib/detect.hpp"
#include "capture/decode.hpp"
#include "capture/recording.hpp"
#include "model/average.hpp"
#include "model/chroma_restore.hpp"
#include "model/corpus_chart.hpp"
#include "model/jaw_chart.hpp"
#include "model/label.hpp"
#include "model/lip_shape.hpp"
#include "model/mirror_only.hpp"
#include "model/reference.hpp"

namespace mother::model {
namespace {

using base::Status;
Status bad(const std::string& m) { return Status::Error(Status::kBadInput, m); }

Eigen::Matrix4d inverse(const Eigen::Matrix4d& T) {
  Eigen::Matrix4d I = Eigen::Matrix4d::Identity();
  I.topLeftCorner<3, 3>() = T.topLeftCorner<3, 3>().transpose();
  I.topRightCorner<3, 1>() = -I.topLeftCorner<3, 3>() * T.topRightCorner<3, 1>();
  return I;
}

}  // namespace

bool MeasureOptions::check(std::string* why) const {
  auto fail = [&](const char* m) {
    if (why) *why = m;
    return false;
  };
  if (!(min_excess > 0)) return fail("min_excess must be > 0");
  if (!(fine_sigma_px > 0 && broad_sigma_px > fine_sigma_px))
    return fail("need 0 < fine_sigma_px < broad_sigma_px");
  if (centroid_radius_px < 1 || centroid_radius_px > 4)
    return fail("centroid_radius_px must be in 1..4");
  if (!(centroid_floor >= 0 && centroid_floor < 1)) return fail("centroid_floor must be in [0, 1)");
  if (!(min_area_px > 0 && max_area_px >= min_area_px)) return fail("bad blob area range");
  if (!(min_seen_share >= 0 && min_seen_share < 1)) return fail("min_seen_share must be in [0, 1)");
  if (!(min_skin_share >= 0 && min_skin_share < 1)) return fail("min_skin_share must be in [0, 1)");
  if (!(min_radius_share >= 0 && min_radius_share < 1))
    return fail("min_radius_share must be in [0, 1)");
  if (!(min_ray_spread_deg > 0 && min_ray_spread_deg < 90))
    return fail("min_ray_spread_deg must be in (0, 90)");
  if (!(disc_edge_blur_px > 0 && disc_max_shift_px > 0))
    return fail("need disc_edge_blur_px > 0, disc_max_shift_px > 0");
  if (!(max_residual_px > 0)) return fail("max_residual_px must be > 0");
  if (!(mirror_weight > 0 && mirror_weight <= 4)) return fail("mirror_weight must be in (0, 4]");
  if (min_rigid < 3) return fail("min_rigid must be ≥ 3");
  if (!(label_sigma_mm > 0 && bead_diameter_mm > 0 && merge_share >= 0))
    return fail("need label_sigma_mm, bead_diameter_mm > 0, merge_share ≥ 0");
  if (!(label_gate_mm > 0 && label_ratio >= 1))
    return fail("need label_gate_mm > 0, label_ratio ≥ 1");
  if (!(average_gate_mm > 0)) return fail("average_gate_mm must be > 0");
  if (chroma_guide_radius_px < 0 || chroma_guide_radius_px > 4 || !(chroma_guide_eps > 0))
    return fail("need chroma_guide_radius_px in 0..4, chroma_guide_eps > 0");
  std::string jr;
  if (!jpeg_restore.check(&jr)) return fail(jr.c_str());
  return true;
}

Status head_beads_from_calibration(const std::string& path, const calib::Rig& rig,
                                   const calib::TargetLayout& layout, const MeasureOptions& o,
                                   HeadBeads* out, std::string* log) {
  capture::RecordingReader reader;
  Status s = reader.open(path);
  if (!s.ok()) return s;
  calib::TagDetector det;
  capture::MirrorSplit split(rig.split);
  capture::Decoder dec;
  capture::Frame f;
  cv::Mat bgr, gray;
  // Per bead: the mean of its triangulations (head frame) and the normal equations of its
  // direct-view rays over the frames, Σ(I − ddᵀ)·x = Σ(I − ddᵀ)·o (see the end).
  struct Cluster {
    Eigen::Vector3d sum = Eigen::Vector3d::Zero();
    int n = 0;
    Eigen::Matrix3d A = Eigen::Matrix3d::Zero();
    Eigen::Vector3d b = Eigen::Vector3d::Zero();
    Eigen::Vector3d mean() const { return sum / n; }
  };
  std::vector<Cluster> cl;
  // Every mirror sighting, for the mirror view's shading offset (see the end).
  struct Sighting {
    int cluster;
    Eigen::Matrix4d camera_from_head;
    cv::Point2d mirror;
  };
  std::vector<Sighting> sightings;
  std::vector<MirrorRay> mirror_rays;
  int frames = 0, used = 0;
  while ((s = reader.read(&f)).ok()) {
    ++frames;
    if (!decode_restored(dec, f, o.jpeg_restore, &bgr).ok()) continue;
    cv::cvtColor(bgr, gray, cv::COLOR_BGR2GRAY);
    std::vector<cv::Point3d> obj;
    std::vector<cv::Point2d> img;
    std::vector<Eigen::Vector3d> all_obj;
    std::vector<cv::Point2d> all_img;
    std::vector<bool> all_mirror;
    for (const calib::TagDetection& t : det.detect_views(gray, split)) {
      const calib::TagGeometry* g = layout.find(t.id);
      if (!g || (t.view != calib::TagView::kDirect && t.view != calib::TagView::kMirror)) continue;
      for (int k = 0; k < 4; ++k) {
        const Eigen::Vector3d& c = g->corners_in_target[k];
        if (t.view == calib::TagView::kDirect)
          obj.push_back({c.x(), c.y(), c.z()}), img.push_back(t.corners[k]);
        all_obj.push_back(c), all_img.push_back(t.corners[k]);
        all_mirror.push_back(t.view == calib::TagView::kMirror);
      }
    }
    if (obj.size() < 8) continue;
    cv::Vec3d rv, tv;
    if (!cv::solvePnP(obj, img, cv::Mat(rig.K), cv::Mat(rig.dist), rv, tv, false,
                      cv::SOLVEPNP_SQPNP))
      continue;
    cv::solvePnPRefineLM(obj, img, cv::Mat(rig.K), cv::Mat(rig.dist), rv, tv);
    const Eigen::Matrix4d cft =  // camera_from_target
        pose_from_pixels(rig, calib::pose_from_rvec_tvec(rv, tv), all_obj, all_img, all_mirror, 1);
    const Eigen::Matrix4d head_from_camera = inverse(cft * layout.target_from_head);
    ++used;
    const std::vector<Blob> bm = detect_beads(bgr, rig.split.mirror, o);
    const std::vector<Bead3> pairs =
        match_beads(detect_beads(bgr, rig.split.direct, o), bm, rig, o);
    for (const Blob& m : bm) {  // mirror blobs no pair used: perhaps a bead only the mirror sees
      bool paired = false;
      for (const Bead3& b : pairs) paired = paired || cv::norm(b.mirror - m.px) < 0.01;
      if (!paired) mirror_rays.push_back(mirror_ray(rig, m.px, head_from_camera, frames));
    }
    for (const Bead3& b : pairs) {
      const Eigen::Vector3d x = apply_transform(head_from_camera, b.x_in_camera);
      int best = -1;
      double bd = o.cluster_gate_mm;
      for (int c = 0; c < int(cl.size()); ++c)
        if ((cl[c].mean() - x).norm() < bd) bd = (cl[c].mean() - x).norm(), best = c;
      if (best < 0) cl.push_back({}), best = int(cl.size()) - 1;
      cl[best].sum += x, cl[best].n++;
      sightings.push_back({best, inverse(head_from_camera), b.mirror});
      const cv::Point2d u = rig.undistort(b.direct);
      const Eigen::Vector3d d =
          head_from_camera.topLeftCorner<3, 3>() * Eigen::Vector3d(u.x, u.y, 1).normalized();
      const Eigen::Matrix3d P = Eigen::Matrix3d::Identity() - d * d.transpose();
      cl[best].A += P, cl[best].b += P * head_from_camera.topRightCorner<3, 1>();
    }
  }
  if (!s.is_end()) return s;
  if (used < 3)
    return bad(path + ": target pose found in only " + std::to_string(used) + " frames");
  // A bead's position: where its direct-view rays over the session meet, when the head turned
  // enough for them to cross (the spread of ray directions: smallest eigenvalue of Σ(I − ddᵀ)
  // ≥ n·sin²(min_ray_spread)); else the mean of its triangulations. Why: the mirror's profile
  // view of a bead is small and oblique, its centre biased by a few tenths of a pixel (per bead,
  // mostly along the image's x: depth, for the direct camera), and that bias shifted the rigid
  // reference 0.27 mm forward in the head frame, and with it every measured point; the direct
  // view's centres are unbiased to 0.05 px.
  std::vector<Eigen::Vector3d> beads;
  std::vector<int> bead_sightings;
  std::vector<std::optional<Eigen::Vector3d>> by_rays(cl.size());
  int from_rays = 0;
  for (size_t ci = 0; ci < cl.size(); ++ci) {
    const Cluster& c = cl[ci];
    if (c.n < std::max(3, int(0.15 * used))) continue;
    bead_sightings.push_back(c.n);
    const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(c.A);
    const double s = std::sin(o.min_ray_spread_deg * M_PI / 180);
    const bool crossed = o.reference_from_rays && es.eigenvalues()(0) >= c.n * s * s;
    if (crossed) {
      const Eigen::Vector3d x = c.A.ldlt().solve(c.b);
      if ((x - c.mean()).norm() < o.cluster_gate_mm) {
        beads.push_back(x), ++from_rays, by_rays[ci] = x;
        continue;
      }
    }
    beads.push_back(c.mean());
  }
  if (log)
    *log += path + ": " + std::to_string(from_rays) + " of " + std::to_string(beads.size()) +
            " reference beads located by their direct-view rays\n";
  HeadBeads h;
  h.frames_used = used;
  // The mirror view's shading offset: the beads located by their direct rays, projected into
  // the mirror with each frame's target pose, against the mirror centres measured there; the
  // median per axis (a merged or half-hidden bead's centre is off by a pixel or more).
  {
    std::vector<double> dx, dy;
    for (const Sighting& q : sightings) {
      if (!by_rays[q.cluster]) continue;
      const calib::Rig::Projection p =
          rig.project(apply_transform(q.camera_from_head, *by_rays[q.cluster]));
      if (!p.mirror_valid || cv::norm(q.mirror - p.mirror) > 1.5) continue;
      dx.push_back(q.mirror.x - p.mirror.x), dy.push_back(q.mirror.y - p.mirror.y);
    }
    if (dx.size() >= 20) {
      auto median = [](std::vector<double> v) {
        std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
        return v[v.size() / 2];
      };
      h.mirror_offset_px = Eigen::Vector2d(median(dx), median(dy));
      h.mirror_offset_n = int(dx.size());
      if (log) {
        char line[160];
        std::snprintf(line, sizeof line,
                      "%s: mirror-view centre offset (%+.3f, %+.3f) px from %d sightings\n",
                      path.c_str(), h.mirror_offset_px.x(), h.mirror_offset_px.y(),
                      h.mirror_offset_n);
        *log += line;
      }
    }
  }
  // Beads only the mirror saw: where the unpaired mirror rays meet, not within cluster_gate_mm
  // of a two-view bead (there: that bead's own unpaired blob; locate_mirror_only skips them).
  h.mirror_only =
      locate_mirror_only(mirror_rays, used, MirrorOnlyOptions{}, beads, o.cluster_gate_mm);
  if (log)
    *log += path + ": " + std::to_string(h.mirror_only.size()) +
            " beads seen by the mirror only, located by their rays\n";
  // Names by the convention (model/reference.hpp): height in the head frame, highest first.
  // Rigid flags are left unknown: the corpus tells them (measure_recording).
  std::vector<RefBead> named;
  for (size_t i = 0; i < beads.size(); ++i) named.push_back({beads[i], bead_sightings[i]});
  name_reference(named, &h, log);
  int nv = 0;
  for (bool v : h.valid) nv += v;
  if (log)
    *log += path + ": " + std::to_string(used) + "/" + std::to_string(frames) +
            " frames with a target pose, " + std::to_string(nv) +
            " beads located in the head frame\n";
  *out = h;
  return Status::Ok();
}

Status measure_recording(const std::string& path, const calib::Rig& rig, const HeadBeads& reference,
                         const Labels* labels, const MeasureOptions& o, const std::string& draw_dir,
                         PointsFile* out, std::string* log, const LipOptions& lo,
                         const IncisorOptions& io, HeadBeads* reference_used) {
  std::string why;
  if (!o.check(&why)) return bad("measure options: " + why);
  if (!lo.check(&why)) return bad("lip options: " + why);
  if (!io.check(&why)) return bad("incisor options: " + why);
  HeadBeads ref = reference;  // rigid flags and charts may be found here
  std::map<int, std::string> wanted;
  if (labels)
    for (const Segment& g : labels->segments)
      for (int i = g.first_frame; i <= g.last_frame; ++i)
        wanted[i] = i == g.central_frame() ? g.name : "";
  // Pass 1: blobs, head pose and candidate pairs of every wanted frame.
  struct Obs {
    int index;
    std::vector<Blob> bd, bm;
    std::optional<Eigen::Matrix4d> cfh;  // first estimate (greedy pairs)
  };
  std::vector<Obs> obs;
  std::vector<std::vector<Bead3>> matched;  // per frame: direct/mirror pairs, camera frame
  std::vector<BeadFrame> bf;
  std::optional<Eigen::Matrix4d> prev;
  {
    capture::RecordingReader reader;
    Status s = reader.open(path);
    if (!s.ok()) return s;
    capture::Decoder dec;
    capture::Frame f;
    cv::Mat bgr;
    int index = -1;
    while ((s = reader.read(&f)).ok()) {
      ++index;
      if (labels && !wanted.count(index)) continue;
      s = decode_restored(dec, f, o.jpeg_restore, &bgr);
      if (!s.ok()) return bad(path + ": frame " + std::to_string(index) + ": " + s.message);
      Obs ob{index, detect_beads(bgr, rig.split.direct, o, true),
             detect_beads(bgr, rig.split.mirror, o), std::nullopt};
      matched.push_back(match_beads(ob.bd, ob.bm, rig, o));
      obs.push_back(std::move(ob));
    }
    if (!s.is_end()) return s;
  }
  if (log && o.min_skin_share == 0) {
    std::vector<int> counts;
    for (const Obs& ob : obs) counts.push_back(int(ob.bd.size()));
    *log += background_blob_warning(path, counts, ref);
  }
  // A calibration reference does not know which beads are rigid: the corpus tells.
  if (!ref.rigid_known) {
    RigidReport rr;
    std::vector<std::vector<cv::Point2d>> direct_blobs;
    for (const Obs& ob : obs) {
      direct_blobs.emplace_back();
      for (const Blob& b : ob.bd) direct_blobs.back().push_back(b.px);
    }
    Status s = find_rigid_beads(matched, rig, o, RigidOptions{}, &ref, &rr, &direct_blobs);
    if (log) *log += path + ": " + rr.table();
    if (!s.ok()) return bad(path + ": " + s.message);
  }
  for (size_t k = 0; k < obs.size(); ++k) {
    Obs& ob = obs[k];
    Eigen::Matrix4d cfh;
    BeadFrame fr;
    std::vector<Eigen::Vector3d> P;
    for (const Bead3& b : matched[k]) P.push_back(b.x_in_camera);
    if (find_head_pose(ref, P, prev ? &*prev : nullptr, o, &cfh, nullptr)) {
      ob.cfh = prev = cfh;
      fr.candidates = bead_candidates(ob.bd, ob.bm, rig, inverse(cfh), o);
      fr.camera_from_head = cfh;
    }
    bf.push_back(std::move(fr));
  }
  // The names, over the whole corpus at once. Without a chart given with the reference, the
  // prior is re-based on the corpus's own chart posture k0 and the corpus named again
  // (model/corpus_chart.hpp).
  CorpusLabels cl = label_corpus(bf, ref, o, &rig);
  const bool own_charts = !ref.has_chart;
  int k0 = -1;
  std::array<bool, kBeads> from_corpus{};  // beads named at k0, not in the calibration
  if (own_charts) {
    const std::array<bool, kBeads> before = ref.valid;
    std::string clog;
    k0 = rebase_prior(bf, cl, &ref, o.ambiguity_ratio, 2 * o.cluster_gate_mm, &clog);
    if (log) *log += path + ": " + clog;
    if (k0 >= 0) cl = label_corpus(bf, ref, o, &rig);
    for (int b = 0; b < kBeads; ++b) from_corpus[b] = ref.valid[b] && !before[b];
  }
  // A bead named in only a few of the posed frames sits at the edge of visibility (grazing at
  // the cheek's side in the direct view, merged with its neighbours in the mirror's profile):
  // its few measurements are partial or merged discs, 1–4 mm off, and such beads were the only
  // misnamed ones. It is left missing everywhere; the model imputes it.
  {
    std::array<int, kBeads> seen{};
    int posed_frames = 0;
    for (size_t k = 0; k < cl.names.size(); ++k) {
      if (!obs[k].cfh) continue;
      ++posed_frames;
      for (int b = 0; b < kBeads; ++b) seen[b] += cl.names[k][b] >= 0;
    }
    std::string dropped;
    // A bead the calibration never saw must be named in most of the corpus: a ghost pair (the
    // direct blob of one bead, the mirror blob of another) shows only where neither is named.
    for (int b = 0; b < kBeads; ++b)
      if (seen[b] > 0 &&
          seen[b] < (from_corpus[b] ? o.min_seen_share_new : o.min_seen_share) * posed_frames) {
        for (auto& nm : cl.names) nm[b] = -1;
        dropped += " " + point_names()[b] + " (" + std::to_string(seen[b]) + ")";
      }
    if (log && !dropped.empty())
      *log += path + ": beads named in too few of the " + std::to_string(posed_frames) +
              " posed frames, left missing:" + dropped + "\n";
  }
  // Pass 2: points (head pose refitted on the named rigid beads), lips, LT, overlays. The
  // mirror's shading offset is taken out here only, when the named beads are re-triangulated:
  // the pairing and the names stay those of the centres as fitted (shifting them first
  // changed which merged blobs got named, and misnamed one).
  const cv::Point2d mirror_shift =
      o.mirror_offset && ref.mirror_offset_n > 0
          ? cv::Point2d(ref.mirror_offset_px.x(), ref.mirror_offset_px.y())
          : cv::Point2d(0, 0);
  LipChart lip_chart;
  // The lip features' bias at the chart (model/lips.hpp): a chart measured here brings its own;
  // one given with the reference is taken as unbiased.
  LipBias lip_bias = LipBias::Zero();
  JawChart jaw_chart;
  // Without a chart given with the reference (the normal case), both charts come from this
  // corpus: the lips' at its first posed frame (the generic shape placed on what the images
  // show), the jaw's chin beads there too, and LT from the lower teeth's rays at the end.
  bool lips_on = !own_charts && lip_chart_from(ref.chart, &lip_chart);
  // A chart given with the reference: its chin beads by the same rule as a corpus's own chart.
  bool jaw_on = !own_charts && lips_on && ref.chart.valid[kLT] &&
                jaw_chart_from_lips(ref.chart, ref.rigid, lip_chart, io.chin_below_lip_mm,
                                    io.chin_gate_mm, &jaw_chart);
  if (jaw_on) jaw_chart.lt = ref.chart.x[kLT];
  PointSet chart_points;  // own charts: the chart frame's beads, lips and (at the end) LT
  if (own_charts && k0 >= 0) {
    cv::Mat bgr0;
    Status s = read_restored(path, obs[size_t(k0)].index, o.jpeg_restore, &bgr0);
    if (!s.ok()) return s;
    CorpusCharts cc;
    std::string clog;
    corpus_charts(bgr0, rig, bf[size_t(k0)], cl.names[size_t(k0)], ref, lo, io, &cc, &clog);
    if (log) *log += path + ": frame " + std::to_string(obs[size_t(k0)].index) + ": " + clog;
    lips_on = cc.lips_on, jaw_on = cc.jaw_on;
    lip_chart = cc.lips, lip_bias = cc.lip_bias, jaw_chart = cc.jaw, chart_points = cc.points;
    if (jaw_on) {  // the lips' chart: the median over the labelled (else every third) frames
      std::vector<int> idx;
      std::vector<Eigen::Matrix4d> poses;
      std::vector<PointSet> pts;
      for (size_t k = 0; k < obs.size(); ++k) {
        if (!obs[k].cfh || (labels ? wanted[obs[k].index].empty() : k % 3 != 0)) continue;
        PointSet q;
        for (int b = 0; b < kBeads; ++b)
          if (cl.names[k][b] >= 0) q.set(b, bf[k].candidates[size_t(cl.names[k][b])].x_in_head);
        idx.push_back(obs[k].index), poses.push_back(*obs[k].cfh), pts.push_back(q);
      }
      LipChart med;
      LipBias med_bias;
      const int n = central_lip_chart(path, idx, poses, pts, rig, jaw_chart, o.jpeg_restore, lo,
                                      &med, &med_bias);
      if (n > 0) {
        lip_chart = med, lip_bias = med_bias;
        for (int i = 0; i < kLipPoints; ++i) chart_points.set(kFirstLip + i, med[size_t(i)]);
      }
      if (log)
        *log += path + ": lip chart: the interquartile mean of " + std::to_string(n) +
                " frames' charts\n";
    }
  }
  if (log && !own_charts && !lips_on)
    *log += path + ": no lip chart in the bead reference: lips not measured\n";
  if (log && !own_charts && !jaw_on)
    *log += path + ": no jaw chart in the bead reference: LT not measured\n";
  std::vector<TeethSighting> teeth;
  std::vector<Eigen::Vector4d> lt_generic;  // per frame: the generic LT in the chart's jaw frame
  std::vector<std::optional<Eigen::Matrix4d>> jaw_of_frame;  // own charts: per measured frame
  // LT: per measured frame its chin prediction, and the teeth measurement where they show.
  std::vector<std::optional<Eigen::Vector3d>> lt_pred;
  std::vector<Eigen::Vector3d> pairs_pred, pairs_meas;
  int lips_fitted = 0, posed = 0, named = 0;
  if (!draw_dir.empty()) std::filesystem::create_directories(draw_dir);
  PointsFile pf;
  pf.rigid = ref.rigid;
  capture::RecordingReader reader;
  Status s = reader.open(path);
  if (!s.ok()) return s;
  capture::Decoder dec;
  capture::Frame f;
  cv::Mat bgr;
  int index = -1;
  size_t k = 0;
  while (k < obs.size() && (s = reader.read(&f)).ok()) {
    if (++index != obs[k].index) continue;
    const Obs& ob = obs[k];
    const std::array<int, kBeads>& nm = cl.names[k];
    const std::vector<BeadCandidate>& cand = bf[k].candidates;
    ++k;
    MeasuredFrame mf;
    mf.index = index;
    if (labels) mf.label = wanted[index];
    jaw_of_frame.emplace_back();
    std::optional<Eigen::Vector3d> lt_pred_here;
    std::array<cv::Point2d, kLipPoints> lip_px;
    bool have_lip_px = false;
    Eigen::Matrix4d cfh = Eigen::Matrix4d::Identity();
    if (ob.cfh) {
      ++posed;
      s = decode_restored(dec, f, o.jpeg_restore, &bgr);
      if (!s.ok()) return bad(path + ": frame " + std::to_string(index) + ": " + s.message);
      // Candidates back in the camera frame, the head pose refitted on the named rigid beads.
      std::array<Eigen::Vector3d, kBeads> xc;
      std::vector<Eigen::Vector3d> ra, pa;
      for (int b = 0; b < kBeads; ++b) {
        if (nm[b] < 0) continue;
        xc[b] = apply_transform(*ob.cfh, cand[nm[b]].x_in_head);
        if (o.mirror_weight != 1 || mirror_shift != cv::Point2d(0, 0))
          xc[b] =
              triangulate_weighted(rig, cand[nm[b]].direct_px, cand[nm[b]].mirror_px - mirror_shift,
                                   o.mirror_weight, xc[b]);
        if (ref.rigid[b] && ref.valid[b]) ra.push_back(ref.x[b]), pa.push_back(xc[b]);
      }
      cfh = int(ra.size()) >= o.min_rigid ? fit_rigid(ra, pa) : *ob.cfh;
      // The pose from the rigid beads' pixels, the mirror's weighed down: their triangulated
      // depths carry each bead's own mirror error (MeasureOptions::pose_from_pixels).
      if (o.pose_from_pixels && int(ra.size()) >= o.min_rigid) {
        std::vector<Eigen::Vector3d> obj;
        std::vector<cv::Point2d> dpx, mpx;
        for (int b = 0; b < kBeads; ++b) {
          if (nm[b] < 0 || !ref.rigid[b] || !ref.valid[b]) continue;
          obj.push_back(ref.x[b]), dpx.push_back(cand[nm[b]].direct_px);
          mpx.push_back(cand[nm[b]].mirror_px - mirror_shift);
        }
        cfh = head_pose_from_pixels(rig, cfh, obj, dpx, mpx, o.mirror_weight);
      }
      mf.camera_from_head = cfh;
      const Eigen::Matrix4d hfc = inverse(cfh);
      for (int b = 0; b < kBeads; ++b)
        if (nm[b] >= 0)
          mf.points.set(b, o.rigid_from_reference && ref.rigid[b] && ref.valid[b]
                               ? ref.x[b]
                               : apply_transform(hfc, xc[b])),
              ++named;
      // UT is rigid with the skull and the head frame's origin is defined at its edge by the
      // bite plate (target_from_head), so in the head frame it is known exactly.
      mf.points.set(kUT, Eigen::Vector3d::Zero());
      LipMeasurement lm;
      // The lower lip rides on the jaw: the chart's lower lip is carried by the jaw's motion
      // (from the chin beads) before the fit, so its shape turns with the mandible.
      LipChart chart_here = lip_chart;
      Eigen::Matrix4d jaw;
      const bool jaw_here = jaw_on && jaw_from_chin(jaw_chart, mf.points, &jaw);
      if (own_charts && jaw_here) jaw_of_frame.back() = jaw;
      if (jaw_here)
        for (int i = 0; i < kLipPoints; ++i)
          if (lip_is_lower(i))
            chart_here[i] = jaw.topLeftCorner<3, 3>() * lip_chart[i] + jaw.topRightCorner<3, 1>();
      if (lips_on && fit_lips(bgr, rig, cfh, chart_here, lip_bias, lo, &lm)) {
        ++lips_fitted;
        for (int i = 0; i < kLipPoints; ++i) mf.points.set(kFirstLip + i, lm.x[i]);
        lip_px = lm.direct_px, have_lip_px = true;
        Eigen::Vector3d pred, seen;
        if (own_charts && jaw_here) {
          // The generic lip shape's LT for this frame's lips, carried back to the chart posture:
          // the fallback when the teeth show too rarely (the median over the frames).
          LipChart here;
          for (int i = 0; i < kLipPoints; ++i) here[i] = lm.x[i];
          lt_generic.push_back(inverse(jaw) * LipShape::generic().lt_from(here).homogeneous());
          // The lower teeth's edge on the midline column, as a ray for LT's chart position.
          const Eigen::Vector3d mid(lm.features.p_lo, 0, lm.features.z_slit);
          const calib::Rig::Projection pr = rig.project(apply_transform(cfh, mid));
          cv::Point2d px;
          if (pr.direct_valid && teeth_edge_px(bgr, pr.direct.x, lm, io, &px)) {
            TeethSighting t{jaw, {}, {}};
            ray_in_head(rig, cfh, px, &t.origin, &t.direction);
            teeth.push_back(t);
          }
        } else if (jaw_on && predict_lt_from_chin(jaw_chart, mf.points, &pred)) {
          lt_pred_here = pred;
          if (measure_lt(bgr, rig, cfh, lm, pred, io, &seen)) {
            mf.points.set(kLT, seen);
            pairs_pred.push_back(pred), pairs_meas.push_back(seen);
          }
        }
      } else if (jaw_on && !own_charts) {
        Eigen::Vector3d pred;
        if (predict_lt_from_chin(jaw_chart, mf.points, &pred)) lt_pred_here = pred;
      }
    }
    lt_pred.push_back(mf.points.valid[kLT] ? std::nullopt : lt_pred_here);
    if (!draw_dir.empty() && ob.cfh) {
      cv::Mat img = bgr.clone();
      for (const Blob& b : ob.bd) cv::circle(img, b.px, 4, cv::Scalar(0, 0, 255), 1, cv::LINE_AA);
      for (const Blob& b : ob.bm) cv::circle(img, b.px, 4, cv::Scalar(0, 0, 255), 1, cv::LINE_AA);
      for (int b = 0; b < kBeads; ++b) {
        if (!mf.points.valid[b]) continue;
        const auto pr = rig.project(apply_transform(cfh, mf.points.x[b]));
        for (int v = 0; v < 2; ++v)
          if (v ? pr.mirror_valid : pr.direct_valid)
            cv::putText(img, point_names()[b], (v ? pr.mirror : pr.direct) + cv::Point2d(4, -4),
                        cv::FONT_HERSHEY_PLAIN, 0.7, cv::Scalar(255, 255, 0));
      }
      if (have_lip_px)
        for (const cv::Point2d& p : lip_px)
          cv::circle(img, p, 1, cv::Scalar(0, 255, 255), cv::FILLED, cv::LINE_AA);
      char name[64];
      std::snprintf(name, sizeof name, "/frame_%05d.png", index);
      cv::imwrite(draw_dir + name, img);
    }
    pf.frames.push_back(std::move(mf));
  }
  if (!s.ok() && !s.is_end()) return s;
  if (k != obs.size()) return bad(path + ": recording changed between the two passes");
  // LT where the teeth did not show: the chin prediction through the predictor learned where
  // they did (measured ≈ A·predicted + b).
  if (own_charts && jaw_on) {
    std::string llog;
    Eigen::Vector3d lt;
    if (corpus_lt(teeth, lt_generic, lips_on ? &lip_chart : nullptr, &lt, &llog)) {
      chart_points.set(kLT, lt);
      int carried = 0;
      for (size_t i = 0; i < pf.frames.size(); ++i)
        if (jaw_of_frame[i])
          pf.frames[i].points.set(kLT, apply_transform(*jaw_of_frame[i], lt)), ++carried;
      llog += ", carried by the chin beads into " + std::to_string(carried) + " frames";
    }
    if (log) *log += path + ": " + llog + "\n";
  }
  const LtCorrection corr = fit_lt_correction(pairs_pred, pairs_meas);
  int lt_predicted = 0;
  for (size_t i = 0; i < pf.frames.size(); ++i)
    if (lt_pred[i]) pf.frames[i].points.set(kLT, corr.apply(*lt_pred[i])), ++lt_predicted;
  if (log && (lips_on || jaw_on))
    *log += path + ": lips fitted in " + std::to_string(lips_fitted) + " frames; LT seen in " +
            std::to_string(pairs_meas.size()) + ", predicted in " + std::to_string(lt_predicted) +
            "\n";
  if (labels && o.average_segment) average_segments(*labels, o.average_gate_mm, &pf);
  if (log)
    *log += path + ": " + std::to_string(pf.frames.size()) + " frames measured, head pose in " +
            std::to_string(posed) + ", " + std::to_string(named) + " beads named\n";
  *out = std::move(pf);
  if (reference_used) {
    *reference_used = ref;
    if (own_charts && k0 >= 0)
      reference_used->chart = chart_points, reference_used->has_chart = true;
  }
  return Status::Ok();
}

}  // namespace mother::model
