// Small RAII and error helpers over the HDF5 C API, private to the run file.
#pragma once

#include <hdf5.h>

#include <string>
#include <utility>

namespace debrislab::runfile::detail {

/// Turns off HDF5's own printing of its error stack (messages are built from it instead); idempotent.
void silence_hdf5_errors();

/// The most specific message on HDF5's error stack, e.g. "truncated file: eof = 96, ...", then clears the
/// stack; empty when the stack holds nothing.
std::string hdf5_error_text();

/// Owns one HDF5 identifier and closes it with the matching H5?close.
class Handle {
 public:
  using Closer = herr_t (*)(hid_t);
  Handle() = default;
  Handle(hid_t id, Closer closer) : id_(id), closer_(closer) {}
  ~Handle() { reset(); }
  Handle(const Handle&) = delete;
  Handle& operator=(const Handle&) = delete;
  Handle(Handle&& other) noexcept : id_(std::exchange(other.id_, H5I_INVALID_HID)), closer_(other.closer_) {}
  Handle& operator=(Handle&& other) noexcept {
    if (this != &other) {
      reset();
      id_ = std::exchange(other.id_, H5I_INVALID_HID);
      closer_ = other.closer_;
    }
    return *this;
  }
  hid_t get() const { return id_; }
  bool valid() const { return id_ >= 0; }
  /// Closes now; returns false if HDF5 reported a failure.
  bool reset() {
    bool closed = true;
    if (id_ >= 0 && closer_ != nullptr) closed = closer_(id_) >= 0;
    id_ = H5I_INVALID_HID;
    return closed;
  }

 private:
  hid_t id_ = H5I_INVALID_HID;
  Closer closer_ = nullptr;
};

}  // namespace debrislab::runfile::detail
