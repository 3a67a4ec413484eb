// An Embree 3 device that turns Embree's errors into hrad::Error exceptions.
//
// Embree is a C library: it reports an error by calling the device's error function and by
// storing a code that rtcGetDeviceError returns. An exception must never unwind through Embree's
// C frames, so the error function only records the message; hrad checks the record after each
// call that can fail (creating the device, allocating a buffer, committing a scene) and throws
// from its own code.
#pragma once

#include <memory>
#include <mutex>
#include <string>
#include <utility>

#include <embree3/rtcore.h>

#include "hrad/core/error.hpp"

namespace hrad {

namespace detail {

/// Embree's error codes by name, for messages.
inline const char* embree_error_name(RTCError code) noexcept {
  switch (code) {
    case RTC_ERROR_NONE: return "no error";
    case RTC_ERROR_UNKNOWN: return "unknown error";
    case RTC_ERROR_INVALID_ARGUMENT: return "invalid argument";
    case RTC_ERROR_INVALID_OPERATION: return "invalid operation";
    case RTC_ERROR_OUT_OF_MEMORY: return "out of memory";
    case RTC_ERROR_UNSUPPORTED_CPU: return "unsupported CPU";
    case RTC_ERROR_CANCELLED: return "cancelled";
  }
  return "unrecognised error code";
}

/// What the error function saw since the last check. Embree may call the error function from any
/// thread (a commit runs on TBB's workers), hence the mutex. Lives on the heap so that its address,
/// given to Embree as the error function's user pointer, survives moving the Device.
struct EmbreeErrorLog {
  std::mutex mutex;
  RTCError code = RTC_ERROR_NONE;
  std::string message;  ///< the first message since the last check
  int count = 0;        ///< how many errors since the last check

  // The RTCErrorFunction. noexcept and catching everything: nothing may unwind into Embree.
  static void record(void* user, RTCError code, const char* str) noexcept {
    auto* log = static_cast<EmbreeErrorLog*>(user);
#if HRAD_EXCEPTIONS
    try {
#endif
      const std::lock_guard<std::mutex> lock(log->mutex);
      if (log->count++ == 0) {
        log->code = code;
        log->message = str ? str : "";
      }
#if HRAD_EXCEPTIONS
    } catch (...) {
      // Out of memory while copying the message (or a failed lock): the code is kept by Embree
      // itself and rtcGetDeviceError still reports it.
    }
#endif
  }
};

}  // namespace detail

/// An owned RTCDevice (RAII: released on destruction), whose errors become hrad::Error.
///
/// - Construction creates the device with Embree's configuration string (nullptr or "" for the
///   defaults: all hardware threads, the best ISA) and installs the error function; a failure
///   (e.g. the configuration "threads=abc") throws hrad::Error naming Embree's error code. Embree 3
///   has no message for a device it could not create, only the code.
/// - check(what) throws hrad::Error with Embree's message when any error has been reported since
///   the previous check, and clears it. Call it after each Embree call that can fail.
///
/// Move-only. Thread-safety: the device itself is thread-safe as Embree's is; check() may be called
/// from any thread, but it reports every error recorded on the device since the previous check,
/// whichever thread caused it, so call it where one thread builds (construction of an EmbreeVisibility),
/// not around concurrent queries (which on a committed scene do not fail).
class Device {
 public:
  /// Creates a device; `config` is Embree's configuration string ("threads=1,verbose=1", ...).
  explicit Device(const char* config = nullptr) : log_(std::make_unique<detail::EmbreeErrorLog>()) {
    device_ = rtcNewDevice(config);
    if (device_ == nullptr) {
      const RTCError code = rtcGetDeviceError(nullptr);  // the failed creation's code
      HRAD_THROW(Error(std::string("Embree: rtcNewDevice(\"") + (config ? config : "") +
                  "\") failed: " + detail::embree_error_name(code)));
    }
    rtcSetDeviceErrorFunction(device_, &detail::EmbreeErrorLog::record, log_.get());
  }

  Device(const Device&) = delete;
  Device& operator=(const Device&) = delete;
  Device(Device&& other) noexcept
      : device_(std::exchange(other.device_, nullptr)), log_(std::move(other.log_)) {}
  Device& operator=(Device&& other) noexcept {
    if (this != &other) {
      release();
      device_ = std::exchange(other.device_, nullptr);
      log_ = std::move(other.log_);
    }
    return *this;
  }
  ~Device() { release(); }

  /// The Embree handle, for calls of one's own; null only in a moved-from Device.
  RTCDevice get() const noexcept { return device_; }

  /// Throws hrad::Error("Embree: WHAT: CODE: MESSAGE") when Embree reported an error since the
  /// previous check (then the record is cleared); does nothing otherwise.
  void check(const std::string& what) const {
    if (device_ == nullptr) HRAD_THROW(Error("Embree: " + what + ": the device was moved from"));
    RTCError code = RTC_ERROR_NONE;
    std::string message;
    int count = 0;
    {
      const std::lock_guard<std::mutex> lock(log_->mutex);
      code = log_->code;
      message = std::move(log_->message);
      count = log_->count;
      log_->code = RTC_ERROR_NONE;
      log_->message.clear();
      log_->count = 0;
    }
    // The per-thread code Embree keeps as well: also clears it, and catches an error whose
    // message could not be recorded.
    const RTCError stored = rtcGetDeviceError(device_);
    if (count == 0 && stored == RTC_ERROR_NONE) return;
    if (count == 0) code = stored;
    std::string text = "Embree: " + what + ": " + detail::embree_error_name(code);
    if (!message.empty()) text += ": " + message;
    if (count > 1) text += " (and " + std::to_string(count - 1) + " more)";
    HRAD_THROW(Error(text));
  }

 private:
  void release() noexcept {
    if (device_ != nullptr) {
      // Scenes hold a reference to the device and may outlive this object: detach the error
      // function first so that Embree never calls into a freed log.
      rtcSetDeviceErrorFunction(device_, nullptr, nullptr);
      rtcReleaseDevice(device_);
    }
    device_ = nullptr;
  }

  RTCDevice device_ = nullptr;
  std::unique_ptr<detail::EmbreeErrorLog> log_;
};

}  // namespace hrad
