#include "util/workers.hpp"

#include <atomic>
#include <condition_variable>
#include <exception>
#include <mutex>
#include <thread>
#include <vector>

namespace armplan {
namespace {

class Pool {
 public:
  ~Pool() {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      quit_ = true;
    }
    wake_.notify_all();
    for (std::thread& t : workers_) t.join();
  }

  void run(long count, int threads, long chunk, const std::function<void(long)>& fn) {
    while (static_cast<int>(workers_.size()) < threads - 1)
      workers_.emplace_back([this, id = static_cast<int>(workers_.size())] { serve(id); });
    {
      std::lock_guard<std::mutex> lock(mutex_);
      fn_ = &fn;
      count_ = count;
      chunk_ = chunk;
      helpers_ = threads - 1;
      next_.store(0);
      busy_ = threads - 1;
      error_ = nullptr;
      ++round_;
    }
    wake_.notify_all();
    work();
    std::unique_lock<std::mutex> lock(mutex_);
    done_.wait(lock, [&] { return busy_ == 0; });
    fn_ = nullptr;
    if (error_) std::rethrow_exception(error_);
  }

 private:
  // Takes chunks until none is left.
  void work() {
    while (true) {
      const long begin = next_.fetch_add(chunk_);
      if (begin >= count_) return;
      const long end = std::min(count_, begin + chunk_);
      for (long i = begin; i < end; ++i) {
        try {
          (*fn_)(i);
        } catch (...) {
          std::lock_guard<std::mutex> lock(mutex_);
          if (!error_) error_ = std::current_exception();
        }
      }
    }
  }

  void serve(int id) {
    long seen = 0;
    std::unique_lock<std::mutex> lock(mutex_);
    while (true) {
      wake_.wait(lock, [&] { return quit_ || (round_ != seen && id < helpers_); });
      if (quit_) return;
      seen = round_;
      lock.unlock();
      work();
      lock.lock();
      if (--busy_ == 0) done_.notify_one();
    }
  }

  std::vector<std::thread> workers_;
  std::mutex mutex_;
  std::condition_variable wake_, done_;
  const std::function<void(long)>* fn_ = nullptr;
  long count_ = 0, chunk_ = 1;
  int helpers_ = 0;  // workers 0..helpers_-1 take part in this round
  int busy_ = 0;     // of them, not yet done
  long round_ = 0;
  bool quit_ = false;
  std::atomic<long> next_{0};
  std::exception_ptr error_;
};

}  // namespace

void parallel_for(long count, int threads, long chunk, const std::function<void(long)>& fn) {
  if (threads <= 1 || count <= chunk) {
    for (long i = 0; i < count; ++i) fn(i);
    return;
  }
  thread_local Pool pool;
  pool.run(count, threads, chunk, fn);
}

}  // namespace armplan
