#include "drivers/sim/gif_writer.h"

#include <cmath>
#include <stdexcept>

namespace pickplace::drivers::sim {
namespace {

constexpr int kRedLevels = 6;
constexpr int kGreenLevels = 7;
constexpr int kBlueLevels = 6;
constexpr int kCubeSize = kRedLevels * kGreenLevels * kBlueLevels;  // 252
constexpr std::uint8_t kGreys[4] = {32, 96, 160, 224};

std::uint8_t Level(int i, int levels) {
  return static_cast<std::uint8_t>(std::lround(255.0 * i / (levels - 1)));
}

int Nearest(std::uint8_t v, int levels) {
  return static_cast<int>(std::lround(v * (levels - 1) / 255.0));
}

void Put16(std::vector<std::uint8_t>& b, int v) {
  b.push_back(static_cast<std::uint8_t>(v & 0xff));
  b.push_back(static_cast<std::uint8_t>((v >> 8) & 0xff));
}

// LSB-first bit packing into GIF sub-blocks of at most 255 bytes.
class BitPacker {
 public:
  void Write(int code, int bits) {
    acc_ |= static_cast<std::uint32_t>(code) << nbits_;
    nbits_ += bits;
    while (nbits_ >= 8) {
      bytes_.push_back(static_cast<std::uint8_t>(acc_ & 0xff));
      acc_ >>= 8;
      nbits_ -= 8;
    }
  }
  std::vector<std::uint8_t> Blocks() {
    if (nbits_ > 0) bytes_.push_back(static_cast<std::uint8_t>(acc_ & 0xff));
    acc_ = 0;
    nbits_ = 0;
    std::vector<std::uint8_t> out;
    for (std::size_t i = 0; i < bytes_.size(); i += 255) {
      const std::size_t n = std::min<std::size_t>(255, bytes_.size() - i);
      out.push_back(static_cast<std::uint8_t>(n));
      out.insert(out.end(), bytes_.begin() + i, bytes_.begin() + i + n);
    }
    out.push_back(0);
    return out;
  }

 private:
  std::vector<std::uint8_t> bytes_;
  std::uint32_t acc_ = 0;
  int nbits_ = 0;
};

// GIF's variable-length LZW with 8-bit pixels: clear code 256, end 257, codes up to 12 bits.
std::vector<std::uint8_t> Lzw(const std::vector<std::uint8_t>& pixels) {
  constexpr int kClear = 256, kEnd = 257, kFirst = 258, kMaxCodes = 4096;
  std::vector<std::int16_t> child(static_cast<std::size_t>(kMaxCodes) * 256, -1);
  BitPacker bits;
  int code_size = 9;
  int next = kFirst;
  bits.Write(kClear, code_size);
  if (pixels.empty()) {
    bits.Write(kEnd, code_size);
    return bits.Blocks();
  }
  int prefix = pixels[0];
  for (std::size_t i = 1; i < pixels.size(); ++i) {
    const int p = pixels[i];
    const std::size_t slot = static_cast<std::size_t>(prefix) * 256 + p;
    if (child[slot] >= 0) {
      prefix = child[slot];
      continue;
    }
    bits.Write(prefix, code_size);
    if (next < kMaxCodes) {
      child[slot] = static_cast<std::int16_t>(next++);
      if (next > (1 << code_size) && code_size < 12) ++code_size;
    } else {
      bits.Write(kClear, code_size);
      std::fill(child.begin(), child.end(), static_cast<std::int16_t>(-1));
      code_size = 9;
      next = kFirst;
    }
    prefix = p;
  }
  bits.Write(prefix, code_size);
  bits.Write(kEnd, code_size);
  return bits.Blocks();
}

}  // namespace

std::uint8_t GifWriter::PaletteIndex(std::uint8_t r, std::uint8_t g, std::uint8_t b) {
  const int ri = Nearest(r, kRedLevels), gi = Nearest(g, kGreenLevels),
            bi = Nearest(b, kBlueLevels);
  const int cube = (ri * kGreenLevels + gi) * kBlueLevels + bi;
  auto dist = [&](int cr, int cg, int cb) {
    return (cr - r) * (cr - r) + (cg - g) * (cg - g) + (cb - b) * (cb - b);
  };
  int best = cube;
  int best_d = dist(Level(ri, kRedLevels), Level(gi, kGreenLevels), Level(bi, kBlueLevels));
  for (int k = 0; k < 4; ++k) {
    const int d = dist(kGreys[k], kGreys[k], kGreys[k]);
    if (d < best_d) {
      best_d = d;
      best = kCubeSize + k;
    }
  }
  return static_cast<std::uint8_t>(best);
}

void GifWriter::PaletteColour(std::uint8_t index, std::uint8_t* r, std::uint8_t* g,
                              std::uint8_t* b) {
  if (index >= kCubeSize) {
    *r = *g = *b = kGreys[index - kCubeSize];
    return;
  }
  *b = Level(index % kBlueLevels, kBlueLevels);
  *g = Level((index / kBlueLevels) % kGreenLevels, kGreenLevels);
  *r = Level(index / (kBlueLevels * kGreenLevels), kRedLevels);
}

GifWriter::GifWriter(const std::string& path, int width, int height, int delay_cs)
    : path_(path), width_(width), height_(height), delay_cs_(delay_cs) {
  if (width < 1 || width > 65535 || height < 1 || height > 65535) {
    throw std::invalid_argument("GifWriter: size must be 1 ... 65535 pixels");
  }
  if (delay_cs < 0 || delay_cs > 65535) {
    throw std::invalid_argument("GifWriter: delay must be 0 ... 65535 hundredths of a second");
  }
  out_.open(path, std::ios::binary);
  if (!out_) throw std::runtime_error(path + ": cannot write animation (is the folder writable?)");
  std::vector<std::uint8_t> head = {'G', 'I', 'F', '8', '9', 'a'};
  Put16(head, width);
  Put16(head, height);
  head.push_back(0xF7);  // global colour table of 256 entries, 8 bits of colour resolution
  head.push_back(0);     // background colour
  head.push_back(0);     // square pixels
  for (int i = 0; i < 256; ++i) {
    std::uint8_t r, g, b;
    PaletteColour(static_cast<std::uint8_t>(i), &r, &g, &b);
    head.push_back(r);
    head.push_back(g);
    head.push_back(b);
  }
  // NETSCAPE2.0: loop forever.
  const char app[] = "NETSCAPE2.0";
  head.insert(head.end(), {0x21, 0xFF, 0x0B});
  head.insert(head.end(), app, app + 11);
  head.insert(head.end(), {0x03, 0x01, 0x00, 0x00, 0x00});
  Put(head);
}

GifWriter::~GifWriter() {
  if (!finished_) {
    try {
      Finish();
    } catch (...) {
    }
  }
}

void GifWriter::Put(const std::vector<std::uint8_t>& bytes) {
  out_.write(reinterpret_cast<const char*>(bytes.data()),
             static_cast<std::streamsize>(bytes.size()));
}

void GifWriter::AddFrame(const std::vector<std::uint8_t>& rgb) {
  if (finished_) throw std::logic_error("GifWriter::AddFrame after Finish");
  const std::size_t n = static_cast<std::size_t>(width_) * height_;
  if (rgb.size() != 3 * n) {
    throw std::invalid_argument("GifWriter::AddFrame: expected " + std::to_string(3 * n) +
                                " bytes (width x height x RGB), got " + std::to_string(rgb.size()));
  }
  std::vector<std::uint8_t> indices(n);
  for (std::size_t i = 0; i < n; ++i) {
    indices[i] = PaletteIndex(rgb[3 * i], rgb[3 * i + 1], rgb[3 * i + 2]);
  }
  std::vector<std::uint8_t> block = {0x21, 0xF9, 0x04, 0x04};  // graphic control: keep frame
  Put16(block, delay_cs_);
  block.insert(block.end(), {0x00, 0x00});
  block.push_back(0x2C);  // image descriptor: the whole screen, global colours
  Put16(block, 0);
  Put16(block, 0);
  Put16(block, width_);
  Put16(block, height_);
  block.push_back(0x00);
  block.push_back(8);  // LZW minimum code size
  const std::vector<std::uint8_t> data = Lzw(indices);
  block.insert(block.end(), data.begin(), data.end());
  Put(block);
  ++frames_;
}

void GifWriter::Finish() {
  if (finished_) return;
  finished_ = true;
  out_.put(0x3B);
  out_.close();
  if (!out_) throw std::runtime_error(path_ + ": writing the animation failed");
}

}  // namespace pickplace::drivers::sim
