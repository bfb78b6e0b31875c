// model/chroma_restore.hpp — an MJPEG frame decoded with its chroma restored: the chroma the
// encoder could have had, sharp where the luma has an edge, and consistent with every quantised
// coefficient the frame stores. For measuring small coloured marks (the 5 mm green beads are
// 4–5 px wide in the mirror view, 2 chroma samples at 4:2:0).
//
//   capture::Decoder dec;
//   Status s = decode_restored(dec, frame, ChromaRestoreOptions{}, &bgr);  // any frame format
//
// Why: at MJPEG quality 85 the chroma planes are coded at half resolution with coarse steps, so a
// bead's chroma disc comes back blurred and skewed by how its blocks were coded; each posture's
// coding is fixed, so averaging frames does not remove it. The luma is full resolution and finely
// quantised, and a bead's edge is an edge there too.
//
// Algorithm (alternating projections, after the POCS decoders of JPEG restoration — Zakhor 1992,
// Yang, Galatsanos & Katsaggelos 1995 — with a luma-guided prior instead of a smoothness one):
//   X ← bilinear upsampling of the decoded chroma (as libjpeg's "fancy" upsampling);
//   repeat `iterations` times:
//     X ← guided filter of X by the luma (He, Sun & Tang: locally X ≈ a·Y + b), the prior;
//     X ← X + replicate(P(down(X)) − down(X)), the closest full-resolution chroma whose 2 × 2
//         box average (the encoder's subsampling) has every DCT coefficient inside its
//         quantisation interval [(k − ½) q, (k + ½) q] (P clamps each coefficient).
// The luma is used as decoded. Approximation: the encoder is assumed to subsample by 2 × 2 box
// averages (libjpeg's, and most cameras'); a camera that filters differently gets a slightly
// inconsistent projection, no worse than the plain decode on average.
//
// Pitfalls: slow for live use — 88 ms a 640×480 frame at 3 iterations, 114× the plain MJPEG
// decode of the same frame (build/bin/mother_bench_model: BM_DecodeRestored/3 vs BM_DecodeMjpeg);
// it is for measuring training frames, not for the tracker. The guided prior also leaks some luma
// shading into the chroma (a sphere lit from above comes out ≈ 0.05 px low in the direct view).
// Threads: no shared state; any thread may call these, one writer per object at a time.
#pragma once

#include <opencv2/core.hpp>
#include <string>

#include "capture/decode.hpp"
#include "capture/jpeg_coefficients.hpp"

namespace mother::model {

struct ChromaRestoreOptions {
  int iterations = 3;       // 0..20: prior + projection rounds; 0 = plain (bilinear) decode.
                            // Corpus fixture (q85), beads: 3 and 8 alike (0.329, 0.328
                            // mm with a 1 px disc edge), 8 takes 1.7× the time
  int guide_radius_px = 1;  // 1..3: guided-filter window radius, px (larger leaks shading)
  double guide_eps = 4;     // > 0: guided-filter ridge on the luma variance (8-bit units²)

  bool check(std::string* why) const;
};

// He, Sun & Tang's guided filter of `x` by `guide` (both CV_32F, same size): in every
// (2·radius + 1)² window x ≈ a·guide + b (ridge eps on a), the coefficients averaged over the
// windows covering a pixel. `border`: the box filters' cv::BorderTypes.
cv::Mat guided_filter(const cv::Mat& x, const cv::Mat& guide, int radius, double eps,
                      int border = cv::BORDER_REFLECT_101);

// The frame as 8-bit BGR (JFIF YCbCr → RGB) with restored chroma.
void restore_chroma(const capture::JpegCoefficients& jc, const ChromaRestoreOptions& options,
                    cv::Mat* bgr);

// `frame` decoded by `dec` (which refuses damaged frames: kBadInput), then, for an MJPEG frame
// and options.iterations > 0, with its chroma restored. Other formats are decoded as they are.
base::Status decode_restored(capture::Decoder& dec, const capture::Frame& frame,
                                const ChromaRestoreOptions& options, cv::Mat* bgr);

}  // namespace mother::model
