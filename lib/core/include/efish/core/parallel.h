// Exceptions out of OpenMP loops: an exception that leaves an OpenMP region ends the process
// (std::terminate), so each iteration runs inside ExceptionCarrier::Run, which keeps the first
// exception thrown, and Rethrow() raises it after the loop:
//
//   ExceptionCarrier carry;
//   #pragma omp parallel for
//   for (int k = 0; k < n; ++k) carry.Run([&] { ... });
//   carry.Rethrow();
#pragma once

#include <exception>
#include <mutex>

namespace efish {

class ExceptionCarrier {
 public:
  /// Runs f(); keeps its exception if it is the first. Once one is kept, later calls skip f.
  template <class F>
  void Run(F&& f) noexcept {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      if (first_) return;
    }
    try {
      f();
    } catch (...) {
      std::lock_guard<std::mutex> lock(mutex_);
      if (!first_) first_ = std::current_exception();
    }
  }
  /// Throws the kept exception, if any.
  void Rethrow() const {
    if (first_) std::rethrow_exception(first_);
  }

 private:
  std::mutex mutex_;
  std::exception_ptr first_;
};

}  // namespace efish
