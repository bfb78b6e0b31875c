// model/corpus_chart.hpp — internal to measure_recording (model/measure.cpp): the chart posture
// of a corpus measured without any given chart. Two steps:
//
//   CorpusLabels cl = label_corpus(frames, ref, options, &rig);   // prior: the calibration's
//   int k0 = model::rebase_prior(frames, cl, &ref, &log);         // prior: frame k0's beads
//   cl = label_corpus(frames, ref, options, &rig);                // the names, again
//   model::CorpusCharts c;
//   model::corpus_charts(bgr_of_k0, rig, frames[k0], cl.names[k0], ref, lip_options,
//                        incisor_options, &c, &log);             // lips and chin beads at k0
//
// rebase_prior: the calibration session bites the target, a posture of its own, and the target's
// stem hides the beads near the midline below the nose; so its positions of the moving beads are
// a poor prior for the corpus's. The corpus frame the first labelling named first (nearest to
// the calibration posture in posture space) becomes the chart posture k0: the prior is its named
// beads' positions, and its candidates that no named bead uses — neither the direct nor the
// mirror blob: a ghost pair reuses a named bead's blob — are beads the calibration never saw.
// They get the next free names, by height (highest first), after the calibration's (the naming
// convention of model/reference.hpp, continued). Beads named in the calibration but not at k0
// keep their calibration position as prior.
// corpus_charts: the lip chart at k0 from the generic lip shape (model/lip_shape.hpp) and the
// jaw's chin beads (model/jaw_chart.hpp); `points` receives k0's beads (calibration positions
// where k0 lacks one: a bead the corpus never shows stays a fixed point of the model) and lips.
#pragma once

#include <array>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "model/incisors.hpp"
#include "model/jaw_chart.hpp"
#include "model/label.hpp"
#include "model/lips.hpp"
#include "model/measure.hpp"

namespace mother::model {

// Frame `index` of a recording, decoded as the measurement decodes (chroma restored).
base::Status read_restored(const std::string& path, int index, const ChromaRestoreOptions& options,
                           cv::Mat* bgr);

// Returns k0 (an index into frames), −1 when no frame was named.
// A free candidate is refused when a rival sharing a blob has a residual within
// ambiguity_ratio of its own (a bead and its ghost), or when it lies within known_gate_mm of a
// bead the reference already has (a known bead not named at k0).
int rebase_prior(const std::vector<BeadFrame>& frames, const CorpusLabels& labels, HeadBeads* ref,
                 double ambiguity_ratio, double known_gate_mm, std::string* log);

struct CorpusCharts {
  bool lips_on = false, jaw_on = false;
  LipChart lips;
  LipBias lip_bias = LipBias::Zero();  // the lip features' bias at the chart (model/lips.hpp)
  JawChart jaw;
  PointSet points;  // the chart posture: beads, lips (LT is added by measure_recording)
};
void corpus_charts(const cv::Mat& bgr, const calib::Rig& rig, const BeadFrame& frame,
                   const std::array<int, kBeads>& names, const HeadBeads& ref,
                   const LipOptions& lip_options, const IncisorOptions& incisor_options,
                   CorpusCharts* out, std::string* log);

// The lip chart as the centre of several frames' charts: each frame's chart from its image
// (lip_chart_from_image), its lower lip carried back to the chart posture by the jaw's motion
// (chin beads), the interquartile mean per point and coordinate. Why: the generic shape is
// linear in the width; one posture placed by it (the fixture's chart posture is [f], the lower
// lip tucked under the incisors) carries that posture's departure from the shape into every
// frame, and the centre over the corpus's postures is a typical lip. The interquartile mean
// rather than the median: where the charts spread widely the median jumps between neighbours
// with one usable frame more or less (2 mm of upper-lip depth on a webcam session). `frames`:
// recording frame indices; `cfh`, `points`: their head poses and named beads (head frame). Returns
// the frames used (0: none). `bias`: the charts' feature bias (model/lips.hpp), its
// interquartile mean likewise. The outer points the mirror sees (LipModel::mirror_edge) then
// move in depth by the interquartile mean of (mirror depth − the frame chart's), where the mirror
// saw them in at least half the frames, the others as mirror_depth_fixes below completes them:
// the generic shape's arch is no speaker's own (speakers 7001, 7002 and 8001 of the zoo: 1.2–1.9
// mm too far forward there; docs/notes/model.md).
int central_lip_chart(const std::string& path, const std::vector<int>& frames,
                      const std::vector<Eigen::Matrix4d>& cfh, const std::vector<PointSet>& points,
                      const calib::Rig& rig, const JawChart& jaw,
                      const ChromaRestoreOptions& restore, const LipOptions& lip_options,
                      LipChart* out, LipBias* bias);

// The chart's depth fixes from the mirror's sightings (per lip point: mirror depth − the frame
// chart's depth, mm, one per frame that saw it; `frames` the frames charted). Sightings agree
// when their quartiles are within 2 mm. A point whose agreeing sightings come from at least half
// the frames: their interquartile mean; L05, L07, L11, L13 between two such neighbours: their
// mean; the other points of an outer contour (upper L03..L09, lower L10..L14): the mean over its
// points seen (agreeing) in a quarter of the frames, weighed by their sightings; the corners L01,
// L02 (which the mirror does not reach): the mean of the two contours'. Inner and anterior
// lines: none (0, false). An approximation: the shape's error is taken as even along a contour.
void mirror_depth_fixes(const std::array<std::vector<double>, kLipPoints>& sightings, int frames,
                        std::array<double, kLipPoints>* fix, std::array<bool, kLipPoints>* fixed);

// LT's chart position: the generic lip shape's LT against each frame's lower lip carried back to
// the chart by the jaw (`generic`: homogeneous, chart frame; median per coordinate) is the
// prior, and the lower teeth's rays (lt_from_teeth with that prior) refine it where the teeth
// show in at least 4 agreeing frames; else the prior alone. lips null: the rays alone, or no LT.
// Fills *log with what was used.
bool corpus_lt(const std::vector<TeethSighting>& teeth, const std::vector<Eigen::Vector4d>& generic,
               const LipChart* lips, Eigen::Vector3d* lt, std::string* log);

}  // namespace mother::model
