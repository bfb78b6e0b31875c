#include "calib/report.hpp"

#include <Eigen/Geometry>
#include <cmath>
#include <fstream>
#include <iomanip>
#include <map>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <sstream>

namespace mother::calib {

using base::Status;
using nlohmann::json;

namespace {

json mat(const Eigen::Matrix4d& m) {
  json a = json::array();
  for (int r = 0; r < 4; ++r) a.push_back({m(r, 0), m(r, 1), m(r, 2), m(r, 3)});
  return a;
}
json mat(const cv::Matx33d& m) {
  return {{m(0, 0), m(0, 1), m(0, 2)}, {m(1, 0), m(1, 1), m(1, 2)}, {m(2, 0), m(2, 1), m(2, 2)}};
}
json vec(const cv::Vec<double, 5>& d) { return {d[0], d[1], d[2], d[3], d[4]}; }
json rect(const capture::PixelRect& r) { return {r.x, r.y, r.w, r.h}; }

json figures(const TruthFigures& f) {
  return {{"rms_px", f.rms_px},
          {"mirror_normal_deg", f.normal_deg},
          {"mirror_distance_mm", f.distance_mm},
          {"focal_pct", f.focal_pct},
          {"principal_point_px", f.principal_px},
          {"points_rms_mm", f.points_rms_mm},
          {"points", f.points},
          {"camera_from_head_rot_rms_deg", f.head_rot_rms_deg},
          {"camera_from_head_rot_max_deg", f.head_rot_max_deg},
          {"camera_from_head_t_rms_mm", f.head_t_rms_mm},
          {"camera_from_head_t_max_mm", f.head_t_max_mm},
          {"frames", f.frames}};
}

Eigen::Matrix4d mat4(const json& j) {
  Eigen::Matrix4d m;
  for (int r = 0; r < 4; ++r)
    for (int c = 0; c < 4; ++c) m(r, c) = j.at(r).at(c).get<double>();
  return m;
}

void pose_error(const Eigen::Matrix4d& a, const Eigen::Matrix4d& b, double* rot_deg, double* t) {
  Eigen::Matrix3d R = a.topLeftCorner<3, 3>().transpose() * b.topLeftCorner<3, 3>();
  *rot_deg = Eigen::AngleAxisd(R).angle() * 180 / M_PI;
  *t = (a.block<3, 1>(0, 3) - b.block<3, 1>(0, 3)).norm();
}

double angle_deg(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  return std::atan2(a.cross(b).norm(), a.dot(b)) * 180 / M_PI;
}

}  // namespace

std::string report_json(const CalibResult& r, const ReportInputs& in, const TruthFigures* ours,
                        const TruthFigures* base) {
  const Rig& g = r.rig;
  json j;
  j["recordings"] = in.recordings;
  j["layout"] = in.layout;
  if (!in.intrinsics.empty()) j["intrinsics_fixed_from"] = in.intrinsics;
  j["date"] = g.date;
  if (!r.time_s.empty()) {
    json t = json::object();
    double total = 0;
    for (const auto& [stage, sec] : r.time_s) t[stage] = sec, total += sec;
    t["total"] = total;
    j["time_s"] = t;  // wall time per stage (CalibResult::time_s), not a figure of the rig
  }
  j["image_size"] = {g.image_size.width, g.image_size.height};
  j["split"] = {{"direct", rect(g.split.direct)}, {"mirror", rect(g.split.mirror)}};
  j["rms_px"] = {{"direct", g.rms_direct_px}, {"mirror", g.rms_mirror_px}, {"all", g.rms_all_px}};
  j["K"] = mat(g.K);
  j["dist"] = vec(g.dist);
  if (g.intrinsics_only) {
    j["intrinsics_only"] = true;
    j["mirror"] = nullptr;  // not calibrated: a grid session for --intrinsics
  } else {
    j["mirror"] = {{"normal", {g.mirror_normal.x(), g.mirror_normal.y(), g.mirror_normal.z()}},
                   {"distance_mm", g.mirror_distance_mm}};
  }
  if (r.uncertainty.ok) {
    const Uncertainty& u = r.uncertainty;
    j["precision_1sigma"] = {
        {"sigma_px", u.sigma_px},
        {"K_std", {u.intr_std[0], u.intr_std[1], u.intr_std[2], u.intr_std[3]}},
        {"dist_std", std::vector<double>(u.dist_std, u.dist_std + 5)},
        {"principal_point_px", u.principal_point_px()},
        {"mirror_normal_deg", u.mirror_normal_std_deg},
        {"mirror_distance_mm", u.mirror_distance_std_mm}};
  }
  j["edge_bias_px"] = {
      {"direct", {{"border_fit", r.edge_bias_px[0][0]}, {"grid_fit", r.edge_bias_px[0][1]}}},
      {"mirror", {{"border_fit", r.edge_bias_px[1][0]}, {"grid_fit", r.edge_bias_px[1][1]}}}};
  j["frames_used"] = g.frames_used;
  j["corners"] = {{"direct", r.corners_direct}, {"mirror", r.corners_mirror}};
  json rej = json::array();
  for (const Rejection& x : r.rejected) rej.push_back({{"index", x.index}, {"why", x.why}});
  j["frames_rejected"] = rej;
  json fr = json::array();
  for (const FrameResult& f : r.frames)
    fr.push_back({{"index", f.index},
                  {"rms_px", f.rms_px},
                  {"rms_direct_px", f.rms_direct_px},
                  {"rms_mirror_px", f.rms_mirror_px},
                  {"tags_direct", f.tags_direct},
                  {"tags_mirror", f.tags_mirror},
                  {"camera_from_head", mat(f.camera_from_head)},
                  {"camera_from_target", mat(f.camera_from_target)}});
  j["frames"] = fr;
  j["coverage"] = {{"direct", r.coverage_direct}, {"mirror", r.coverage_mirror}, {"grid", "10x10"}};
  j["warnings"] = r.warnings;
  j["tags_dropped"] = {{"near_view_edge", r.tags_at_border},
                       {"partly_hidden", r.tags_occluded},
                       {"oblique", r.tags_oblique},
                       {"outliers", r.tags_rejected}};
  j["start"] = {
      {"K", mat(r.start.K)},
      {"mirror",
       {{"normal",
         {r.start.mirror_normal.x(), r.start.mirror_normal.y(), r.start.mirror_normal.z()}},
        {"distance_mm", r.start.mirror_distance_mm}}}};
  const BaselineResult& b = r.baseline;
  if (b.ok) {
    j["baseline"] = {
        {"method", b.method},
        {"frames", b.frames},
        {"rms_px", {{"direct", b.rms_direct_px}, {"mirror", b.rms_mirror_px}, {"all", b.rms_px}}},
        {"K", mat(b.K1)},
        {"dist", vec(b.dist1)},
        {"K_mirror_view", mat(b.K2)},
        {"dist_mirror_view", vec(b.dist2)},
        {"mirror_view_from_camera", {{"R", mat(b.R)}, {"T", {b.T[0], b.T[1], b.T[2]}}}},
        {"mirror",
         {{"normal", {b.implied_normal.x(), b.implied_normal.y(), b.implied_normal.z()}},
          {"distance_mm", b.implied_distance_mm}}}};
  } else {
    j["baseline"] = {{"error", b.why}};
  }
  if (ours && base) j["vs_truth"] = {{"ours", figures(*ours)}, {"baseline", figures(*base)}};
  return j.dump(2) + "\n";
}

Status write_text(const std::string& path, const std::string& text) {
  std::ofstream f(path);
  if (!f) return Status::Errno(errno ? errno : EACCES, path + ": cannot write");
  f << text;
  f.close();
  if (!f) return Status::Errno(EIO, path + ": write failed");
  return Status::Ok();
}

Status write_plot(const std::string& path, const CalibResult& r) {
  const int W = 1200, H = 760;
  cv::Mat img(H, W, CV_8UC3, cv::Scalar(255, 255, 255));
  const cv::Scalar kDirect(200, 120, 40), kMirror(40, 140, 230), kGrey(120, 120, 120);
  auto text = [&](const std::string& s, cv::Point p, double scale = 0.5, cv::Scalar c = {0, 0, 0}) {
    cv::putText(img, s, p, cv::FONT_HERSHEY_SIMPLEX, scale, c, 1, cv::LINE_AA);
  };
  // Top: per-frame RMS bars (direct | mirror), with the overall figures.
  const cv::Rect chart(70, 50, W - 100, 330);
  double ymax = 0.1;
  for (const FrameResult& f : r.frames) ymax = std::max({ymax, f.rms_direct_px, f.rms_mirror_px});
  ymax *= 1.15;
  cv::rectangle(img, chart, kGrey);
  for (int k = 0; k <= 4; ++k) {
    const int y = chart.y + chart.height - int(chart.height * k / 4.0);
    cv::line(img, {chart.x, y}, {chart.x + chart.width, y}, cv::Scalar(225, 225, 225));
    std::ostringstream s;
    s << std::fixed << std::setprecision(2) << ymax * k / 4;
    text(s.str(), {chart.x - 45, y + 5}, 0.4);
  }
  const int n = std::max<int>(1, int(r.frames.size()));
  const double bw = double(chart.width) / n;
  for (int i = 0; i < int(r.frames.size()); ++i) {
    const FrameResult& f = r.frames[i];
    const int x0 = chart.x + int(i * bw);
    const int w = std::max(1, int(bw / 2) - 1);
    auto bar = [&](double v, int x, cv::Scalar c) {
      const int h = int(chart.height * v / ymax);
      cv::rectangle(img, cv::Rect(x, chart.y + chart.height - h, w, h), c, cv::FILLED);
    };
    bar(f.rms_direct_px, x0 + 1, kDirect);
    bar(f.rms_mirror_px, x0 + 1 + w, kMirror);
    if (n <= 40 || i % 5 == 0)
      text(std::to_string(f.index), {x0, chart.y + chart.height + 15}, 0.35);
  }
  std::ostringstream title;
  title << std::fixed << std::setprecision(3) << "per-frame RMS reprojection error (px): direct "
        << r.rig.rms_direct_px << ", mirror " << r.rig.rms_mirror_px << ", all " << r.rig.rms_all_px
        << "   frames used " << r.frames.size() << ", rejected " << r.rejected.size();
  text(title.str(), {chart.x, 30}, 0.55);
  if (r.baseline.ok) {
    std::ostringstream s;
    s << std::fixed << std::setprecision(3) << "baseline (two free cameras): direct "
      << r.baseline.rms_direct_px << ", mirror " << r.baseline.rms_mirror_px << ", all "
      << r.baseline.rms_px;
    text(s.str(), {chart.x, chart.y + chart.height + 35}, 0.45, kGrey);
  }
  cv::rectangle(img, cv::Rect(W - 230, 60, 12, 12), kDirect, cv::FILLED);
  text("direct", {W - 212, 71}, 0.45);
  cv::rectangle(img, cv::Rect(W - 140, 60, 12, 12), kMirror, cv::FILLED);
  text("mirror", {W - 122, 71}, 0.45);
  // Bottom: coverage of each view (10×10 grid cells touched, corners as dots).
  const cv::Size fs = r.rig.image_size;
  const double scale = std::min(560.0 / fs.width, 300.0 / fs.height);
  const cv::Point org(70, 430);
  const cv::Rect frame_box(org, cv::Size(int(fs.width * scale), int(fs.height * scale)));
  cv::rectangle(img, frame_box, kGrey);
  const capture::PixelRect views[2] = {r.rig.split.direct, r.rig.split.mirror};
  for (int v = 0; v < 2; ++v) {
    const capture::PixelRect& pr = views[v];
    std::vector<bool> hit(100, false);
    for (const cv::Point2d& q : r.corners_px[v]) {
      int cx = int(std::floor((q.x - pr.x + 0.5) * 10 / pr.w)),
          cy = int(std::floor((q.y - pr.y + 0.5) * 10 / pr.h));
      if (cx >= 0 && cx < 10 && cy >= 0 && cy < 10) hit[cy * 10 + cx] = true;
    }
    for (int c = 0; c < 100; ++c) {
      const double x = pr.x + pr.w * (c % 10) / 10.0, y = pr.y + pr.h * (c / 10) / 10.0;
      cv::Rect cell(org.x + int(x * scale), org.y + int(y * scale), int(pr.w * scale / 10),
                    int(pr.h * scale / 10));
      cv::rectangle(img, cell, hit[c] ? cv::Scalar(200, 240, 200) : cv::Scalar(245, 245, 245),
                    cv::FILLED);
      cv::rectangle(img, cell, cv::Scalar(225, 225, 225));
    }
    for (const cv::Point2d& q : r.corners_px[v])
      cv::circle(img, org + cv::Point(int(q.x * scale), int(q.y * scale)), 1, v ? kMirror : kDirect,
                 cv::FILLED);
  }
  std::ostringstream cov;
  cov << std::fixed << std::setprecision(0) << "coverage (10x10 grid per view): direct "
      << 100 * r.coverage_direct << " %, mirror " << 100 * r.coverage_mirror << " %";
  text(cov.str(), {org.x, org.y - 12}, 0.5);
  // Right of the coverage picture: the calibration in numbers.
  std::vector<std::string> lines;
  auto num = [](double v, int p) {
    std::ostringstream s;
    s << std::fixed << std::setprecision(p) << v;
    return s.str();
  };
  const Rig& g = r.rig;
  lines.push_back("fx " + num(g.K(0, 0), 2) + "  fy " + num(g.K(1, 1), 2));
  lines.push_back("cx " + num(g.K(0, 2), 2) + "  cy " + num(g.K(1, 2), 2));
  if (r.uncertainty.ok && r.uncertainty.intr_std[0] > 0)
    lines.push_back("1 sigma: f " + num(r.uncertainty.intr_std[0], 2) + " px, centre " +
                    num(r.uncertainty.principal_point_px(), 2) + " px");
  lines.push_back("k1 " + num(g.dist[0], 4) + " k2 " + num(g.dist[1], 4) + " k3 " +
                  num(g.dist[4], 4));
  lines.push_back("p1 " + num(g.dist[2], 5) + " p2 " + num(g.dist[3], 5));
  if (g.intrinsics_only) {
    lines.push_back("mirror: not calibrated (intrinsics only)");
  } else {
    lines.push_back("mirror n (" + num(g.mirror_normal.x(), 4) + ", " +
                    num(g.mirror_normal.y(), 4) + ", " + num(g.mirror_normal.z(), 4) + ")");
    lines.push_back("mirror d " + num(g.mirror_distance_mm, 2) + " mm");
  }
  for (size_t i = 0; i < r.rejected.size() && i < 6; ++i)
    lines.push_back("rejected " + std::to_string(r.rejected[i].index) + ": " +
                    r.rejected[i].why.substr(0, 42));
  for (size_t i = 0; i < lines.size(); ++i)
    text(lines[i], {frame_box.x + frame_box.width + 30, org.y + 20 + int(i) * 24}, 0.5);
  try {
    if (!cv::imwrite(path, img)) return Status::Errno(EACCES, path + ": cannot write the plot");
  } catch (const cv::Exception& e) {
    return Status::Error(EINVAL, path + ": " + e.what());
  }
  return Status::Ok();
}

Status compare_with_truth(const std::string& truth_path, const CalibResult& r,
                          const TargetLayout& layout, TruthFigures* ours, TruthFigures* base) {
  json t;
  try {
    std::ifstream f(truth_path);
    if (!f) return Status::Error(Status::kBadInput, truth_path + ": cannot read");
    t = json::parse(f);
    const json& rig = t.at("rig");
    Eigen::Vector3d n_true(rig.at("mirror").at("normal").at(0).get<double>(),
                           rig.at("mirror").at("normal").at(1).get<double>(),
                           rig.at("mirror").at("normal").at(2).get<double>());
    const double d_true = rig.at("mirror").at("distance_mm").get<double>();
    const double fx = rig.at("K").at(0).at(0).get<double>(),
                 fy = rig.at("K").at(1).at(1).get<double>();
    const double cx = rig.at("K").at(0).at(2).get<double>(),
                 cy = rig.at("K").at(1).at(2).get<double>();
    std::map<int, const json*> frames;
    for (const json& fr : t.at("frames")) frames[fr.at("index").get<int>()] = &fr;

    auto intrinsics = [&](TruthFigures* F, const cv::Matx33d& K, const Eigen::Vector3d& n,
                          double d) {
      F->normal_deg = angle_deg(n, n_true);
      F->distance_mm = std::abs(d - d_true);
      F->focal_pct = 100 * std::max(std::abs(K(0, 0) / fx - 1), std::abs(K(1, 1) / fy - 1));
      F->principal_px = std::hypot(K(0, 2) - cx, K(1, 2) - cy);
    };
    intrinsics(ours, r.rig.K, r.rig.mirror_normal, r.rig.mirror_distance_mm);
    if (r.rig.intrinsics_only) ours->normal_deg = ours->distance_mm = std::nan("");
    ours->rms_px = r.rig.rms_all_px;
    if (r.baseline.ok) {
      intrinsics(base, r.baseline.K1, r.baseline.implied_normal, r.baseline.implied_distance_mm);
      base->rms_px = r.baseline.rms_px;
    }
    // Points seen in both views, every truth frame.
    double s_ours = 0, s_base = 0;
    int n_ours = 0, n_base = 0;
    for (const auto& [index, frp] : frames) {
      const json& fr = *frp;
      const Eigen::Matrix4d cfh = mat4(fr.at("camera_from_head"));
      const json& pin = fr.at("points_in_head");
      const json& pd = fr.at("points_px").at("direct");
      const json& pm = fr.at("points_px").at("mirror");
      for (size_t i = 0; i < pin.size() && !r.rig.intrinsics_only; ++i) {
        if (pd.at(i).is_null() || pm.at(i).is_null()) continue;
        Eigen::Vector4d xh(pin[i][0].get<double>(), pin[i][1].get<double>(),
                           pin[i][2].get<double>(), 1);
        const Eigen::Vector3d x = (cfh * xh).head<3>();
        const cv::Point2d a(pd[i][0].get<double>(), pd[i][1].get<double>());
        const cv::Point2d b(pm[i][0].get<double>(), pm[i][1].get<double>());
        Rig::Triangulation tr = r.rig.triangulate(a, b);
        if (tr.ok) s_ours += (tr.x_in_camera - x).squaredNorm(), ++n_ours;
        Eigen::Vector3d xb;
        if (r.baseline.ok && r.baseline.triangulate(a, b, &xb))
          s_base += (xb - x).squaredNorm(), ++n_base;
      }
    }
    ours->points = n_ours;
    ours->points_rms_mm = n_ours ? std::sqrt(s_ours / n_ours) : std::nan("");
    base->points = n_base;
    base->points_rms_mm = n_base ? std::sqrt(s_base / n_base) : std::nan("");
    // Head poses of the used frames.
    auto poses = [&](TruthFigures* F, const std::vector<int>& idx,
                     const std::vector<Eigen::Matrix4d>& cft) {
      double sr = 0, st = 0;
      for (size_t i = 0; i < idx.size(); ++i) {
        auto it = frames.find(idx[i]);
        if (it == frames.end()) continue;
        double rot, tt;
        pose_error(cft[i] * layout.target_from_head, mat4(it->second->at("camera_from_head")), &rot,
                   &tt);
        sr += rot * rot;
        st += tt * tt;
        F->head_rot_max_deg = std::max(F->head_rot_max_deg, rot);
        F->head_t_max_mm = std::max(F->head_t_max_mm, tt);
        ++F->frames;
      }
      if (F->frames) {
        F->head_rot_rms_deg = std::sqrt(sr / F->frames);
        F->head_t_rms_mm = std::sqrt(st / F->frames);
      }
    };
    std::vector<int> idx;
    std::vector<Eigen::Matrix4d> cft;
    for (const FrameResult& f : r.frames)
      idx.push_back(f.index), cft.push_back(f.camera_from_target);
    poses(ours, idx, cft);
    if (r.baseline.ok) poses(base, r.baseline.frame_index, r.baseline.camera_from_target);
  } catch (const std::exception& e) {
    return Status::Error(Status::kBadInput,
                         truth_path + ": not a simulator truth file (" + e.what() + ")");
  }
  ours->ok = true;
  base->ok = r.baseline.ok;
  return Status::Ok();
}

std::string figures_table(const TruthFigures& o, const TruthFigures& b) {
  std::ostringstream s;
  s << std::fixed;
  auto row = [&](const char* name, double x, double y, int p, const char* unit) {
    s << "  " << std::left << std::setw(34) << name << std::right << std::setprecision(p)
      << std::setw(10) << x << std::setw(12) << (b.ok ? y : NAN) << "  " << unit << "\n";
  };
  s << "  " << std::left << std::setw(34) << "figure (vs truth)" << std::right << std::setw(10)
    << "ours" << std::setw(12) << "baseline"
    << "\n";
  row("RMS reprojection", o.rms_px, b.rms_px, 4, "px");
  row("mirror normal error", o.normal_deg, b.normal_deg, 4, "deg");
  row("mirror distance error", o.distance_mm, b.distance_mm, 3, "mm");
  row("focal length error", o.focal_pct, b.focal_pct, 4, "%");
  row("principal point error", o.principal_px, b.principal_px, 3, "px");
  row("triangulated truth points, RMS", o.points_rms_mm, b.points_rms_mm, 4, "mm");
  row("camera_from_head rotation, RMS", o.head_rot_rms_deg, b.head_rot_rms_deg, 4, "deg");
  row("camera_from_head rotation, max", o.head_rot_max_deg, b.head_rot_max_deg, 4, "deg");
  row("camera_from_head translation, RMS", o.head_t_rms_mm, b.head_t_rms_mm, 3, "mm");
  row("camera_from_head translation, max", o.head_t_max_mm, b.head_t_max_mm, 3, "mm");
  s << "  points triangulated: " << o.points << ", frames compared: " << o.frames << " (ours), "
    << b.frames << " (baseline)\n";
  return s.str();
}

}  // namespace mother::calib
