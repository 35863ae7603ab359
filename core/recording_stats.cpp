#include "core/recording_stats.h"

#include <atomic>
#include <condition_variable>
#include <exception>
#include <mutex>
#include <thread>
#include <vector>

#include "core/image_io.h"

namespace facet {

DepthStats scanDepthStats(const Recording& rec, size_t stride, int threads, const ProgressFn& progress) {
  if (stride == 0) stride = 1;
  std::vector<size_t> todo;
  for (size_t i = 0; i < rec.size(); i += stride) todo.push_back(i);
  const int invalid_at = rec.calibration().depth_invalid_at_or_above;
  threads = std::max(1, std::min<int>(threads, int(todo.size())));

  // A histogram over raw values gives the exact median without storing pixels.
  std::vector<std::vector<uint64_t>> hist(threads, std::vector<uint64_t>(65536, 0));
  std::vector<uint64_t> total_pixels(threads, 0);
  std::atomic<size_t> next{0}, done{0};
  std::exception_ptr error;
  std::mutex mu;
  std::condition_variable cv;

  auto worker = [&](int t) {
    try {
      for (size_t j; (j = next++) < todo.size();) {
        {
          std::lock_guard<std::mutex> lock(mu);
          if (error) return;
        }
        const cv::Mat d = loadDepthImage(rec.info(todo[j]).depth_path);
        uint64_t* h = hist[t].data();
        for (int v = 0; v < d.rows; ++v) {
          const uint16_t* row = d.ptr<uint16_t>(v);
          for (int u = 0; u < d.cols; ++u) ++h[row[u]];
        }
        total_pixels[t] += uint64_t(d.total());
        ++done;
        cv.notify_one();
      }
    } catch (...) {
      std::lock_guard<std::mutex> lock(mu);
      if (!error) error = std::current_exception();
      cv.notify_one();
    }
  };
  std::vector<std::thread> pool;
  for (int t = 1; t < threads; ++t) pool.emplace_back(worker, t);
  // The calling thread reports progress while the helpers work, then joins in.
  std::thread main_worker(worker, 0);
  {
    std::unique_lock<std::mutex> lock(mu);
    while (done < todo.size() && !error) {
      cv.wait_for(lock, std::chrono::milliseconds(100));
      if (progress) progress(done.load(), todo.size());
    }
  }
  main_worker.join();
  for (auto& th : pool) th.join();
  if (error) std::rethrow_exception(error);
  if (progress) progress(todo.size(), todo.size());

  std::vector<uint64_t> h(65536, 0);
  uint64_t pixels = 0;
  for (int t = 0; t < threads; ++t) {
    pixels += total_pixels[t];
    for (int r = 0; r < 65536; ++r) h[r] += hist[t][r];
  }
  DepthStats s;
  s.frames_scanned = todo.size();
  uint64_t valid = 0;
  for (int r = 1; r < invalid_at && r < 65536; ++r) valid += h[r];
  s.valid_fraction = pixels ? double(valid) / pixels : 0;
  if (valid) {
    int r = 1;
    while (h[r] == 0) ++r;
    s.min_raw = r;
    r = std::min(invalid_at, 65536) - 1;
    while (h[r] == 0) --r;
    s.max_raw = r;
    uint64_t acc = 0;
    for (r = 1; r < invalid_at; ++r) {
      acc += h[r];
      if (2 * acc >= valid) break;
    }
    s.median_raw = r;
  }
  const double u = rec.calibration().depth_units_per_m;
  s.min_m = s.min_raw / u, s.max_m = s.max_raw / u, s.median_m = s.median_raw / u;
  return s;
}

}  // namespace facet
