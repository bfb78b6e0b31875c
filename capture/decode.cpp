// Decoder: camera payloads to BGR / gray cv::Mat (see decode.hpp).
#include "capture/decode.hpp"

#include <array>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

namespace mother::capture {

namespace {

std::string frame_name(const Frame& f) {
  return "frame " + std::to_string(f.sequence) + " (" + fourcc_to_string(f.fourcc) + " " +
         std::to_string(f.width) + "x" + std::to_string(f.height) + ")";
}

Status bad(const Frame& f, const std::string& why) {
  return Status::Error(Status::kBadInput, frame_name(f) + ": " + why);
}

// A complete JPEG starts with SOI (FF D8) and ends with EOI (FF D9); cameras may pad after the
// EOI with zeros. libjpeg decodes a truncated stream into a grey-bottomed image with a mere
// warning, so truncation must be caught here.
Status check_jpeg(const Frame& f) {
  const std::vector<uint8_t>& p = f.payload;
  if (p.size() < 4 || p[0] != 0xFF || p[1] != 0xD8) return bad(f, "not a JPEG (no SOI marker)");
  size_t end = p.size();
  while (end > 2 && p[end - 1] == 0x00) --end;
  if (end < 4 || p[end - 2] != 0xFF || p[end - 1] != 0xD9)
    return bad(f, "truncated JPEG (no EOI marker)");
  return Status::Ok();
}

// Common checks; for raw formats also that the payload holds height rows of `stride` bytes.
Status check_frame(const Frame& f, int* stride) {
  if (f.corrupt) return bad(f, "flagged corrupt by the source");
  if (f.width <= 0 || f.height <= 0) return bad(f, "no frame size");
  if (f.fourcc == kFourccMJPG) return check_jpeg(f);
  int min_stride = default_stride(f.fourcc, f.width);
  if (min_stride == 0) return Status::Error(Status::kUnsupported, frame_name(f) + ": format");
  *stride = f.stride > 0 ? f.stride : min_stride;
  if (*stride < min_stride) return bad(f, "stride " + std::to_string(*stride) + " too small");
  size_t need = image_bytes(f.fourcc, f.width, f.height, *stride);
  if (f.fourcc == kFourccNV12 && (f.width % 2 || f.height % 2)) return bad(f, "odd NV12 size");
  if (f.payload.size() < need)
    return bad(f, "payload of " + std::to_string(f.payload.size()) + " bytes, need " +
                      std::to_string(need));
  return Status::Ok();
}

cv::Mat plane(const Frame& f, int rows, int cols, int type, size_t offset, int stride) {
  return cv::Mat(rows, cols, type, const_cast<uint8_t*>(f.payload.data()) + offset, size_t(stride));
}

Status decode_jpeg(const Frame& f, int flags, cv::Mat* out) {
  cv::Mat buf(1, int(f.payload.size()), CV_8UC1, const_cast<uint8_t*>(f.payload.data()));
  cv::imdecode(buf, flags, out);  // decodes into *out, reusing its buffer when the size fits
  if (out->empty()) return bad(f, "JPEG decoding failed");
  if (out->cols != f.width || out->rows != f.height)
    return bad(f, "JPEG is " + std::to_string(out->cols) + "x" + std::to_string(out->rows));
  return Status::Ok();
}

}  // namespace

Status Decoder::to_bgr(const Frame& f, cv::Mat* bgr) {
  int stride = 0;
  Status s = check_frame(f, &stride);
  if (!s.ok()) return s;
  const int w = f.width, h = f.height;
  if (f.fourcc == kFourccMJPG) return decode_jpeg(f, cv::IMREAD_COLOR, bgr);
  if (f.fourcc == kFourccYUYV) {
    cv::cvtColor(plane(f, h, w, CV_8UC2, 0, stride), *bgr, cv::COLOR_YUV2BGR_YUYV);
  } else if (f.fourcc == kFourccNV12) {
    cv::cvtColorTwoPlane(plane(f, h, w, CV_8UC1, 0, stride),
                         plane(f, h / 2, w / 2, CV_8UC2, size_t(stride) * h, stride), *bgr,
                         cv::COLOR_YUV2BGR_NV12);
  } else if (f.fourcc == kFourccBGR3) {
    plane(f, h, w, CV_8UC3, 0, stride).copyTo(*bgr);
  } else if (f.fourcc == kFourccGREY) {
    cv::cvtColor(plane(f, h, w, CV_8UC1, 0, stride), *bgr, cv::COLOR_GRAY2BGR);
  }
  return Status::Ok();
}

namespace {

// BT.601 limited-range luma (16..235, what YUYV and NV12 carry) → full-range grey (0..255), as
// to_bgr's conversions and JPEG's luma are: the same scene must give the same grey levels
// whatever the pixel format (calib/ undoes the sRGB curve on them). `bytes_per_pixel`: 2 for
// YUYV (Y every other byte, read in one pass, no intermediate image), 1 for NV12's Y plane.
void expand_luma(const cv::Mat& y_rows, int bytes_per_pixel, cv::Mat* gray) {
  static const std::array<uint8_t, 256> lut = [] {
    std::array<uint8_t, 256> t{};
    for (int v = 0; v < 256; ++v) t[v] = cv::saturate_cast<uint8_t>((v - 16) * 255.0 / 219.0);
    return t;
  }();
  if (bytes_per_pixel == 1) {  // contiguous luma: OpenCV's vectorised table lookup
    cv::LUT(y_rows, cv::Mat(1, 256, CV_8U, const_cast<uint8_t*>(lut.data())), *gray);
    return;
  }
  gray->create(y_rows.rows, y_rows.cols, CV_8UC1);
  for (int r = 0; r < y_rows.rows; ++r) {
    const uint8_t* src = y_rows.ptr<uint8_t>(r);
    uint8_t* dst = gray->ptr<uint8_t>(r);
    for (int c = 0; c < y_rows.cols; ++c) dst[c] = lut[src[bytes_per_pixel * c]];
  }
}

}  // namespace

Status Decoder::to_gray(const Frame& f, cv::Mat* gray) {
  int stride = 0;
  Status s = check_frame(f, &stride);
  if (!s.ok()) return s;
  const int w = f.width, h = f.height;
  if (f.fourcc == kFourccMJPG) return decode_jpeg(f, cv::IMREAD_GRAYSCALE, gray);
  if (f.fourcc == kFourccYUYV) {
    expand_luma(plane(f, h, w, CV_8UC2, 0, stride), 2, gray);
  } else if (f.fourcc == kFourccNV12) {
    expand_luma(plane(f, h, w, CV_8UC1, 0, stride), 1, gray);  // the Y plane
  } else if (f.fourcc == kFourccGREY) {
    plane(f, h, w, CV_8UC1, 0, stride).copyTo(*gray);
  } else if (f.fourcc == kFourccBGR3) {
    cv::cvtColor(plane(f, h, w, CV_8UC3, 0, stride), *gray, cv::COLOR_BGR2GRAY);
  }
  return Status::Ok();
}

}  // namespace mother::capture
