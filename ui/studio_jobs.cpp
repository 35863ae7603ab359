#include "ui/studio_jobs.h"

#include <chrono>
#include <cstdio>
#include <algorithm>
#include <exception>

namespace facet::ui {

namespace {
double nowSeconds() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}
}  // namespace

void JobProgress::set(size_t done, size_t total) {
  total_.store(total, std::memory_order_relaxed);
  done_.store(done, std::memory_order_relaxed);
}

void JobProgress::setStage(const std::string& stage) {
  std::lock_guard<std::mutex> lock(mutex_);
  stage_ = stage;
}

std::string JobProgress::stage() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return stage_;
}

float JobProgress::fraction() const {
  const size_t total = total_.load(std::memory_order_relaxed);
  if (total == 0) return -1.f;
  return float(std::min(done_.load(std::memory_order_relaxed), total)) / float(total);
}

JobRunner::~JobRunner() {
  if (worker_.joinable()) {
    progress_->cancel();
    worker_.join();
  }
}

bool JobRunner::start(const std::string& title, Work work) {
  if (busy()) {
    message_ = "\"" + title + "\" must wait: \"" + title_ + "\" is still running (cancel it or wait)";
    failed_ = true;
    return false;
  }
  title_ = title;
  progress_ = std::make_shared<JobProgress>();
  done_.store(false);
  error_.clear();
  cancelled_ = false;
  finish_ = nullptr;
  started_s_ = nowSeconds();
  worker_ = std::thread([this, work = std::move(work), progress = progress_]() {
    try {
      finish_ = work(*progress);
      if (progress->cancelled()) cancelled_ = true;
    } catch (const JobCancelled&) {
      cancelled_ = true;
    } catch (const std::exception& e) {
      error_ = e.what();
    } catch (...) {
      error_ = "unknown error";
    }
    done_.store(true, std::memory_order_release);
  });
  return true;
}

bool JobRunner::poll() {
  if (!worker_.joinable() || !done_.load(std::memory_order_acquire)) return false;
  worker_.join();
  const double seconds = nowSeconds() - started_s_;
  char took[32];
  std::snprintf(took, sizeof took, " (%.1f s)", seconds);
  last_cancelled_ = cancelled_;
  if (cancelled_) {
    failed_ = true;
    message_ = title_ + ": cancelled" + took;
  } else if (!error_.empty()) {
    failed_ = true;
    message_ = title_ + " failed: " + error_;
  } else {
    failed_ = false;
    message_ = title_ + ": done" + took;
    if (finish_) {
      try {
        const std::string summary = finish_();
        if (!summary.empty()) message_ = title_ + ": " + summary + took;
      } catch (const std::exception& e) {
        failed_ = true;
        message_ = title_ + " failed: " + e.what();
      }
    }
  }
  finish_ = nullptr;
  ++finished_;
  return true;
}

void JobRunner::wait() {
  if (worker_.joinable()) {
    while (!done_.load(std::memory_order_acquire)) std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
  poll();
}

void JobRunner::cancel() {
  if (busy()) progress_->cancel();
}

}  // namespace facet::ui
