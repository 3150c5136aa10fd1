#pragma once
// std::mt19937_64's numbers ([rand.eng.mers]: the same words from the same seed sequence, so a
// start draws exactly what it drew from std::mt19937_64), with the engine's first regeneration
// of its 312 state words done word by word as the words are drawn. A start draws a few dozen
// numbers: regenerating all 312 words at the first draw was 1.8 % of the paper's T = 10
// analysis. Word i < 156 of the new block needs old words i, i + 1 and i + 156 only, which the
// regeneration in order has not changed yet; from word 156 on the rest of the block is
// regenerated at once, in the standard's order.
#include <algorithm>
#include <array>
#include <cstddef>
#include <cstdint>

namespace coordkit::solvers {

class MersenneTwister64 {
 public:
  using result_type = std::uint64_t;
  static constexpr result_type min() { return 0; }
  static constexpr result_type max() { return ~result_type{0}; }

  // The 32-bit words seed(q) takes from its seed sequence.
  static constexpr std::size_t kSeedWords = 624;

  // seed(q) of [rand.eng.mers]: two 32-bit words of q.generate() per state word.
  template <class SeedSeq>
  explicit MersenneTwister64(SeedSeq& q) {
    std::array<std::uint32_t, kSeedWords> words;
    q.generate(words.begin(), words.end());
    seed(words.data(), 1);
  }
  // The same from the words a seed sequence generated: word k at words[k * stride]
  // (SeedSequence::generate_lanes' layout).
  MersenneTwister64(const std::uint32_t* words, std::size_t stride) { seed(words, stride); }

  result_type operator()() {
    if (first_block_) {
      if (p_ < kN - kM) {
        x_[p_] = twisted(p_, p_ + 1, p_ + kM);
        return temper(x_[p_++]);
      }
      twist_from(kN - kM);
      first_block_ = false;
    }
    if (p_ >= kN) regenerate();
    return temper(x_[p_++]);
  }

 private:
  static constexpr std::size_t kN = 312, kM = 156;
  static constexpr std::uint64_t kUpper = ~std::uint64_t{0} << 31, kLower = ~kUpper;
  static constexpr std::uint64_t kA = 0xb5026f5aa96619e9ULL;

  void seed(const std::uint32_t* words, std::size_t stride) {
    bool zero = true;
    for (std::size_t i = 0; i < kN; ++i) {
      x_[i] = words[2 * i * stride] | std::uint64_t{words[(2 * i + 1) * stride]} << 32;
      zero = zero && (i == 0 ? (x_[0] & kUpper) == 0 : x_[i] == 0);
    }
    if (zero) x_[0] = std::uint64_t{1} << 63;
  }
  // The new word at `i`: the upper bits of word i, the lower of word j, word k's contribution.
  std::uint64_t twisted(std::size_t i, std::size_t j, std::size_t k) const {
    const std::uint64_t y = (x_[i] & kUpper) | (x_[j] & kLower);
    return x_[k] ^ (y >> 1) ^ ((y & 1) ? kA : 0);
  }
  // Words [first, 312) of the new block, in the standard's order (the words before `first` new).
  void twist_from(std::size_t first) {
    for (std::size_t i = first; i < kN - kM; ++i) x_[i] = twisted(i, i + 1, i + kM);
    for (std::size_t i = std::max(first, kN - kM); i < kN - 1; ++i)
      x_[i] = twisted(i, i + 1, i + kM - kN);
    x_[kN - 1] = twisted(kN - 1, 0, kM - 1);
  }
  void regenerate() {
    twist_from(0);
    p_ = 0;
  }
  static std::uint64_t temper(std::uint64_t z) {
    z ^= (z >> 29) & 0x5555555555555555ULL;
    z ^= (z << 17) & 0x71d67fffeda60000ULL;
    z ^= (z << 37) & 0xfff7eee000000000ULL;
    return z ^ (z >> 43);
  }

  std::array<std::uint64_t, kN> x_;
  std::size_t p_ = 0;        // the next word drawn
  bool first_block_ = true;  // words [p_, 312) of the first block not regenerated yet
};

}  // namespace coordkit::solvers
