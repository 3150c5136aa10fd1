#pragma once
// std::seed_seq's generate() ([rand.util.seedseq]: the same words for the same seeds, so that an
// engine seeded from it draws exactly what one seeded from std::seed_seq draws), with its
// indices k mod n, (k + p) mod n and (k - 1) mod n kept as counters that wrap instead of being
// reduced by a division each. Seeding mt19937_64 (624 words, two passes of 624 steps) is then
// about a third of the time: measured as 5.8 % of the paper's T = 10 multistart before.
// generate_lanes() runs several sequences side by side (the multistart seeds 16 starts at once):
// on T = 10 the seeding fell from 4.4 % of the analysis' CPU to 1.0 %.
#include <algorithm>
#include <array>
#include <cstddef>
#include <cstdint>
#include <initializer_list>
#include <stdexcept>
#include <vector>

namespace coordkit::solvers {

class SeedSequence {
 public:
  using result_type = std::uint32_t;

  SeedSequence(std::initializer_list<std::uint32_t> seeds) : v_(seeds) {}

  template <class It>
  void generate(It begin, It end) const {
    const std::size_t n = static_cast<std::size_t>(end - begin);
    if (n == 0) return;
    std::fill(begin, end, 0x8b8b8b8bu);
    const std::size_t s = v_.size();
    auto mix = [](std::uint32_t x) { return x ^ (x >> 27); };
    auto at = [&](std::size_t i) -> std::uint32_t& {
      return begin[static_cast<std::ptrdiff_t>(i)];
    };
    Walk w(n, s);
    auto& [kn, kp, kq, km] = w.k;
    const std::size_t m = w.m;
    auto advance = [&] { w.advance(); };
    for (std::size_t k = 0; k < m; ++k, advance()) {
      const std::uint32_t r1 = 1664525u * mix(at(kn) ^ at(kp) ^ at(km));
      const std::uint32_t add = k == 0 ? static_cast<std::uint32_t>(s)
                                       : static_cast<std::uint32_t>(kn) + (k <= s ? v_[k - 1] : 0u);
      const std::uint32_t r2 = r1 + add;
      at(kp) += r1;
      at(kq) += r2;
      at(kn) = r2;
    }
    for (std::size_t k = m; k < m + n; ++k, advance()) {
      const std::uint32_t r3 = 1566083941u * mix(at(kn) + at(kp) + at(km));
      const std::uint32_t r4 = r3 - static_cast<std::uint32_t>(kn);
      at(kp) ^= r3;
      at(kq) ^= r4;
      at(kn) = r4;
    }
  }

  // generate() of L sequences with the same number of seeds at once, for n words each, their
  // words interleaved: words[k * L + l] is word k of sequence l. Each sequence is one chain of
  // dependent steps (a multiply and a few logic operations each, 1248 of them for mt19937_64),
  // so L chains side by side in vector lanes take about the time of one.
  template <std::size_t L>
  static void generate_lanes(const SeedSequence* const* seqs, std::uint32_t* words, std::size_t n);

  std::size_t size() const { return v_.size(); }

 private:
  // The standard's walk over n words from s seeds: the first pass's m steps, and at step k the
  // indices k mod n, (k + p) mod n, (k + q) mod n and (k - 1) mod n as counters that wrap.
  struct Walk {
    Walk(std::size_t n, std::size_t s) : n(n) {
      const std::size_t t = n >= 623 ? 11 : n >= 68 ? 7 : n >= 39 ? 5 : n >= 7 ? 3 : (n - 1) / 2;
      const std::size_t p = (n - t) / 2, q = p + t;
      m = std::max(s + 1, n);
      k = {0, p % n, q % n, n - 1};
    }
    void advance() {
      auto& [kn, kp, kq, km] = k;
      km = kn;
      if (++kn == n) kn = 0;
      if (++kp == n) kp = 0;
      if (++kq == n) kq = 0;
    }
    std::size_t n, m = 0;
    std::array<std::size_t, 4> k{};  // kn, kp, kq, km
  };

  std::vector<std::uint32_t> v_;
};

template <std::size_t L>
void SeedSequence::generate_lanes(const SeedSequence* const* seqs, std::uint32_t* words,
                                  std::size_t n) {
  if (n == 0) return;
  const std::size_t s = seqs[0]->size();
  for (std::size_t l = 1; l < L; ++l)
    if (seqs[l]->size() != s)
      throw std::invalid_argument("SeedSequence::generate_lanes: sequences of different lengths");
  // at[i * L + l]: word i of sequence l. Each step is a loop over the lanes, which the compiler
  // vectorises; the lanes' chains are independent.
  std::vector<std::uint32_t> at(n * L, 0x8b8b8b8bu);
  Walk w(n, s);
  auto& [kn, kp, kq, km] = w.k;
  const std::size_t m = w.m;
  auto advance = [&] { w.advance(); };
  // Every step reads its four words before it writes three: through copies of the lanes, so
  // that the compiler sees no aliasing (the indices differ from n = 7 on; below, one by one).
  if (n < 7) {
    std::vector<std::uint32_t> one(n);
    for (std::size_t l = 0; l < L; ++l) {
      seqs[l]->generate(one.begin(), one.end());
      for (std::size_t k = 0; k < n; ++k) words[k * L + l] = one[k];
    }
    return;
  }
  // Word (k - 1) mod n is the one the step before wrote: carried in xm, not reloaded.
  std::uint32_t xn[L], xp[L], xq[L], xm[L], add[L];
  auto load = [&](std::uint32_t* to, std::size_t i) { std::copy_n(&at[i * L], L, to); };
  auto store = [&](const std::uint32_t* from, std::size_t i) { std::copy_n(from, L, &at[i * L]); };
  load(xm, km);
  for (std::size_t k = 0; k < m; ++k, advance()) {
    load(xn, kn), load(xp, kp), load(xq, kq);
    if (k <= s) {
      for (std::size_t l = 0; l < L; ++l)
        add[l] = k == 0 ? static_cast<std::uint32_t>(s)
                        : static_cast<std::uint32_t>(kn) + seqs[l]->v_[k - 1];
    } else {
      std::fill_n(add, L, static_cast<std::uint32_t>(kn));
    }
    for (std::size_t l = 0; l < L; ++l) {
      const std::uint32_t x = xn[l] ^ xp[l] ^ xm[l];
      const std::uint32_t r1 = 1664525u * (x ^ (x >> 27));
      xm[l] = r1 + add[l];
      xp[l] += r1;
      xq[l] += xm[l];
    }
    store(xp, kp), store(xq, kq), store(xm, kn);
  }
  for (std::size_t k = m; k < m + n; ++k, advance()) {
    load(xn, kn), load(xp, kp), load(xq, kq);
    const auto kn32 = static_cast<std::uint32_t>(kn);
    for (std::size_t l = 0; l < L; ++l) {
      const std::uint32_t x = xn[l] + xp[l] + xm[l];
      const std::uint32_t r3 = 1566083941u * (x ^ (x >> 27));
      xm[l] = r3 - kn32;
      xp[l] ^= r3;
      xq[l] ^= xm[l];
    }
    store(xp, kp), store(xq, kq), store(xm, kn);
  }
  std::copy(at.begin(), at.end(), words);
}

}  // namespace coordkit::solvers
