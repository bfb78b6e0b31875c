#include "tracker/segments.hpp"

#include "model/points.hpp"

namespace mother::tracker {

base::Status load_segments(const std::string& path, std::vector<PhonemeSegment>* out,
                              double* fps) {
  model::Labels labels;
  base::Status s = model::load_labels(path, &labels, /*unique_names=*/false);
  if (!s.ok()) return s;
  out->clear();
  for (const model::Segment& g : labels.segments)
    out->push_back({g.name, g.first_frame, g.last_frame});
  if (out->empty())
    return base::Status::Error(base::Status::kBadInput, path + ": no segments");
  *fps = labels.fps;
  return base::Status::Ok();
}

}  // namespace mother::tracker
