#include "model/corpus_chart.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <cstdio>
#include <optional>

#include "capture/decode.hpp"
#include "capture/recording.hpp"
#include "model/chroma_restore.hpp"
#include "model/jaw_chart.hpp"
#include "model/lip_shape.hpp"

namespace mother::model {

base::Status read_restored(const std::string& path, int index, const ChromaRestoreOptions& o,
                           cv::Mat* bgr) {
  capture::RecordingReader reader;
  base::Status s = reader.open(path);
  if (!s.ok()) return s;
  capture::Decoder dec;
  capture::Frame f;
  for (int i = 0; (s = reader.read(&f)).ok(); ++i)
    if (i == index) return decode_restored(dec, f, o, bgr);
  return base::Status::Error(base::Status::kBadInput, path + ": no frame " + std::to_string(index));
}

int rebase_prior(const std::vector<BeadFrame>& frames, const CorpusLabels& cl, HeadBeads* ref,
                 double ambiguity_ratio, double known_gate_mm, std::string* log) {
  if (cl.order.empty()) return -1;
  const int k0 = cl.order[0];
  const std::vector<BeadCandidate>& cand = frames[size_t(k0)].candidates;
  const std::array<int, kBeads>& nm = cl.names[size_t(k0)];
  std::vector<bool> used_d, used_m;
  for (const BeadCandidate& c : cand) {
    used_d.resize(std::max<size_t>(used_d.size(), size_t(c.direct + 1)));
    used_m.resize(std::max<size_t>(used_m.size(), size_t(c.mirror + 1)));
  }
  int moved = 0;
  for (int b = 0; b < kBeads; ++b) {
    if (nm[b] < 0) continue;
    used_d[size_t(cand[size_t(nm[b])].direct)] = true;
    used_m[size_t(cand[size_t(nm[b])].mirror)] = true;
    (void)moved;
  }
  // Candidates whose blobs no named bead uses: beads the calibration did not see. Two such
  // candidates sharing a blob are a bead and its ghost: keep the lower residual.
  std::vector<int> fresh;
  std::vector<int> order(cand.size());
  for (size_t i = 0; i < cand.size(); ++i) order[i] = int(i);
  std::sort(order.begin(), order.end(), [&](int a, int b) {
    return cand[size_t(a)].residual_px < cand[size_t(b)].residual_px;
  });
  for (int i : order) {
    const BeadCandidate& c = cand[size_t(i)];
    if (used_d[size_t(c.direct)] || used_m[size_t(c.mirror)]) continue;
    // A rival pair sharing a blob nearly as good: a bead and its ghost, which is which unknown.
    bool ambiguous = false;
    for (const BeadCandidate& r : cand)
      ambiguous = ambiguous || (&r != &c && (r.direct == c.direct || r.mirror == c.mirror) &&
                                r.residual_px < ambiguity_ratio * c.residual_px);
    used_d[size_t(c.direct)] = used_m[size_t(c.mirror)] = true;
    // A known bead not named at k0 (its blobs are free): not a new one.
    bool known = false;
    for (int b = 0; b < kBeads; ++b)
      known = known || (ref->valid[b] && (ref->x[b] - c.x_in_head).norm() < known_gate_mm);
    if (!ambiguous && !known) fresh.push_back(i);
  }
  std::sort(fresh.begin(), fresh.end(), [&](int a, int b) {
    return cand[size_t(a)].x_in_head.z() > cand[size_t(b)].x_in_head.z();
  });
  std::string added;
  int dropped = 0;
  for (int i : fresh) {
    int slot = -1;
    for (int b = 0; b < kBeads && slot < 0; ++b)
      if (!ref->valid[b]) slot = b;
    if (slot < 0) {
      ++dropped;
      continue;
    }
    ref->x[slot] = cand[size_t(i)].x_in_head, ref->valid[slot] = true, ref->rigid[slot] = false;
    added += " " + point_names()[size_t(slot)];
  }
  if (log) {
    *log += "chart posture: the corpus frame nearest the calibration's posture (" +
            std::to_string(moved) + " moving beads' prior from it)";
    if (!added.empty()) *log += "; beads the calibration did not see, named here:" + added;
    if (dropped) *log += "; " + std::to_string(dropped) + " more left unnamed (no free name)";
    *log += "\n";
  }
  return k0;
}

void corpus_charts(const cv::Mat& bgr, const calib::Rig& rig, const BeadFrame& frame,
                   const std::array<int, kBeads>& names, const HeadBeads& ref, const LipOptions& lo,
                   const IncisorOptions& io, CorpusCharts* out, std::string* log) {
  CorpusCharts c;
  for (int b = 0; b < kBeads; ++b) {
    if (names[b] >= 0)
      c.points.set(b, frame.candidates[size_t(names[b])].x_in_head);
    else if (ref.valid[b])
      c.points.set(b, ref.x[b]);
  }
  c.points.set(kUT, Eigen::Vector3d::Zero());
  std::string w;
  c.lips_on = lip_chart_from_image(bgr, rig, frame.camera_from_head, LipShape::generic(), lo,
                                   &c.lips, &c.lip_bias, &w);
  if (log)
    *log += c.lips_on ? std::string("lip chart from the chart posture and the generic lip shape\n")
                      : "lip chart not found at the chart posture (" + w +
                            "): lips and LT not measured\n";
  if (c.lips_on) {
    for (int i = 0; i < kLipPoints; ++i) c.points.set(kFirstLip + i, c.lips[size_t(i)]);
    PointSet seen;  // chin beads from what the chart frame measured, not from the fill
    for (int b = 0; b < kBeads; ++b)
      if (names[b] >= 0) seen.set(b, c.points.x[b]);
    c.jaw_on =
        jaw_chart_from_lips(seen, ref.rigid, c.lips, io.chin_below_lip_mm, io.chin_gate_mm, &c.jaw);
    int from_ref = 0;
    if (!c.jaw_on) {
      // Fewer than 3 chin beads named at the chart posture (merged pairs in the mirror are
      // refused there): those the calibration located stand in at its positions, the posture
      // nearest to this one (a millimetre or so of jaw motion away).
      c.jaw_on = jaw_chart_from_lips(c.points, ref.rigid, c.lips, io.chin_below_lip_mm,
                                     io.chin_gate_mm, &c.jaw);
      for (int b : c.jaw.chin) from_ref += c.jaw_on && !seen.valid[size_t(b)];
    }
    if (log)
      *log += c.jaw_on ? std::to_string(c.jaw.chin.size()) + " chin beads carry the jaw" +
                             (from_ref ? " (" + std::to_string(from_ref) +
                                             " not named at the chart posture: at the "
                                             "calibration's positions)\n"
                                       : std::string("\n"))
                       : std::string(
                             "fewer than 3 moving beads below the lower lip: LT not "
                             "measured\n");
  }
  *out = std::move(c);
}

bool corpus_lt(const std::vector<TeethSighting>& teeth, const std::vector<Eigen::Vector4d>& generic,
               const LipChart* lips, Eigen::Vector3d* lt_out, std::string* log) {
  char line[256];
  // The generic lip shape's LT: the fallback, and the check of the teeth's answer.
  std::optional<Eigen::Vector3d> from_lips;
  if (lips) {
    Eigen::Vector3d x = LipShape::generic().lt_from(*lips);
    if (!generic.empty())
      for (int c = 0; c < 3; ++c) {
        std::vector<double> v;
        for (const Eigen::Vector4d& g : generic) v.push_back(g[c]);
        std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
        x[c] = v[v.size() / 2];
      }
    from_lips = x;
  }
  // The teeth's rays weighed against the lip shape's LT where there is one (lt_from_teeth).
  LtFromTeeth lt = lt_from_teeth(teeth, LtFromTeethOptions{}, from_lips ? &*from_lips : nullptr);
  // Rays that barely turn cross far along their direction: a consistent but wrong depth. The
  // lower teeth sit behind the lower lip, so an answer far from where the lips put LT is refused.
  constexpr double kMaxFromLipsMm = 6;
  if (lt.ok && from_lips && (lt.lt_in_chart - *from_lips).norm() > kMaxFromLipsMm) {
    std::snprintf(line, sizeof line,
                  "their rays cross %.1f mm from where the lips put LT (more than %.0f mm)",
                  (lt.lt_in_chart - *from_lips).norm(), kMaxFromLipsMm);
    lt.ok = false, lt.why = line;
  }
  if (lt.ok) {
    *lt_out = lt.lt_in_chart;
    std::snprintf(line, sizeof line,
                  "LT from the lower teeth's edge in %d of %d frames (rays %.2f mm RMS from it, "
                  "jaw turning %.1f deg)%s",
                  lt.used, lt.seen, lt.rms_mm, lt.spread_deg,
                  from_lips ? ", weighed against the lip shape's LT" : "");
    *log = line;
    return true;
  }
  if (!from_lips) return *log = "LT not measured: " + lt.why, false;
  *lt_out = *from_lips;
  std::snprintf(line, sizeof line,
                "LT from the generic lip shape (median over %zu frames' lips in the jaw's frame; "
                "the lower teeth failed: %s)",
                generic.size(), lt.why.c_str());
  *log = line;
  return true;
}

namespace {
// Per point and coordinate the interquartile mean (the mean of the middle half): as robust as
// the median to the odd frame whose fit went wrong, but where the frames' charts spread
// widely (a speaker whose lips the generic shape fits poorly) the median jumps between
// neighbouring values when one frame more or less is usable — 2 mm of upper-lip depth on a
// webcam session for one frame of 28.
double iq_mean(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  const size_t lo = v.size() / 4, hi = std::max(lo + 1, v.size() - v.size() / 4);
  double sum = 0;
  for (size_t i = lo; i < hi; ++i) sum += v[i];
  return sum / double(hi - lo);
}
}  // namespace

void mirror_depth_fixes(const std::array<std::vector<double>, kLipPoints>& sightings, int frames,
                        std::array<double, kLipPoints>* fix_out,
                        std::array<bool, kLipPoints>* fixed_out) {
  std::array<double, kLipPoints>& fix = *fix_out;
  std::array<bool, kLipPoints>& fixed = *fixed_out;
  fix.fill(0), fixed.fill(false);
  const size_t n_frames = size_t(std::max(frames, 0));
  // Sightings that agree: quartiles within kMaxSpreadMm. The back edge nearest the expected
  // depth is sometimes another run's (two modes 3–3.5 mm apart on the upper laterals of the
  // fixture and of zoo speakers 9001 and 9002); their mean is neither edge.
  constexpr double kMaxSpreadMm = 2.0;
  std::array<double, kLipPoints> mean{};
  std::array<bool, kLipPoints> agree{};
  for (size_t p = 0; p < size_t(kLipPoints); ++p) {
    std::vector<double> v = sightings[p];
    if (v.empty()) continue;
    std::sort(v.begin(), v.end());
    agree[p] = v[3 * v.size() / 4] - v[v.size() / 4] <= kMaxSpreadMm;
    mean[p] = iq_mean(v);
    // Its own fix where the mirror saw it in at least half the frames.
    if (agree[p] && 2 * v.size() >= n_frames) fix[p] = mean[p], fixed[p] = true;
  }
  // The points between a lateral one and the midline's (L05, L07, L11, L13): the mean of the
  // two neighbours' fixes where both are known.
  for (const std::array<int, 3>& t :
       {std::array<int, 3>{4, 3, 5}, {6, 5, 7}, {10, 9, 11}, {12, 11, 13}}) {
    const size_t p = size_t(t[0]), a = size_t(t[1]), b = size_t(t[2]);
    if (!fixed[p] && fixed[a] && fixed[b]) fix[p] = 0.5 * (fix[a] + fix[b]), fixed[p] = true;
  }
  // The other points of an outer contour (upper L03..L09, lower L10..L14): the mean of its
  // points' agreeing sightings where the mirror saw them in a quarter of the frames at least,
  // weighed by their number; the corners, which the mirror does not reach, the mean of the two
  // contours'. The generic shape's error is a shape's, smooth along a contour: on zoo speakers
  // 9001, 9003 and 9005 the unfixed points were off by about what their contour's seen ones
  // were (docs/notes/model.md). An approximation: a contour's midline can differ from its sides
  // by a millimetre.
  auto contour_mean = [&](int first, int last, double* m) {
    double sum = 0, n = 0;
    for (int q = first; q <= last; ++q) {
      const size_t k = sightings[size_t(q)].size();
      if (agree[size_t(q)] && 4 * k >= n_frames && k >= 3)
        sum += double(k) * mean[size_t(q)], n += double(k);
    }
    if (n > 0) *m = sum / n;
    return n > 0;
  };
  double up = 0, lo = 0;
  const bool has_up = contour_mean(2, 8, &up), has_lo = contour_mean(9, 13, &lo);
  auto fill = [&](int first, int last, double m) {
    for (int q = first; q <= last; ++q)
      if (!fixed[size_t(q)]) fix[size_t(q)] = m, fixed[size_t(q)] = true;
  };
  if (has_up) fill(2, 8, up);
  if (has_lo) fill(9, 13, lo);
  if (has_up || has_lo) fill(0, 1, has_up && has_lo ? 0.5 * (up + lo) : has_up ? up : lo);
}

int central_lip_chart(const std::string& path, const std::vector<int>& frames,
                      const std::vector<Eigen::Matrix4d>& cfh, const std::vector<PointSet>& points,
                      const calib::Rig& rig, const JawChart& jaw,
                      const ChromaRestoreOptions& restore, const LipOptions& lo, LipChart* out,
                      LipBias* bias) {
  std::vector<LipChart> charts;
  std::vector<LipBias> biases;
  std::array<std::vector<double>, kLipPoints> depth_fix;
  capture::RecordingReader reader;
  if (!reader.open(path).ok()) return 0;
  capture::Decoder dec;
  capture::Frame f;
  cv::Mat bgr;
  size_t next = 0;
  for (int i = 0; next < frames.size() && reader.read(&f).ok(); ++i) {
    if (i != frames[next]) continue;
    const size_t k = next++;
    Eigen::Matrix4d j;
    if (!jaw_from_chin(jaw, points[k], &j) || !decode_restored(dec, f, restore, &bgr).ok())
      continue;
    LipChart c;
    LipBias b;
    std::string why;
    if (!lip_chart_from_image(bgr, rig, cfh[k], LipShape::generic(), lo, &c, &b, &why)) continue;
    // The outer points the mirror sees, against the shape's depth (the search from where the
    // learned offset says the edge should be).
    const LipModel& lm = LipModel::generic();
    for (int p = 0; p < kLipPoints; ++p) {
      double seen;
      if (mirror_contour_depth(bgr, rig, cfh[k], c[p].y(), c[p].z(),
                               c[p].x() - lm.mirror_dx[size_t(p)], LipModel::mirror_edge(p), lo,
                               &seen))
        depth_fix[size_t(p)].push_back(seen + lm.mirror_dx[size_t(p)] - c[p].x());
    }
    const Eigen::Matrix4d back = j.inverse();  // frame → chart posture
    for (int p = 0; p < kLipPoints; ++p)
      if (lip_is_lower(p)) c[p] = apply_transform(back, c[p]);
    charts.push_back(c), biases.push_back(b);
  }
  if (charts.empty()) return 0;
  // Per point and coordinate the interquartile mean (iq_mean).
  for (int a = 0; a < 3; ++a) {
    std::vector<double> v;
    for (int p = 0; p < kLipPoints; ++p) {
      v.clear();
      for (const LipChart& c : charts) v.push_back(c[p][a]);
      (*out)[p][a] = iq_mean(v);
    }
    v.clear();
    for (const LipBias& b : biases) v.push_back(b[a]);
    (*bias)[a] = iq_mean(v);
  }
  // The chart's depth where the mirror saw the point (a lower-lip point's fix was measured in
  // its frame: the jaw's turn back to the chart posture, a few degrees, keeps a depth shift
  // nearly a depth shift).
  std::array<double, kLipPoints> fix{};
  std::array<bool, kLipPoints> fixed{};
  mirror_depth_fixes(depth_fix, int(charts.size()), &fix, &fixed);
  for (int p = 0; p < kLipPoints; ++p)
    if (fixed[size_t(p)]) (*out)[p].x() += fix[size_t(p)];
  return int(charts.size());
}

}  // namespace mother::model
