// Long work of the studio (building a map from a recording, localising a
// query, re-extracting a frame's features) runs on a background thread so
// the window stays responsive. One job at a time: starting another while one
// runs is refused with a message, so two writers never race on the map.
//
// A job's work function runs on the worker thread and must not touch the
// studio model; it reports progress through JobProgress and checks
// cancelled(). What it produces is handed to the UI thread by its `finish`
// function, which poll() runs (once per UI frame) after the work returned:
// only there may the model change. No ImGui and no GL here.
#pragma once

#include <atomic>
#include <functional>
#include <memory>
#include <mutex>
#include <string>
#include <thread>

namespace facet::ui {

// Shared between the worker and the UI thread.
class JobProgress {
 public:
  // Worker side.
  void set(size_t done, size_t total);
  void setStage(const std::string& stage);  // "processing frame 12 of 300"
  bool cancelled() const { return cancel_.load(std::memory_order_relaxed); }
  // UI side.
  void cancel() { cancel_.store(true, std::memory_order_relaxed); }
  // 0..1, or -1 when the total is not known yet.
  float fraction() const;
  size_t done() const { return done_.load(std::memory_order_relaxed); }
  size_t total() const { return total_.load(std::memory_order_relaxed); }
  std::string stage() const;

 private:
  std::atomic<size_t> done_{0}, total_{0};
  std::atomic<bool> cancel_{false};
  mutable std::mutex mutex_;
  std::string stage_;
};

// Thrown by a job's work (or by anything it calls through a progress
// callback) to stop early after cancel(); the runner reports "cancelled".
struct JobCancelled {};

class JobRunner {
 public:
  // work(progress) runs on the worker; it returns the function that applies
  // its result on the UI thread (may be empty) and returns a one-line
  // summary ("" = "done"). An exception from work or finish is caught and
  // becomes the job's error message (JobCancelled: "cancelled").
  using Finish = std::function<std::string()>;
  using Work = std::function<Finish(JobProgress&)>;

  JobRunner() = default;
  ~JobRunner();  // cancels a running job and waits for it
  JobRunner(const JobRunner&) = delete;
  JobRunner& operator=(const JobRunner&) = delete;

  // Refused (false, message in lastMessage()) while another job runs.
  bool start(const std::string& title, Work work);
  // UI thread, once per frame: when the job has ended, joins the worker,
  // runs its Finish (on success) and records the outcome. True when a job
  // ended in this call.
  bool poll();
  // Blocks until the running job ends, then poll()s (scripts and tests).
  void wait();
  void cancel();

  bool busy() const { return worker_.joinable(); }
  const std::string& title() const { return title_; }
  // Progress of the running job (nullptr when idle).
  const JobProgress* progress() const { return busy() ? progress_.get() : nullptr; }
  // "built map: 15 local models (12.3 s)", "cancelled", or the error.
  const std::string& lastMessage() const { return message_; }
  bool lastFailed() const { return failed_; }  // also true when cancelled
  bool lastCancelled() const { return last_cancelled_; }
  // Counts ended jobs, so views can notice a new outcome.
  uint64_t finishedCount() const { return finished_; }

 private:
  std::thread worker_;
  std::shared_ptr<JobProgress> progress_;
  std::atomic<bool> done_{false};
  std::string title_, message_, error_;
  bool failed_ = false, cancelled_ = false, last_cancelled_ = false;
  Finish finish_;
  double started_s_ = 0;
  uint64_t finished_ = 0;
};

}  // namespace facet::ui
