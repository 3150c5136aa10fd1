#pragma once
// Solver results as bytes and back, exactly (doubles bit for bit), for ProcessGroup::all_gather:
// a result decoded on another process merges as the one that was solved there.
#include <cstdint>
#include <cstring>
#include <stdexcept>
#include <string>

#include "coordkit/solvers/infeasibility.hpp"
#include "coordkit/solvers/semismooth_newton.hpp"

namespace coordkit::solvers {

class ByteWriter {
 public:
  template <class T>
  void put(const T& v) {
    static_assert(std::is_trivially_copyable_v<T>);
    bytes_.append(reinterpret_cast<const char*>(&v), sizeof v);
  }
  void put(const std::string& s);
  void put(const Eigen::VectorXd& v);
  void put(const SemismoothNewtonResult& r);
  void put(const InfeasibilityTest& t);
  std::string take() { return std::move(bytes_); }

 private:
  std::string bytes_;
};

class ByteReader {
 public:
  explicit ByteReader(const std::string& bytes) : bytes_(bytes) {}
  template <class T>
  T get() {
    static_assert(std::is_trivially_copyable_v<T>);
    T v;
    need(sizeof v);
    std::memcpy(&v, bytes_.data() + at_, sizeof v);
    at_ += sizeof v;
    return v;
  }
  std::string get_string();
  Eigen::VectorXd get_vector();
  SemismoothNewtonResult get_result();
  InfeasibilityTest get_test();
  bool done() const { return at_ == bytes_.size(); }

 private:
  void need(std::size_t n) const {
    if (bytes_.size() - at_ < n) throw std::runtime_error("a truncated block from another process");
  }
  const std::string& bytes_;
  std::size_t at_ = 0;
};

}  // namespace coordkit::solvers
