#include "sim/target.hpp"

#include <yaml-cpp/yaml.h>

#include <Eigen/Geometry>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <iomanip>
#include <opencv2/imgproc.hpp>
#include <set>
#include <sstream>

#include "base/files.hpp"
#include "sim/rig.hpp"

extern "C" {
#include <apriltag/apriltag.h>
#include <apriltag/tag36h11.h>
}

namespace mother::sim {
namespace {

// Head-frame x of the target-frame origin (front end of the bite plate).
constexpr double kPlateFrontX = 45;

void add_tag(TargetLayout* L, int id, const std::string& panel, const Eigen::Vector3d& center,
             const Eigen::Vector3d& right, const Eigen::Vector3d& down) {
  TargetTag t;
  t.id = id;
  t.panel = panel;
  const double h = L->tag_size_mm / 2;
  const double a[4] = {-1, 1, 1, -1}, b[4] = {1, 1, -1, -1};  // BL, BR, TR, TL (image y down)
  for (int k = 0; k < 4; ++k) t.corners[k] = center + h * (a[k] * right + b[k] * down);
  L->tags.push_back(t);
}

std::string fmt(double v) {
  std::ostringstream o;
  o << std::setprecision(10) << (std::abs(v) < 1e-12 ? 0.0 : v);
  return o.str();
}

std::string vec(const Eigen::Vector3d& v) {
  return "[" + fmt(v.x()) + ", " + fmt(v.y()) + ", " + fmt(v.z()) + "]";
}

void add_quad(Mesh* m, const std::array<Eigen::Vector3f, 4>& q, const Eigen::Vector3f& color,
              int16_t tex, float spec) {
  // q in order TL, TR, BR, BL as seen from outside; uv follows.
  const int base = int(m->positions.size());
  const Eigen::Vector3f n = (q[2] - q[0]).cross(q[1] - q[0]).normalized();
  const Eigen::Vector2f uv[4] = {{0, 0}, {1, 0}, {1, 1}, {0, 1}};
  for (int k = 0; k < 4; ++k) {
    m->positions.push_back(q[k]);
    m->normals.push_back(n);
    m->colors.push_back(color);
    m->uv.push_back(uv[k]);
  }
  m->triangles.push_back({base, base + 2, base + 1});
  m->triangles.push_back({base, base + 3, base + 2});
  for (int k = 0; k < 2; ++k) {
    m->texture.push_back(tex);
    m->specular.push_back(spec);
  }
}

// Quad centred at c with image axes r (right) and d (down), half sizes hr, hd; outward d × r.
std::array<Eigen::Vector3f, 4> quad(const Eigen::Vector3d& c, const Eigen::Vector3d& r,
                                    const Eigen::Vector3d& d, double hr, double hd) {
  auto p = [&](double a, double b) {
    return Eigen::Vector3f((c + a * hr * r + b * hd * d).cast<float>());
  };
  return {p(-1, -1), p(1, -1), p(1, 1), p(-1, 1)};
}

}  // namespace

// Printed labels stand this far proud of their panel (paper + glue), so the tags' corners — what
// a calibration measures — lie off the panel's face; the layout says where they really are.
constexpr double kTagProudMm = 0.15;

TargetLayout TargetLayout::standard() {
  TargetLayout L;
  L.target_from_head = Eigen::Matrix4d::Identity();
  L.target_from_head(0, 3) = -kPlateFrontX;
  // Body (target frame): the plate in the mouth, a stem down in front of the chin, a front
  // panel below the mouth facing the camera and a wing on the speaker's left facing the mirror.
  // The front panel carries 3 rows of 4 tags (142 × 109 mm): the principal point is observed
  // only through how the lens maps a target spread over the view (it otherwise trades against
  // a rotation of the whole rig), so the panel is as wide and tall as fits below the chin and
  // beside the wing (+y stops at the wing). Measured on the calibration fixture's session: 1σ
  // principal point 0.26 px with 2 rows of 3 tags, 0.17 px with these 12; on its 7 rendered
  // variants, triangulated points 0.05–0.36 → 0.06–0.22 mm RMS (scripts/calib-figures.sh).
  L.plate = {{"bite_plate", {-33.5, 0, -1.5}, {67, 44, 3}},
             {"stem", {4, 0, -25}, {8, 16, 50}},
             {"front_panel", {10, -17, -102.5}, {4, 142, 109}},
             {"wing", {45.5, 56, -85.5}, {75, 4, 75}}};
  const Eigen::Vector3d X(1, 0, 0), Y(0, 1, 0), Z(0, 0, 1);
  int id = 0;
  for (double z : {-68.5, -102.5, -136.5})
    for (double y : {-68.0, -34.0, 0.0, 34.0})
      add_tag(&L, id++, "front", {12 + kTagProudMm, y, z}, Y, -Z);
  for (double z : {-68.5, -102.5})
    for (double x : {62.5, 28.5}) add_tag(&L, id++, "wing", {x, 58 + kTagProudMm, z}, -X, -Z);
  return L;
}

bool TargetLayout::check(std::string* why) const {
  std::ostringstream e;
  if (family != "tag36h11") e << "family '" << family << "' (only tag36h11 is supported); ";
  if (!(tag_size_mm >= 5 && tag_size_mm <= 200))
    e << "tag_size_mm " << tag_size_mm << " not in 5..200; ";
  // Written so that NaN fails as well.
  const Eigen::Matrix3d R = target_from_head.topLeftCorner<3, 3>();
  if (!target_from_head.allFinite() ||
      !((R * R.transpose() - Eigen::Matrix3d::Identity()).norm() <= 1e-6) ||
      !(R.determinant() > 0) ||
      !((target_from_head.row(3) - Eigen::RowVector4d(0, 0, 0, 1)).norm() <= 1e-12))
    e << "target_from_head is not a finite rigid transform; ";
  std::set<int> ids;
  for (const TargetTag& t : tags) {
    if (t.id < 0 || t.id >= 587) e << "tag id " << t.id << " outside tag36h11 (0..586); ";
    if (!ids.insert(t.id).second) e << "tag id " << t.id << " repeated; ";
    for (int k = 0; k < 4; ++k) {
      const double side = (t.corners[(k + 1) % 4] - t.corners[k]).norm();
      if (!(std::abs(side - tag_size_mm) <= 1e-3 * tag_size_mm))
        e << "tag " << t.id << ": corner spacing " << side << " != tag_size_mm; ";
    }
  }
  if (tags.empty()) e << "no tags; ";
  for (const TargetBox& b : plate)
    if (!b.center.allFinite() || !(b.size.minCoeff() > 0 && b.size.maxCoeff() < 1e4))
      e << "plate '" << b.name << "': center must be finite and size in (0, 10000) mm; ";
  if (e.tellp() == 0) return true;
  if (why) *why = e.str().substr(0, e.str().size() - 2);
  return false;
}

std::string layout_to_yaml(const TargetLayout& L) {
  std::ostringstream o;
  o << "# Bite-plane calibration target layout (mother sim; read by calib/).\n"
       "#\n"
       "# Units: mm. Target frame: origin at the front end of the bite plate, on the speaker's\n"
       "# mid-sagittal plane and on the occlusal plane (the plate's upper surface, where the "
       "upper\n"
       "# incisors rest); axes parallel to the head frame: +x forward (out of the mouth), +y to "
       "the\n"
       "# speaker's left, +z up.\n"
       "# target_from_head: 4x4 row-major, maps head-frame points to target-frame points. The "
       "head\n"
       "# frame (see sim/speaker.hpp) has its origin at the midpoint of the upper incisors' "
       "cutting\n"
       "# edge, +x forward, +y left, +z up, occlusal plane z = 0.\n"
       "# tag_size_mm: side of each tag's black border square (8 of the 10 cells of tag36h11; the\n"
       "# outer white ring is one more cell on each side, and the panels are white around it).\n"
       "# corners: the 4 outer corners of the black border in the AprilTag library's detection\n"
       "# order, p[0..3] = bottom-left, bottom-right, top-right, top-left of the tag's own "
       "upright\n"
       "# image (counter-clockwise as seen in that image, y down). 'front' tags face the camera "
       "and\n"
       "# are upright in the direct view; 'wing' tags face the mirror and are upright in the\n"
       "# horizontally flipped mirror view (flip it, detect, then map corners back).\n"
       "# Pixel convention: AprilTag 3.3 reports corners with pixel centres at +0.5 (origin at "
       "the\n"
       "# top-left pixel's outer corner); OpenCV and the truth files put centres at integers. So\n"
       "# u = p.x - 0.5 (direct view), and in the flipped mirror view u = x0 + w - 0.5 - p.x, "
       "with\n"
       "# (x0, w) the mirror split's column range.\n"
       "# plate: the plastic body as boxes (center, size along x/y/z), for rendering only.\n";
  o << "family: " << L.family << "\n";
  o << "tag_size_mm: " << fmt(L.tag_size_mm) << "\n";
  o << "target_from_head:\n";
  for (int r = 0; r < 4; ++r) {
    o << "  - [";
    for (int c = 0; c < 4; ++c) o << (c ? ", " : "") << fmt(L.target_from_head(r, c));
    o << "]\n";
  }
  o << "plate:\n";
  for (const TargetBox& b : L.plate)
    o << "  - {name: " << b.name << ", center: " << vec(b.center) << ", size: " << vec(b.size)
      << "}\n";
  o << "tags:\n";
  for (const TargetTag& t : L.tags) {
    o << "  - id: " << t.id << "\n    panel: " << t.panel << "\n    corners:\n";
    for (int k = 0; k < 4; ++k) o << "      - " << vec(t.corners[k]) << "\n";
  }
  return o.str();
}

bool save_layout(const std::string& path, const TargetLayout& L, std::string* why) {
  std::ofstream f(path);
  f << layout_to_yaml(L);
  f.close();
  if (!f) {
    if (why) *why = path + ": cannot write";
    return false;
  }
  return true;
}

bool load_layout(const std::string& path, TargetLayout* out, std::string* why) {
  std::string key = "(file)";
  try {
    YAML::Node n;
    const base::Status st = base::read_yaml_file(path, &n);  // a directory is refused here
    if (!st.ok()) {
      if (why) *why = st.message;
      return false;
    }
    TargetLayout L;
    L.plate.clear();
    L.tags.clear();
    auto v3 = [&](const YAML::Node& a, const std::string& k) {
      key = k;
      if (!a.IsSequence() || a.size() != 3) throw YAML::Exception(a.Mark(), "expected [x, y, z]");
      return Eigen::Vector3d(a[0].as<double>(), a[1].as<double>(), a[2].as<double>());
    };
    key = "family";
    L.family = n["family"].as<std::string>();
    key = "tag_size_mm";
    L.tag_size_mm = n["tag_size_mm"].as<double>();
    key = "target_from_head";
    const YAML::Node m = n["target_from_head"];
    if (!m.IsSequence() || m.size() != 4) throw YAML::Exception(m.Mark(), "expected 4 rows");
    for (int r = 0; r < 4; ++r) {
      if (!m[r].IsSequence() || m[r].size() != 4)
        throw YAML::Exception(m.Mark(), "expected 4 columns");
      for (int c = 0; c < 4; ++c) L.target_from_head(r, c) = m[r][c].as<double>();
    }
    if (n["plate"]) {
      for (size_t i = 0; i < n["plate"].size(); ++i) {
        const YAML::Node b = n["plate"][i];
        key = "plate[" + std::to_string(i) + "]";
        L.plate.push_back({b["name"].as<std::string>(), v3(b["center"], key + ".center"),
                           v3(b["size"], key + ".size")});
      }
    }
    key = "tags";
    const YAML::Node tags = n["tags"];
    if (!tags.IsSequence()) throw YAML::Exception(tags.Mark(), "expected a list");
    for (size_t i = 0; i < tags.size(); ++i) {
      const std::string k = "tags[" + std::to_string(i) + "]";
      TargetTag t;
      key = k + ".id";
      t.id = tags[i]["id"].as<int>();
      key = k + ".panel";
      t.panel = tags[i]["panel"] ? tags[i]["panel"].as<std::string>() : "";
      key = k + ".corners";
      const YAML::Node c = tags[i]["corners"];
      if (!c.IsSequence() || c.size() != 4) throw YAML::Exception(c.Mark(), "expected 4 corners");
      for (int j = 0; j < 4; ++j)
        t.corners[j] = v3(c[j], k + ".corners[" + std::to_string(j) + "]");
      L.tags.push_back(t);
    }
    std::string sub;
    if (!L.check(&sub)) {
      if (why) *why = path + ": " + sub;
      return false;
    }
    *out = L;
    return true;
  } catch (const YAML::Exception& e) {
    if (why) *why = path + ": key '" + key + "': " + e.what();
    return false;
  } catch (const std::exception& e) {  // a directory given for the file: ios_failure
    if (why) *why = path + ": cannot read (" + e.what() + ")";
    return false;
  }
}

namespace {

// A printed label: the quad as an n × n grid bowed along its right axis by `sag` (mm, along
// `out` at the centre, 0 at the left and right edges).
void add_bowed_quad(Mesh* m, const Eigen::Vector3d& c, const Eigen::Vector3d& r,
                    const Eigen::Vector3d& d, double half, double sag, int16_t tex, float spec) {
  constexpr int n = 8;
  const Eigen::Vector3d out = d.cross(r);
  const int base = int(m->positions.size());
  for (int j = 0; j <= n; ++j)
    for (int i = 0; i <= n; ++i) {
      const double a = 2.0 * i / n - 1, b = 2.0 * j / n - 1;
      const Eigen::Vector3d p = c + half * (a * r + b * d) + sag * (1 - a * a) * out;
      // Normal of the bow: tilted toward ±r away from the centre.
      const Eigen::Vector3d nrm = (out + (2 * sag * a / half) * r).normalized();
      m->positions.push_back(p.cast<float>());
      m->normals.push_back(nrm.cast<float>());
      m->colors.push_back(Eigen::Vector3f::Ones());
      m->uv.emplace_back(float(i) / n, float(j) / n);
    }
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) {
      const int a = base + j * (n + 1) + i, b = a + 1, cc = a + n + 1, dd = cc + 1;
      // Same winding as add_quad: (TL, BR, TR) and (TL, BL, BR) seen from outside.
      m->triangles.push_back({a, dd, b});
      m->triangles.push_back({a, cc, dd});
      for (int k = 0; k < 2; ++k) {
        m->texture.push_back(tex);
        m->specular.push_back(spec);
      }
    }
}

// Paper fibres (small-scale albedo noise on the white) and the toner's spread.
void print_on_paper(cv::Mat* tex, const PaperOptions& p, double texels_per_mm, int id) {
  if (p.printer_blur_mm > 0)
    cv::GaussianBlur(*tex, *tex, cv::Size(), p.printer_blur_mm * texels_per_mm, 0,
                     cv::BORDER_REPLICATE);
  uint64_t st = 0x51ED270B27ull + uint64_t(id) * 0x9E3779B97F4A7C15ull;
  for (int y = 0; y < tex->rows; ++y)
    for (int x = 0; x < tex->cols; ++x) {
      st += 0x9E3779B97F4A7C15ull;
      uint64_t z = st;
      z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
      z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
      z ^= z >> 31;
      const float u = float(z >> 40) / float(1 << 24) * 2 - 1;
      cv::Vec3f& v = tex->at<cv::Vec3f>(y, x);
      v *= 1 + p.texture * u * std::min(1.f, v[0] / 0.5f);  // fibres show on paper, not toner
    }
}

}  // namespace

Mesh build_target_mesh(const TargetLayout& L, int tpc, const PaperOptions* paper) {
  if (paper && !paper->enabled) paper = nullptr;
  Mesh m;
  const Eigen::Vector3f plastic(0.80f, 0.80f, 0.78f);
  for (const TargetBox& b : L.plate) {
    const Eigen::Vector3d h = b.size / 2;
    const Eigen::Vector3d X(1, 0, 0), Y(0, 1, 0), Z(0, 0, 1);
    // Six faces, each as seen from outside: (centre, right, down, half right, half down).
    add_quad(&m, quad(b.center + h.x() * X, Y, -Z, h.y(), h.z()), plastic, -1, 0.25f);
    add_quad(&m, quad(b.center - h.x() * X, -Y, -Z, h.y(), h.z()), plastic, -1, 0.25f);
    add_quad(&m, quad(b.center + h.y() * Y, -X, -Z, h.x(), h.z()), plastic, -1, 0.25f);
    add_quad(&m, quad(b.center - h.y() * Y, X, -Z, h.x(), h.z()), plastic, -1, 0.25f);
    add_quad(&m, quad(b.center + h.z() * Z, Y, X, h.y(), h.x()), plastic, -1, 0.25f);
    add_quad(&m, quad(b.center - h.z() * Z, Y, -X, h.y(), h.x()), plastic, -1, 0.25f);
  }
  apriltag_family_t* fam = tag36h11_create();
  for (const TargetTag& t : L.tags) {
    image_u8_t* im = apriltag_to_image(fam, uint32_t(t.id));
    const int cells = im->width;  // 10 for tag36h11: 1 white + 8 black-bordered + 1 white
    cv::Mat tex(cells * tpc, cells * tpc, CV_32FC3);
    for (int y = 0; y < tex.rows; ++y)
      for (int x = 0; x < tex.cols; ++x) {
        const bool white = im->buf[(y / tpc) * im->stride + x / tpc] > 127;
        const float a = white ? 0.82f : 0.035f;  // printed paper / toner, linear albedo
        tex.at<cv::Vec3f>(y, x) = cv::Vec3f(a, a, a);
      }
    // image_u8_destroy lives in libapriltag-utils, which we do not link: free by hand (the
    // library allocates both with calloc).
    free(im->buf);
    free(im);
    // Corners BL, BR, TR, TL → image axes; quad grows by one white cell on each side. The
    // layout's corners are already on the printed label's surface (kTagProudMm above the panel).
    const Eigen::Vector3d c = (t.corners[0] + t.corners[2]) / 2;
    const Eigen::Vector3d r = (t.corners[1] - t.corners[0]).normalized();
    const Eigen::Vector3d d = (t.corners[0] - t.corners[3]).normalized();
    const Eigen::Vector3d out = d.cross(r);
    const double half = L.tag_size_mm / 2 * double(cells) / (cells - 2);
    if (paper) {
      print_on_paper(&tex, *paper, tex.cols / (2 * half), t.id);
      m.textures.push_back(tex);
      add_bowed_quad(&m, c, r, d, half, paper->bend_mm, int16_t(m.textures.size() - 1),
                     paper->gloss);
      continue;
    }
    m.textures.push_back(tex);
    add_quad(&m, quad(c, r, d, half, half), Eigen::Vector3f::Ones(), int16_t(m.textures.size() - 1),
             0.05f);
  }
  tag36h11_destroy(fam);
  return m;
}

}  // namespace mother::sim
