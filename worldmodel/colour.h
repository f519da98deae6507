#pragma once

#include <cstdint>

namespace pickplace::worldmodel {

/// An 8-bit sRGB colour.
struct Rgb {
  std::uint8_t r = 128;
  std::uint8_t g = 128;
  std::uint8_t b = 128;
  friend bool operator==(const Rgb& x, const Rgb& y) {
    return x.r == y.r && x.g == y.g && x.b == y.b;
  }
};

}  // namespace pickplace::worldmodel
