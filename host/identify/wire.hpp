// A small binary encoding for what ranks of a sharded identification exchange (candidates,
// screening keys, prepared probes): fixed-size values in the host's byte order (the ranks of one
// job run the same binary on the same architecture) and length-prefixed strings and vectors.
// A reader that runs past the end, or finds a length that cannot fit, throws Error(kInternal):
// a truncated message is a broken exchange, never silently read as zeros.
#pragma once

#include <cstdint>
#include <cstring>
#include <string>
#include <string_view>
#include <type_traits>
#include <vector>

#include "identify/identify.hpp"

namespace mpuface::wire {

class Writer {
 public:
  template <class T>
  void put(const T& v) {
    static_assert(std::is_trivially_copyable_v<T>);
    const auto* p = reinterpret_cast<const char*>(&v);
    bytes_.append(p, sizeof(T));
  }
  void put_string(std::string_view s) {
    put<std::uint64_t>(s.size());
    bytes_.append(s.data(), s.size());
  }
  // Elements copied as bytes: trivially copyable values, or Eigen's fixed-size vectors (plain
  // arrays of scalars with user-declared copies).
  template <class T>
  void put_vector(const std::vector<T>& v) {
    static_assert(std::is_standard_layout_v<T>);
    put<std::uint64_t>(v.size());
    if (!v.empty()) bytes_.append(reinterpret_cast<const char*>(v.data()), v.size() * sizeof(T));
  }
  std::string take() { return std::move(bytes_); }

 private:
  std::string bytes_;
};

class Reader {
 public:
  explicit Reader(std::string_view bytes) : bytes_(bytes) {}
  template <class T>
  T get() {
    static_assert(std::is_trivially_copyable_v<T>);
    need(sizeof(T));
    T v;
    std::memcpy(&v, bytes_.data() + at_, sizeof(T));
    at_ += sizeof(T);
    return v;
  }
  std::string get_string() {
    const auto n = get<std::uint64_t>();
    need(n);
    std::string s(bytes_.substr(at_, n));
    at_ += n;
    return s;
  }
  template <class T>
  std::vector<T> get_vector() {
    static_assert(std::is_standard_layout_v<T>);
    const auto n = get<std::uint64_t>();
    if (n > (bytes_.size() - at_) / sizeof(T)) need(bytes_.size() + 1);
    std::vector<T> v(n);
    if (n) std::memcpy(static_cast<void*>(v.data()), bytes_.data() + at_, n * sizeof(T));
    at_ += n * sizeof(T);
    return v;
  }
  bool done() const { return at_ == bytes_.size(); }

 private:
  void need(std::uint64_t n) const;
  std::string_view bytes_;
  std::size_t at_ = 0;
};

void put_candidate(Writer& w, const Candidate& c);
Candidate get_candidate(Reader& r);
void put_scan(Writer& w, const Scan& s);  // points and normals: what matching reads
Scan get_scan(Reader& r);

}  // namespace mpuface::wire
