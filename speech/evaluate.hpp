// speech/evaluate.hpp — synthesis against a reference (a track or the simulator's truth), aligned
// on phoneme events, and the two articulatory checks of the paper: bilabial closure at every
// [p], labiodental raising at every [f].
//
//   speech::Comparison cmp;  std::string why;
//   if (!speech::compare(model, co, utterance.phones, ref_track, ref_labels, {}, &cmp, &why)) ...
//   cmp.final[model::kLipClosing].rms, cmp.vocalic[...].corr, cmp.closures[i].fraction
//
// Alignment: each non-pause label segment gives a landmark (burst = segment end for stops
// p t k, onset = segment start otherwise: espeak-ng's event positions); the label and espeak
// category sequences are matched by longest common subsequence, and reference time maps to
// synthesis time piecewise-linearly through the matched landmarks (slope 1 beyond the ends).
// Scores use the reference frames from the first matched landmark − margin to the last + margin.
// Closure: aperture = z(L17) − z(L22) (inner-lip midpoints, mm) of model.points(params);
// fraction = 1 − aperture(final) / aperture(vocalic) at the consonant's t* (1 = fully closed,
// > 1 = lips pressed). Labiodental raising: z(L22) of the final minus that of the vocalic
// trajectory at [f]'s t* (mm, > 0 = the lower lip rises toward the upper incisors).
//
// Pitfalls: the reference must be of the same utterance: the alignment matches landmarks by
// category (longest common subsequence), so a segment missing on one side is skipped, not
// reported; frames beyond the matched landmarks ± margin are not scored.
// Threads: no shared state; any thread may call these, one writer per object at a time.
#pragma once

#include <array>
#include <string>
#include <vector>

#include "speech/generate.hpp"

namespace mother::speech {

struct Landmark {
  std::string category;
  double t = 0;  // s
};
std::vector<Landmark> landmarks_from_labels(const model::Labels& labels);
std::vector<Landmark> landmarks_from_phones(const std::vector<Phone>& phones);
// Matched (reference t, synthesis t) pairs, by longest common subsequence of categories.
std::vector<std::pair<double, double>> align_landmarks(const std::vector<Landmark>& ref,
                                                       const std::vector<Landmark>& syn);
double warp_time(const std::vector<std::pair<double, double>>& pairs, double t_ref);

struct Score {
  double rms = 0;   // parameter units (corpus SDs)
  double corr = 0;  // Pearson correlation (0 when either side is constant)
};
struct ClosureCheck {
  double t = 0;  // synthesis time of t*
  double aperture_mm = 0, vocalic_aperture_mm = 0, fraction = 0;
};
struct LabiodentalCheck {
  double t = 0;
  double raise_mm = 0;         // z(L22) final − vocalic
  double lip_to_teeth_mm = 0;  // |L22 − UT| on the final trajectory
};

double lip_aperture_mm(const model::FaceModel& m, const model::Params& p);
// At every placed [p] and [f] of a synthesis (evaluated at their exact t*).
void articulation_checks(const model::FaceModel& m, const Coartic& co,
                         const std::vector<Phone>& phones, const GenerateOptions& options,
                         std::vector<ClosureCheck>* closures,
                         std::vector<LabiodentalCheck>* labiodentals);

struct CompareOptions {
  double margin_s = 0.3;  // scored span beyond the first/last matched landmark, [0, 2] s
  bool check(std::string* why) const;
};

struct Comparison {
  int frames = 0, matched = 0, ref_landmarks = 0, syn_landmarks = 0;
  std::array<Score, model::kParams> final, vocalic;
  std::vector<double> t_ref, t_syn;      // the scored frames
  std::vector<model::Params> reference;  // reference parameters at those frames
  Synthesis synthesis;                   // generated at t_syn
  std::vector<ClosureCheck> closures;
  std::vector<LabiodentalCheck> labiodentals;
};

bool compare(const model::FaceModel& m, const Coartic& co, const std::vector<Phone>& phones,
             const Track& reference, const model::Labels& labels, const GenerateOptions& gen,
             const CompareOptions& options, Comparison* out, std::string* why);

}  // namespace mother::speech
