// A seeded mutation fuzzer for the readers (docs/errors.md, "Fuzzing"): inputs are made from a
// corpus of valid files by random edits (bytes flipped, inserted, deleted, ranges repeated or
// swapped between inputs, tokens of the format put in), from a fixed seed, so a failure is
// reproducible by its input index. The oracle is the readers' contract: each input is accepted
// or refused with the reader's own error; any other exception (or a crash, or a sanitizer
// report under the dev preset) fails.
#pragma once

#include <algorithm>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <random>
#include <string>
#include <vector>

namespace efish::fuzz {

/// Inputs per target: EFISH_FUZZ_INPUTS, 100000 by default.
inline long InputsPerTarget() {
  const char* env = std::getenv("EFISH_FUZZ_INPUTS");
  const long n = env ? std::strtol(env, nullptr, 10) : 0;
  return n > 0 ? n : 100000;
}

class Mutator {
 public:
  Mutator(std::vector<std::string> corpus, std::vector<std::string> tokens, std::uint64_t seed)
      : corpus_(std::move(corpus)), tokens_(std::move(tokens)), rng_(seed) {}

  /// The next input: a corpus entry with 1 to 8 edits.
  std::string Next() {
    std::string s = corpus_[Pick(corpus_.size())];
    const int edits = 1 + static_cast<int>(Pick(8));
    for (int e = 0; e < edits; ++e) Edit(s);
    return s;
  }

 private:
  std::size_t Pick(std::size_t n) {
    return n ? std::uniform_int_distribution<std::size_t>(0, n - 1)(rng_) : 0;
  }

  void Edit(std::string& s) {
    const std::size_t at = Pick(s.size() + 1);
    switch (Pick(8)) {
      case 0:  // flip a byte
        if (!s.empty()) s[Pick(s.size())] ^= static_cast<char>(1u << Pick(8));
        break;
      case 1:  // a random byte
        s.insert(s.begin() + at, static_cast<char>(Pick(256)));
        break;
      case 2: {  // delete a range
        const std::size_t n = std::min(s.size() - std::min(at, s.size()), 1 + Pick(16));
        s.erase(std::min(at, s.size()), n);
        break;
      }
      case 3: {  // repeat a range
        if (s.empty()) break;
        const std::size_t from = Pick(s.size());
        const std::string piece = s.substr(from, 1 + Pick(32));
        s.insert(at, piece);
        break;
      }
      case 4:  // a token of the format
      case 5:
        s.insert(at, tokens_[Pick(tokens_.size())]);
        break;
      case 6: {  // a token in place of a word
        const std::size_t end = s.find_first_of(" \n,:[]{}", at);
        s.replace(std::min(at, s.size()),
                  (end == std::string::npos ? s.size() : end) - std::min(at, s.size()),
                  tokens_[Pick(tokens_.size())]);
        break;
      }
      default: {  // a piece of another corpus entry
        const std::string& other = corpus_[Pick(corpus_.size())];
        if (other.empty()) break;
        const std::size_t from = Pick(other.size());
        s.insert(at, other.substr(from, 1 + Pick(64)));
        break;
      }
    }
  }

  std::vector<std::string> corpus_, tokens_;
  std::mt19937_64 rng_;
};

/// The first bytes of an input, printable, for a failure message.
inline std::string Shown(const std::string& s) {
  std::string out;
  for (unsigned char c : s.substr(0, 400)) {
    if (c == '\n') {
      out += "\\n";
    } else if (c < 32 || c > 126) {
      char b[8];
      std::snprintf(b, sizeof b, "\\x%02x", c);
      out += b;
    } else {
      out += static_cast<char>(c);
    }
  }
  return out;
}

}  // namespace efish::fuzz
