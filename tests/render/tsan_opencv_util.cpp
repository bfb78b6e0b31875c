// tests/render/tsan_opencv_util.cpp — in the render test program (the room's *_util.cpp). Under
// ThreadSanitizer OpenCV runs its parallel_for_ serially: its workers are oneTBB's pool (libtbb,
// uninstrumented), whose joins TSan cannot see, so a buffer a worker allocates and the calling
// thread frees after the join (cv::connectedComponentsWithStats in the avatar's bead inpainting,
// cv::Mat's fastMalloc) is reported as a race. Serial OpenCV keeps every thread TSan reports on one
// of ours.
#include <opencv2/core/utility.hpp>

#if defined(__SANITIZE_THREAD__)
namespace {
const int kSerialOpenCv = [] {
  cv::setNumThreads(0);  // 0: OpenCV's functions run on the calling thread
  return 0;
}();
}  // namespace
#endif
