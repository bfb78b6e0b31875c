// capture/jpeg_coefficients.cpp — see capture/jpeg_coefficients.hpp.
#include "capture/jpeg_coefficients.hpp"

#include <jpeglib.h>

#include <cmath>
#include <csetjmp>
#include <cstdio>
#include <string>

namespace mother::capture {
namespace {

// libjpeg reports fatal errors through error_exit, which must not return: it jumps back here.
struct ErrorJump {
  jpeg_error_mgr mgr;
  jmp_buf back;
  char message[JMSG_LENGTH_MAX] = {};
};

void error_exit(j_common_ptr ci) {
  ErrorJump* e = reinterpret_cast<ErrorJump*>(ci->err);
  ci->err->format_message(ci, e->message);
  longjmp(e->back, 1);
}

void no_output(j_common_ptr) {}  // warnings (e.g. extraneous bytes) are not errors here

// Owns a jpeg_decompress_struct: destroyed on every path out, including the longjmp one.
struct Decompress {
  jpeg_decompress_struct ci{};
  ErrorJump err;
  Decompress() {
    ci.err = jpeg_std_error(&err.mgr);
    err.mgr.error_exit = error_exit;
    err.mgr.output_message = no_output;
    jpeg_create_decompress(&ci);
  }
  ~Decompress() { jpeg_destroy_decompress(&ci); }
  Decompress(const Decompress&) = delete;
  Decompress& operator=(const Decompress&) = delete;
};

// c[u][x] = α(u) cos((2x + 1) u π / 16): the orthonormal DCT-II basis.
struct DctBasis {
  float c[8][8];
  DctBasis() {
    for (int u = 0; u < 8; ++u)
      for (int x = 0; x < 8; ++x)
        c[u][x] = float((u ? std::sqrt(2.0 / 8) : std::sqrt(1.0 / 8)) *
                        std::cos((2 * x + 1) * u * M_PI / 16));
  }
};
const DctBasis kDct;

}  // namespace

void dct8x8(const float* in, int in_stride, float* out) {
  float t[8][8];  // t = X·Cᵀ (rows transformed), out = C·t
  for (int y = 0; y < 8; ++y)
    for (int u = 0; u < 8; ++u) {
      float a = 0;
      for (int x = 0; x < 8; ++x) a += in[y * in_stride + x] * kDct.c[u][x];
      t[y][u] = a;
    }
  for (int v = 0; v < 8; ++v)
    for (int u = 0; u < 8; ++u) {
      float a = 0;
      for (int y = 0; y < 8; ++y) a += kDct.c[v][y] * t[y][u];
      out[v * 8 + u] = a;
    }
}

void idct8x8(const float* in, float* out, int out_stride) {
  float t[8][8];  // t = Cᵀ·F (columns), out = t·C
  for (int y = 0; y < 8; ++y)
    for (int u = 0; u < 8; ++u) {
      float a = 0;
      for (int v = 0; v < 8; ++v) a += kDct.c[v][y] * in[v * 8 + u];
      t[y][u] = a;
    }
  for (int y = 0; y < 8; ++y)
    for (int x = 0; x < 8; ++x) {
      float a = 0;
      for (int u = 0; u < 8; ++u) a += t[y][u] * kDct.c[u][x];
      out[y * out_stride + x] = a;
    }
}

cv::Mat JpegCoefficients::Component::samples() const {
  cv::Mat out(k.size(), CV_32F);
  float F[64];
  for (int by = 0; by < blocks_h; ++by)
    for (int bx = 0; bx < blocks_w; ++bx) {
      for (int i = 0; i < 64; ++i) F[i] = k.at<float>(by * 8 + i / 8, bx * 8 + i % 8) * q[i];
      F[0] += 128.0f * 8;  // the level shift, in the DC term (orthonormal: DC = 8 × mean)
      idct8x8(F, out.ptr<float>(by * 8) + bx * 8, int(out.step1()));
    }
  return out;
}

Status read_jpeg_coefficients(const Frame& frame, JpegCoefficients* out) {
  if (frame.fourcc != kFourccMJPG)
    return Status::Error(Status::kBadInput, "frame " + std::to_string(frame.sequence) +
                                                ": not an MJPEG frame (" +
                                                fourcc_to_string(frame.fourcc) + ")");
  if (frame.payload.size() < 4)
    return Status::Error(Status::kBadInput,
                         "frame " + std::to_string(frame.sequence) + ": empty JPEG payload");
  Decompress d;
  if (setjmp(d.err.back))
    return Status::Error(Status::kBadInput, "frame " + std::to_string(frame.sequence) +
                                                ": bad JPEG (" + d.err.message + ")");
  jpeg_mem_src(&d.ci, frame.payload.data(), static_cast<unsigned long>(frame.payload.size()));
  jpeg_read_header(&d.ci, TRUE);
  if (d.ci.num_components != 3 || d.ci.jpeg_color_space != JCS_YCbCr)
    return Status::Error(Status::kBadInput, "frame " + std::to_string(frame.sequence) +
                                                ": JPEG is not 3-component YCbCr");
  jvirt_barray_ptr* arrays = jpeg_read_coefficients(&d.ci);
  JpegCoefficients& jc = *out;
  jc.width = int(d.ci.image_width), jc.height = int(d.ci.image_height);
  jc.max_h = d.ci.max_h_samp_factor, jc.max_v = d.ci.max_v_samp_factor;
  for (int c = 0; c < 3; ++c) {
    const jpeg_component_info& comp = d.ci.comp_info[c];
    JpegCoefficients::Component& o = jc.components[c];
    if (!comp.quant_table)
      return Status::Error(Status::kBadInput, "frame " + std::to_string(frame.sequence) +
                                                  ": JPEG component without a quantisation table");
    o.h_samp = comp.h_samp_factor, o.v_samp = comp.v_samp_factor;
    o.blocks_w = int(comp.width_in_blocks), o.blocks_h = int(comp.height_in_blocks);
    o.width = (jc.width * o.h_samp + jc.max_h - 1) / jc.max_h;
    o.height = (jc.height * o.v_samp + jc.max_v - 1) / jc.max_v;
    for (int i = 0; i < 64; ++i) o.q[i] = float(comp.quant_table->quantval[i]);
    o.k.create(o.blocks_h * 8, o.blocks_w * 8, CV_32F);
    for (int by = 0; by < o.blocks_h; ++by) {
      JBLOCKARRAY row = d.ci.mem->access_virt_barray(reinterpret_cast<j_common_ptr>(&d.ci),
                                                     arrays[c], JDIMENSION(by), 1, FALSE);
      for (int bx = 0; bx < o.blocks_w; ++bx)
        for (int i = 0; i < 64; ++i)
          o.k.at<float>(by * 8 + i / 8, bx * 8 + i % 8) = float(row[0][bx][i]);
    }
  }
  jpeg_finish_decompress(&d.ci);
  return Status::Ok();
}

}  // namespace mother::capture
