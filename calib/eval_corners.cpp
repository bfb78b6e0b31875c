#include "calib/eval_corners.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <random>

namespace mother::calib {

using base::Status;
using nlohmann::json;

namespace {

Rig rig_from_truth(const json& r) {
  Rig g;
  g.image_size = {r.at("image_size")[0].get<int>(), r.at("image_size")[1].get<int>()};
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) g.K(i, j) = r.at("K")[i][j].get<double>();
  for (int i = 0; i < 5; ++i) g.dist[i] = r.at("dist")[i].get<double>();
  auto rect = [](const json& a) {
    return capture::PixelRect{a[0].get<int>(), a[1].get<int>(), a[2].get<int>(), a[3].get<int>()};
  };
  g.split.direct = rect(r.at("split").at("direct"));
  g.split.mirror = rect(r.at("split").at("mirror"));
  const json& m = r.at("mirror");
  g.mirror_normal = {m.at("normal")[0].get<double>(), m.at("normal")[1].get<double>(),
                     m.at("normal")[2].get<double>()};
  g.mirror_distance_mm = m.at("distance_mm").get<double>();
  return g;
}

Eigen::Matrix4d mat4(const json& a) {
  Eigen::Matrix4d m;
  for (int r = 0; r < 4; ++r)
    for (int c = 0; c < 4; ++c) m(r, c) = a.at(r).at(c).get<double>();
  return m;
}

// The truth file's rig and each frame's camera_from_target.
Status load_truth(const std::string& truth_path, Rig* rig, std::map<int, Eigen::Matrix4d>* cft) {
  json t;
  try {
    std::ifstream f(truth_path);
    if (!f) return Status::Error(Status::kBadInput, truth_path + ": cannot read");
    t = json::parse(f);
    *rig = rig_from_truth(t.at("rig"));
    for (const json& fr : t.at("frames"))
      (*cft)[fr.at("index").get<int>()] = mat4(fr.at("camera_from_target"));
  } catch (const std::exception& e) {
    return Status::Error(Status::kBadInput,
                         truth_path + ": not a simulator truth file (" + e.what() + ")");
  }
  return Status::Ok();
}

}  // namespace

Status replace_corners_with_truth(const std::string& truth_path, const TargetLayout& layout,
                                  double sigma_px, uint64_t seed, std::vector<FrameTags>* frames,
                                  int views) {
  Rig rig;
  std::map<int, Eigen::Matrix4d> cft;
  Status s = load_truth(truth_path, &rig, &cft);
  if (!s.ok()) return s;
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> noise(0.0, sigma_px);
  for (FrameTags& ft : *frames) {
    auto it = cft.find(ft.frame_in_source);
    if (it == cft.end()) continue;
    for (TagDetection& d : ft.tags) {
      const TagGeometry* g = layout.find(d.id);
      if (!g || d.view == TagView::kWhole) continue;
      if (!(views & (d.view == TagView::kMirror ? 2 : 1))) continue;
      for (int k = 0; k < 4; ++k) {
        const Eigen::Vector3d x = (it->second * g->corners_in_target[k].homogeneous()).head<3>();
        const Rig::Projection p = rig.project(x);
        const cv::Point2d c = d.view == TagView::kMirror ? p.mirror : p.direct;
        d.corners[k] = cv::Point2d(c.x + noise(rng), c.y + noise(rng));
      }
    }
  }
  return Status::Ok();
}

Status corner_errors_vs_truth(const std::string& truth_path, const std::vector<FrameTags>& frames,
                              const TargetLayout& layout, CornerErrors* out, double outlier_px) {
  *out = {};
  Rig rig;
  std::map<int, Eigen::Matrix4d> cft;
  Status st = load_truth(truth_path, &rig, &cft);
  if (!st.ok()) return st;
  {
    std::vector<double> err[2], tag_bias[2];
    double ss_hidden[2] = {0, 0};
    double ss_side[2][4] = {};
    double outward[2] = {0, 0};
    cv::Point2d mean[2];
    for (const FrameTags& ft : frames) {
      auto it = cft.find(ft.frame_in_source);
      if (it == cft.end()) continue;
      ++out->frames;
      for (const TagDetection& d : ft.tags) {
        const TagGeometry* g = layout.find(d.id);
        if (!g || d.view == TagView::kWhole) continue;
        const int v = d.view == TagView::kMirror;
        std::array<cv::Point2d, 4> truth;
        bool valid = true;
        for (int k = 0; k < 4; ++k) {
          const Eigen::Vector3d x = (it->second * g->corners_in_target[k].homogeneous()).head<3>();
          const Rig::Projection p = rig.project(x);
          truth[k] = v ? p.mirror : p.direct;
          valid = valid && (v ? p.mirror_valid : p.direct_valid);
        }
        double worst = 0, ss = 0;
        for (int k = 0; k < 4; ++k) {
          worst = std::max(worst, cv::norm(d.corners[k] - truth[k]));
          ss += std::pow(cv::norm(d.corners[k] - truth[k]), 2);
        }
        if (valid && d.occluded) {
          ++out->view[v].hidden_tags;
          ss_hidden[v] += ss;
          continue;
        }
        if (!valid || worst > outlier_px) {
          ++out->view[v].outliers;
          continue;
        }
        const cv::Point2d ctr = (truth[0] + truth[1] + truth[2] + truth[3]) / 4;
        double side = 1e9;
        for (int k = 0; k < 4; ++k) side = std::min(side, cv::norm(truth[(k + 1) % 4] - truth[k]));
        int bin = 0;
        while (bin < 3 && side >= CornerErrorStats::kSideBinsPx[bin + 1]) ++bin;
        cv::Point2d tag_mean(0, 0);
        for (int k = 0; k < 4; ++k) {
          const cv::Point2d e = d.corners[k] - truth[k];
          err[v].push_back(cv::norm(e));
          ss_side[v][bin] += e.dot(e);
          ++out->view[v].corners_by_side[bin];
          outward[v] += e.dot((truth[k] - ctr) / cv::norm(truth[k] - ctr));
          mean[v] += e;
          tag_mean += e / 4;
        }
        tag_bias[v].push_back(tag_mean.dot(tag_mean));
      }
    }
    for (int v = 0; v < 2; ++v) {
      CornerErrorStats& s = out->view[v];
      if (s.hidden_tags) s.hidden_rms_px = std::sqrt(ss_hidden[v] / (4.0 * s.hidden_tags));
      s.corners = int(err[v].size());
      if (!s.corners) continue;
      double ss = 0, tb = 0;
      for (double e : err[v]) ss += e * e;
      for (double b : tag_bias[v]) tb += b;
      s.rms_px = std::sqrt(ss / s.corners);
      s.tag_bias_rms_px = std::sqrt(tb / double(tag_bias[v].size()));
      s.outward_px = outward[v] / s.corners;
      s.mean_px = mean[v] / double(s.corners);
      for (int b = 0; b < 4; ++b)
        if (s.corners_by_side[b])
          s.rms_by_side_px[b] = std::sqrt(ss_side[v][b] / s.corners_by_side[b]);
      std::sort(err[v].begin(), err[v].end());
      s.median_px = err[v][err[v].size() / 2];
      s.p95_px = err[v][std::min(err[v].size() - 1, err[v].size() * 95 / 100)];
    }
  }
  return Status::Ok();
}

std::string corner_errors_table(const CornerErrors& e) {
  std::string s;
  char line[256];
  for (int v = 0; v < 2; ++v) {
    const CornerErrorStats& c = e.view[v];
    std::snprintf(line, sizeof line,
                  "  corners vs truth, %-6s: %5d corners, RMS %.3f px, median %.3f, p95 %.3f, "
                  "per-tag bias RMS %.3f, outward %+.3f, mean (%+.3f, %+.3f); %d tags left out\n",
                  v ? "mirror" : "direct", c.corners, c.rms_px, c.median_px, c.p95_px,
                  c.tag_bias_rms_px, c.outward_px, c.mean_px.x, c.mean_px.y, c.outliers);
    s += line;
    static const char* const kBin[4] = {"< 24", "24-36", "36-48", ">= 48"};
    s += "    RMS by shortest side:";
    for (int b = 0; b < 4; ++b) {
      std::snprintf(line, sizeof line, "%s %s px %.3f (%d)", b ? "," : "", kBin[b],
                    c.rms_by_side_px[b], c.corners_by_side[b]);
      s += line;
    }
    s += "\n";
    if (c.hidden_tags) {
      std::snprintf(line, sizeof line,
                    "    flagged partly hidden (left out of calibration): %d tags, corner RMS "
                    "%.3f px\n",
                    c.hidden_tags, c.hidden_rms_px);
      s += line;
    }
  }
  return s;
}

}  // namespace mother::calib
