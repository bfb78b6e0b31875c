// capture/jpeg_coefficients.hpp — an MJPEG frame's quantised DCT coefficients and quantisation
// tables, read without decoding (libjpeg's jpeg_read_coefficients), for decoders that want to
// know what the encoder threw away (model/chroma_restore.hpp restores the bead chroma within it).
//
//   JpegCoefficients jc;
//   Status s = read_jpeg_coefficients(frame, &jc);   // kBadInput on a corrupt or non-JPEG frame
//   const JpegCoefficients::Component& cb = jc.components[1];
//   cv::Mat cb_samples = cb.samples();               // IDCT of k·q: the decoder's Cb plane
//
// JPEG's coefficient F(u,v) is the orthonormal 8×8 DCT-II of the block's samples − 128 (the same
// scaling as cv::dct), quantised to k = round(F / q). So the true F of the encoder's input lies
// in [(k − ½) q, (k + ½) q]: that interval is what this header gives access to.
//
// Pitfalls: a component's plane is padded to whole blocks (and whole MCUs); `width`/`height` are
// its real sample counts. Chroma is subsampled by max_h/h × max_v/v (4:2:0: 2 × 2), and libjpeg's
// encoder averages each 2 × 2 box, so a chroma sample sits at the centre of its box. Only 3-
// component (YCbCr) baseline or progressive JPEGs are accepted.
// Threads: no shared state; any thread may call these, one writer per object at a time.
#pragma once

#include <array>
#include <cstdint>
#include <opencv2/core.hpp>
#include <vector>

#include "capture/frame.hpp"
#include "base/status.hpp"

namespace mother::capture {

using base::Status;  // the one error type of every room (base/status.hpp)

struct JpegCoefficients {
  struct Component {
    int h_samp = 1, v_samp = 1;      // sampling factors (luma 2, 2 in 4:2:0)
    int blocks_w = 0, blocks_h = 0;  // padded plane size in 8×8 blocks
    int width = 0, height = 0;       // real plane size in samples
    std::array<float, 64> q{};       // quantisation step per coefficient, natural order
    cv::Mat k;                       // CV_32F, blocks_h·8 × blocks_w·8: quantised
                                     // coefficient k of block (bx, by) at (bx·8 + u, by·8 + v)
    // The decoder's samples (IDCT of k·q + 128, float, padded plane, not clamped).
    cv::Mat samples() const;
  };
  int width = 0, height = 0;            // image size in pixels
  int max_h = 1, max_v = 1;             // largest sampling factors
  std::array<Component, 3> components;  // Y, Cb, Cr
};

Status read_jpeg_coefficients(const Frame& frame, JpegCoefficients* out);

// The orthonormal 8×8 DCT-II of the block at `in` (row stride in floats) into `out` (8×8, row
// = vertical frequency), and its inverse: cv::dct's result, without its per-call set-up (12 µs
// an 8×8 block, against < 1 µs here).
void dct8x8(const float* in, int in_stride, float* out);
void idct8x8(const float* in, float* out, int out_stride);

}  // namespace mother::capture
