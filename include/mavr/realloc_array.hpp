// ReallocArray: a growable array of trivially copyable elements whose
// storage grows with std::realloc.
//
// Why not std::vector: a vector grows by allocating a new block and copying
// into it, so at each growth the old and the new block are both resident.
// For the mesh's tet records (40 bytes per tet, the largest array) that
// transient set the peak memory of refining runs (t16 refined to 1.3M tets:
// 308 MB, 276 MB without the copies). glibc serves large blocks with mmap and
// grows them with mremap, which moves pages instead of copying them. The
// elements are implicit-lifetime types (trivially copyable, trivially
// destructible), so realloc'd storage holds them (C++20 [intro.object]).
#pragma once

#include <cstddef>
#include <cstdlib>
#include <cstring>
#include <new>
#include <type_traits>
#include <utility>

namespace mavr {

template <class T> class ReallocArray {
    static_assert(std::is_trivially_copyable_v<T> && std::is_trivially_destructible_v<T>,
                  "ReallocArray moves its elements with realloc");

public:
    ReallocArray() = default;
    ReallocArray(const ReallocArray& o) { assign(o); }
    ReallocArray(ReallocArray&& o) noexcept { steal(o); }
    ReallocArray& operator=(const ReallocArray& o) {
        if (this != &o) assign(o);
        return *this;
    }
    ReallocArray& operator=(ReallocArray&& o) noexcept {
        if (this != &o) {
            std::free(data_);
            steal(o);
        }
        return *this;
    }
    ~ReallocArray() { std::free(data_); }

    std::size_t size() const { return size_; }
    std::size_t capacity() const { return capacity_; }
    bool empty() const { return size_ == 0; }
    T& operator[](std::size_t i) { return data_[i]; }
    const T& operator[](std::size_t i) const { return data_[i]; }
    T* begin() { return data_; }
    T* end() { return data_ + size_; }
    const T* begin() const { return data_; }
    const T* end() const { return data_ + size_; }

    void reserve(std::size_t n) {
        if (n > capacity_) reallocate(n);
    }
    /// Grows with value-initialised elements (T{}), or shrinks.
    void resize(std::size_t n) {
        reserve(n);
        for (std::size_t i = size_; i < n; ++i) new (data_ + i) T{};
        size_ = n;
    }
    void push_back(const T& value) {
        const T copy = value;  // (value may be an element: realloc may move it)
        if (size_ == capacity_) reallocate(capacity_ < 16 ? 16 : 2 * capacity_);
        new (data_ + size_) T(copy);
        ++size_;
    }
    void clear() { size_ = 0; }
    void shrink_to_fit() {
        if (capacity_ > size_) reallocate(size_);
    }

private:
    void reallocate(std::size_t n) {
        if (n == 0) {
            std::free(data_);
            data_ = nullptr;
            capacity_ = 0;
            return;
        }
        void* p = std::realloc(data_, n * sizeof(T));
        if (!p) throw std::bad_alloc();
        data_ = static_cast<T*>(p);
        capacity_ = n;
    }
    void assign(const ReallocArray& o) {
        size_ = 0;
        reserve(o.size_);
        if (o.size_ > 0) std::memcpy(static_cast<void*>(data_), o.data_, o.size_ * sizeof(T));
        size_ = o.size_;
    }
    void steal(ReallocArray& o) {
        data_ = std::exchange(o.data_, nullptr);
        size_ = std::exchange(o.size_, 0);
        capacity_ = std::exchange(o.capacity_, 0);
    }

    T* data_ = nullptr;
    std::size_t size_ = 0, capacity_ = 0;
};

}  // namespace mavr
