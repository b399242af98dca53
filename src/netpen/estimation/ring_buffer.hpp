#pragma once
// A fixed-capacity ring buffer with sorted insertion, for the EKF's state/measurement history.
// Storage is allocated once in the constructor; push/insert/pop never allocate. Pushing into a
// full buffer drops the oldest element. Index 0 is the oldest element.
#include <cassert>
#include <cstddef>
#include <utility>
#include <vector>

namespace netpen::estimation {

template <typename T>
class RingBuffer {
 public:
  explicit RingBuffer(std::size_t capacity) : data_(capacity > 0 ? capacity : 1) {}

  std::size_t capacity() const { return data_.size(); }
  std::size_t size() const { return size_; }
  bool empty() const { return size_ == 0; }
  bool full() const { return size_ == data_.size(); }
  void clear() { head_ = size_ = 0; }

  T& operator[](std::size_t i) {
    assert(i < size_);
    return data_[wrap(head_ + i)];
  }
  const T& operator[](std::size_t i) const {
    assert(i < size_);
    return data_[wrap(head_ + i)];
  }
  T& front() { return (*this)[0]; }
  T& back() { return (*this)[size_ - 1]; }
  const T& front() const { return (*this)[0]; }
  const T& back() const { return (*this)[size_ - 1]; }

  // Appends, dropping the oldest element when full. Returns the new element.
  T& push_back(const T& v) {
    if (full()) pop_front();
    T& slot = data_[wrap(head_ + size_)];
    slot = v;
    ++size_;
    return slot;
  }

  // Appends a slot for the caller to fill in place (saves a copy of large elements); it holds
  // whatever value it held before.
  T& push_back_slot() {
    if (full()) pop_front();
    T& slot = data_[wrap(head_ + size_)];
    ++size_;
    return slot;
  }

  void pop_front() {
    assert(size_ > 0);
    head_ = wrap(head_ + 1);
    --size_;
  }

  // Inserts before index i (0 <= i <= size), shifting the younger elements up. When full, the
  // oldest element is dropped first, so i must be >= 1 then (it is decremented accordingly).
  // Returns the index of the inserted element.
  std::size_t insert(std::size_t i, const T& v) {
    assert(i <= size_);
    if (full()) {
      assert(i >= 1);
      pop_front();
      --i;
    }
    ++size_;
    for (std::size_t j = size_ - 1; j > i; --j) (*this)[j] = std::move((*this)[j - 1]);
    (*this)[i] = v;
    return i;
  }

 private:
  std::size_t wrap(std::size_t k) const { return k >= data_.size() ? k - data_.size() : k; }

  std::vector<T> data_;
  std::size_t head_ = 0;
  std::size_t size_ = 0;
};

}  // namespace netpen::estimation
