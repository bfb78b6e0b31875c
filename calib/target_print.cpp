#include "calib/target_print.hpp"

#include <apriltag/apriltag.h>
#include <apriltag/tag36h11.h>

#include <Eigen/Dense>
#include <array>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <sstream>

namespace mother::calib {

using base::Status;

bool PrintOptions::check(std::string* why) const {
  auto bad = [&](const char* m) {
    if (why) *why = m;
    return false;
  };
  if (!(page_w_mm >= 50 && page_h_mm >= 50 && page_w_mm <= 2000 && page_h_mm <= 2000))
    return bad("page size must be 50..2000 mm");
  if (!(margin_mm >= 5 && margin_mm <= 50)) return bad("margin_mm must be in 5..50");
  if (!(dpi >= 72 && dpi <= 2400)) return bad("dpi must be in 72..2400");
  return true;
}

namespace {

// Page content in millimetres, origin top-left, y down.
struct PageTag {
  int id;
  cv::Point2d tl, tr, bl;  // black-square corners: top-left, top-right, bottom-left (page mm)
};
struct PageText {
  std::string s;
  cv::Point2d at;  // baseline start
  double size_mm;
};
struct Page {
  double w = 210, h = 297;
  std::vector<PageTag> tags;
  std::vector<std::array<cv::Point2d, 2>> lines;  // thin grey outlines
  std::vector<std::array<cv::Point2d, 4>> fills;  // black quads (scale bar)
  std::vector<PageText> texts;
};

// tag36h11 bits: 10×10 cells, true = black (the outer ring is white, the next ring black).
std::vector<std::vector<bool>> tag_cells(int id) {
  apriltag_family_t* fam = tag36h11_create();
  image_u8_t* im = apriltag_to_image(fam, id);
  std::vector<std::vector<bool>> cells(im->height, std::vector<bool>(im->width));
  for (int y = 0; y < im->height; ++y)
    for (int x = 0; x < im->width; ++x) cells[y][x] = im->buf[y * im->stride + x] < 128;
  free(im->buf);  // image_u8_destroy is not exported by libapriltag 3.3
  free(im);
  tag36h11_destroy(fam);
  return cells;
}

std::string num(double v, int p = 1) {
  std::ostringstream s;
  s.setf(std::ios::fixed);
  s.precision(p);
  s << v;
  return s.str();
}

bool layout_page(const TargetLayout& L, const PrintOptions& o, Page* page, std::string* why) {
  page->w = o.page_w_mm;
  page->h = o.page_h_mm;
  const double m = o.margin_mm;
  double x = m, y = m + 16, row_h = 0;
  page->texts.push_back(
      {o.title.empty() ? "mother target: " + L.source : o.title, {m, m + 5}, 4.5});
  page->texts.push_back({"tag36h11, tag size " + num(L.tag_size_mm) +
                             " mm (black square). Print at 100 % (actual size), not fit to page.",
                         {m, m + 11},
                         3.0});
  int k = 0;
  for (const TagPlane& pl : L.planes()) {
    const Eigen::Matrix4d plane_from_target = pl.target_from_plane.inverse();
    struct Q {
      int id;
      cv::Point2d c[4];
      double size;
    };
    std::vector<Q> qs;
    double u0 = 1e9, v0 = 1e9, u1 = -1e9, v1 = -1e9;
    for (int id : pl.ids) {
      const TagGeometry* g = L.find(id);
      Q q{id, {}, g->size_mm};
      for (int c = 0; c < 4; ++c) {
        Eigen::Vector4d p = plane_from_target * g->corners_in_target[c].homogeneous();
        q.c[c] = {p.x(), -p.y()};  // seen from the front: page u = plane x, v = −plane y
        const double pad = g->size_mm / 8 + 3;  // the white cell + a little
        u0 = std::min(u0, q.c[c].x - pad), u1 = std::max(u1, q.c[c].x + pad);
        v0 = std::min(v0, q.c[c].y - pad), v1 = std::max(v1, q.c[c].y + pad);
      }
      qs.push_back(q);
    }
    const double pw = u1 - u0, ph = v1 - v0 + 6;
    if (x + pw > page->w - m) x = m, y += row_h + 8, row_h = 0;
    if (pw > page->w - 2 * m) page->w = pw + 2 * m;
    const cv::Point2d off(x - u0, y + 6 - v0);
    std::string ids;
    for (int id : pl.ids) ids += (ids.empty() ? "" : ",") + std::to_string(id);
    page->texts.push_back({"panel " + std::to_string(++k) + ": ids " + ids + " (" + num(pw, 0) +
                               " x " + num(ph - 6, 0) + " mm)",
                           {x, y + 3.5},
                           2.6});
    const cv::Point2d a(x, y + 6), b(x + pw, y + 6 + ph - 6);
    page->lines.push_back({a, cv::Point2d(b.x, a.y)});
    page->lines.push_back({cv::Point2d(b.x, a.y), b});
    page->lines.push_back({b, cv::Point2d(a.x, b.y)});
    page->lines.push_back({cv::Point2d(a.x, b.y), a});
    for (const Q& q : qs)  // corners: 0 BL, 1 BR, 2 TR, 3 TL
      page->tags.push_back({q.id, q.c[3] + off, q.c[2] + off, q.c[0] + off});
    // No per-tag labels: text in a tag's white margin breaks its detection; ids are listed in
    // the panel label instead.
    x += pw + 8;
    row_h = std::max(row_h, ph);
  }
  // Scale bar: 50 mm, 10 mm ticks, alternating black and white.
  double sy = y + row_h + 14;
  if (sy + 12 > page->h - m) page->h = sy + 12 + m;
  for (int i = 0; i < 5; ++i) {
    const double x0 = m + 10 * i;
    const std::array<cv::Point2d, 4> box{
        cv::Point2d(x0, sy), {x0 + 10, sy}, {x0 + 10, sy + 3}, {x0, sy + 3}};
    if (i % 2 == 0) page->fills.push_back(box);
    page->lines.push_back({box[0], box[1]});
    page->lines.push_back({box[3], box[2]});
  }
  page->lines.push_back({cv::Point2d(m, sy), cv::Point2d(m, sy + 3)});
  page->lines.push_back({cv::Point2d(m + 50, sy), cv::Point2d(m + 50, sy + 3)});
  page->texts.push_back({"50 mm: measure this bar after printing", {m + 55, sy + 3}, 3.0});
  if (page->tags.empty()) return (*why = "the layout has no tags"), false;
  return true;
}

// PNG with a pHYs chunk (pixels per metre), which OpenCV's writer does not emit.
uint32_t crc32(const uint8_t* p, size_t n, uint32_t c = 0xffffffffu) {
  for (size_t i = 0; i < n; ++i) {
    c ^= p[i];
    for (int k = 0; k < 8; ++k) c = (c >> 1) ^ (0xedb88320u & (0u - (c & 1u)));
  }
  return c;
}

Status write_png(const std::string& path, const cv::Mat& img, double dpi) {
  std::vector<uint8_t> png;
  if (!cv::imencode(".png", img, png)) return Status::Error(EIO, path + ": PNG encoding failed");
  const uint32_t ppm = uint32_t(std::lround(dpi / 0.0254));
  uint8_t chunk[21] = {0, 0, 0, 9, 'p', 'H', 'Y', 's'};
  for (int i = 0; i < 4; ++i) chunk[8 + i] = chunk[12 + i] = uint8_t(ppm >> (24 - 8 * i));
  chunk[16] = 1;  // unit: metre
  const uint32_t c = crc32(chunk + 4, 13) ^ 0xffffffffu;
  for (int i = 0; i < 4; ++i) chunk[17 + i] = uint8_t(c >> (24 - 8 * i));
  png.insert(png.begin() + 33, chunk, chunk + 21);  // after the 8-byte signature + IHDR (25)
  std::ofstream f(path, std::ios::binary);
  if (!f) return Status::Errno(EACCES, path + ": cannot write");
  f.write(reinterpret_cast<const char*>(png.data()), std::streamsize(png.size()));
  return f ? Status::Ok() : Status::Errno(EIO, path + ": write failed");
}

Status render_png(const Page& page, const std::string& path, double dpi) {
  const double s = dpi / 25.4;  // px per mm
  const auto px = [&](cv::Point2d p) { return cv::Point2d(p.x * s - 0.5, p.y * s - 0.5); };
  cv::Mat img(int(std::ceil(page.h * s)), int(std::ceil(page.w * s)), CV_8U, cv::Scalar(255));
  for (const PageTag& t : page.tags) {
    const auto cells = tag_cells(t.id);
    cv::Mat tag(10, 10, CV_8U);
    for (int y = 0; y < 10; ++y)
      for (int x = 0; x < 10; ++x) tag.at<uint8_t>(y, x) = cells[y][x] ? 0 : 255;
    // Tag pixel centres: black square corners at edge coords 1 and 9 → centre coords 0.5, 8.5.
    const cv::Point2f src[3] = {{0.5f, 0.5f}, {8.5f, 0.5f}, {0.5f, 8.5f}};
    const cv::Point2f dst[3] = {cv::Point2f(px(t.tl)), cv::Point2f(px(t.tr)),
                                cv::Point2f(px(t.bl))};
    cv::warpAffine(tag, img, cv::getAffineTransform(src, dst), img.size(), cv::INTER_NEAREST,
                   cv::BORDER_TRANSPARENT);
  }
  const int lw = std::max(1, int(std::lround(0.15 * s)));
  for (const auto& l : page.lines)
    cv::line(img, px(l[0]), px(l[1]), cv::Scalar(150), lw, cv::LINE_AA);
  for (const auto& q : page.fills) {
    std::vector<cv::Point> pts;
    for (const auto& p : q) pts.push_back(px(p));
    cv::fillConvexPoly(img, pts, cv::Scalar(0));
  }
  for (const PageText& t : page.texts) {
    const double scale = t.size_mm * s / 22.0;  // Hershey simplex: cap height ≈ 22 px at scale 1
    cv::putText(img, t.s, px(t.at), cv::FONT_HERSHEY_SIMPLEX, scale, cv::Scalar(0),
                std::max(1, int(scale * 1.5)), cv::LINE_AA);
  }
  return write_png(path, img, dpi);
}

std::string pdf_escape(const std::string& s) {
  std::string o;
  for (char c : s) {
    if (c == '(' || c == ')' || c == '\\') o += '\\';
    o += (static_cast<unsigned char>(c) < 128) ? c : '?';
  }
  return o;
}

Status render_pdf(const Page& page, const std::string& path) {
  const double k = 72 / 25.4;  // pt per mm
  const double H = page.h * k;
  std::ostringstream c;
  c.setf(std::ios::fixed);
  c.precision(4);
  auto P = [&](cv::Point2d p) {
    std::ostringstream s;
    s.setf(std::ios::fixed);
    s.precision(4);
    s << p.x * k << " " << H - p.y * k;
    return s.str();
  };
  c << "0 g\n";
  for (const PageTag& t : page.tags) {
    const auto cells = tag_cells(t.id);
    // Cell (x, y) → page: tl + (x−1)/8·(tr−tl) + (y−1)/8·(bl−tl) (black square = cells 1..8).
    const cv::Point2d ex = (t.tr - t.tl) / 8, ey = (t.bl - t.tl) / 8;
    for (int y = 0; y < 10; ++y)
      for (int x = 0; x < 10; ++x) {
        if (!cells[y][x]) continue;
        const cv::Point2d o = t.tl + (x - 1) * ex + (y - 1) * ey;
        c << P(o) << " m " << P(o + ex) << " l " << P(o + ex + ey) << " l " << P(o + ey)
          << " l h f\n";
      }
  }
  for (const auto& q : page.fills)
    c << P(q[0]) << " m " << P(q[1]) << " l " << P(q[2]) << " l " << P(q[3]) << " l h f\n";
  c << "0.6 G 0.4 w\n";
  for (const auto& l : page.lines) c << P(l[0]) << " m " << P(l[1]) << " l S\n";
  for (const PageText& t : page.texts)
    c << "BT /F1 " << t.size_mm * k * 1.4 << " Tf " << P(t.at) << " Td (" << pdf_escape(t.s)
      << ") Tj ET\n";
  const std::string content = c.str();
  std::vector<std::string> objs = {
      "<< /Type /Catalog /Pages 2 0 R >>", "<< /Type /Pages /Kids [3 0 R] /Count 1 >>",
      "<< /Type /Page /Parent 2 0 R /MediaBox [0 0 " + num(page.w * k, 3) + " " + num(H, 3) +
          "] /Resources << /Font << /F1 5 0 R >> >> /Contents 4 0 R >>",
      "<< /Length " + std::to_string(content.size()) + " >>\nstream\n" + content + "endstream",
      "<< /Type /Font /Subtype /Type1 /BaseFont /Helvetica >>"};
  std::string out = "%PDF-1.4\n%\xe2\xe3\xcf\xd3\n";
  std::vector<size_t> offsets;
  for (size_t i = 0; i < objs.size(); ++i) {
    offsets.push_back(out.size());
    out += std::to_string(i + 1) + " 0 obj\n" + objs[i] + "\nendobj\n";
  }
  const size_t xref = out.size();
  out += "xref\n0 " + std::to_string(objs.size() + 1) + "\n0000000000 65535 f \n";
  for (size_t off : offsets) {
    char line[32];
    std::snprintf(line, sizeof line, "%010zu 00000 n \n", off);
    out += line;
  }
  out += "trailer\n<< /Size " + std::to_string(objs.size() + 1) + " /Root 1 0 R >>\nstartxref\n" +
         std::to_string(xref) + "\n%%EOF\n";
  std::ofstream f(path, std::ios::binary);
  if (!f) return Status::Errno(EACCES, path + ": cannot write");
  f << out;
  return f ? Status::Ok() : Status::Errno(EIO, path + ": write failed");
}

}  // namespace

Status print_target(const TargetLayout& layout, const std::string& path, const PrintOptions& o) {
  std::string why;
  if (!o.check(&why)) return Status::Error(EINVAL, "print options: " + why);
  Page page;
  if (!layout_page(layout, o, &page, &why)) return Status::Error(Status::kBadInput, why);
  const auto dot = path.rfind('.');
  std::string ext = dot == std::string::npos ? "" : path.substr(dot);
  for (char& ch : ext) ch = char(std::tolower(ch));
  if (ext == ".pdf") return render_pdf(page, path);
  if (ext == ".png") return render_png(page, path, o.dpi);
  return Status::Error(EINVAL, path + ": the output must end in .pdf or .png");
}

}  // namespace mother::calib
