// speech/plot.hpp — the paper's figures, drawn with OpenCV (PNG-ready BGR images):
// Figure 8 (emergence k_c(t) of a consonant in its three contexts) and Figure 9 (the six
// parameters synthesised from text: vocalic gesture, final trajectory, tracked reference).
//
//   cv::Mat f8 = speech::figure8(co, report.tokens, "p");          // 6 panels, one per parameter
//   cv::Mat f9 = speech::figure9(synthesis, &ref_t, &ref_params);  // reference optional
//   cv::imwrite("fig8-p.png", f8);
//
// Figure 8: per parameter, each token's k(τ) (colour by vowel: a red, i green, u blue, others
// grey; NaN where w (c − v) is too small to divide by), the weighted mean (thin black) and the
// stylised function (thick black); τ in ms, k from −0.5 to 1.5; the panel title gives w and c.
// Figure 9: per parameter vs time, light grey = vocalic gesture, dark blue = final, red dots =
// reference; consonant maxima marked by ticks with their category.
//
// Pitfalls: the images are 8-bit BGR (cv::imwrite-ready); non-finite values are not drawn, so a
// token whose k(τ) is NaN throughout leaves no curve. The functions keep no state.
// Threads: no shared state; any thread may call these, one writer per object at a time.
#pragma once

#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "speech/coartic.hpp"
#include "speech/generate.hpp"

namespace mother::speech {

cv::Mat figure8(const Coartic& co, const std::vector<Token>& tokens, const std::string& consonant);
cv::Mat figure9(const Synthesis& s, const std::vector<double>* ref_t = nullptr,
                const std::vector<model::Params>* ref = nullptr, const std::string& title = "");

}  // namespace mother::speech
