// Tests of hrad::Image (hrad/core/image.hpp) and its writers (hrad/io/exr.hpp, hrad/io/png.hpp).
// Every check compares with a number found independently: the values written, read back by
// another decoder (OpenEXR's own InputFile, stb_image); the sRGB curve evaluated here from its
// definition; a percentile counted by hand.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <limits>
#include <sstream>
#include <string>
#include <vector>

#include <OpenEXR/ImfChannelList.h>
#include <OpenEXR/ImfHeader.h>
#include <OpenEXR/ImfInputFile.h>
#include <OpenEXR/ImfOutputFile.h>
#include <stb_image.h>

#include "hrad/io/image.hpp"

namespace fs = std::filesystem;

namespace {

fs::path fresh_dir(const char* name) {
  const fs::path dir = fs::path(HRAD_TEST_OUTPUT_DIR) / name;
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

std::vector<unsigned char> read_bytes(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  const std::string bytes = s.str();
  return {bytes.begin(), bytes.end()};
}

std::size_t files_in(const fs::path& dir) {
  return static_cast<std::size_t>(
      std::distance(fs::directory_iterator(dir), fs::directory_iterator()));
}

/// The decoded 8-bit RGB pixels of a PNG, by stb_image (not the writer's code).
struct Decoded {
  int w = 0, h = 0, comp = 0;
  std::vector<unsigned char> rgb;
};
Decoded decode_png(const std::vector<unsigned char>& file) {
  Decoded d;
  unsigned char* p =
      stbi_load_from_memory(file.data(), int(file.size()), &d.w, &d.h, &d.comp, 3);
  REQUIRE(p != nullptr);
  d.rgb.assign(p, p + 3 * std::size_t(d.w) * std::size_t(d.h));
  stbi_image_free(p);
  return d;
}

/// A seekable in-memory stream buffer that refuses to grow past `limit` bytes: a disk that fills.
class FullDiskBuf : public std::stringbuf {
 public:
  explicit FullDiskBuf(std::streamsize limit) : limit_(limit) {}

 protected:
  std::streamsize xsputn(const char* s, std::streamsize n) override {
    if (pptr() - pbase() + n > limit_) return 0;
    return std::stringbuf::xsputn(s, n);
  }
  int_type overflow(int_type c) override {
    if (pptr() - pbase() >= limit_) return traits_type::eof();
    return std::stringbuf::overflow(c);
  }

 private:
  std::streamsize limit_;
};

/// The sRGB encoding from IEC 61966-2-1, in double, to 8 bits: the reference for the writer.
int srgb_reference(double v) {
  v = std::clamp(v, 0.0, 1.0);
  const double s = v <= 0.0031308 ? 12.92 * v : 1.055 * std::pow(v, 1.0 / 2.4) - 0.055;
  return int(std::floor(s * 255.0 + 0.5));
}

}  // namespace

TEST_CASE("Image: row-major from the top row, interleaved RGB floats", "[image]") {
  hrad::Image im(3, 2, glm::vec3(0.25f));
  CHECK(im.width() == 3);
  CHECK(im.height() == 2);
  CHECK(im.pixel_count() == 6);
  im(2, 1) = {1.0f, 2.0f, 3.0f};
  im.at(0, 1) = {4.0f, 5.0f, 6.0f};
  // Pixel (x, y) is at float offset 3·(y·width + x).
  CHECK(im.data()[3 * (1 * 3 + 2) + 0] == 1.0f);
  CHECK(im.data()[3 * (1 * 3 + 2) + 2] == 3.0f);
  CHECK(im.data()[3 * (1 * 3 + 0) + 1] == 5.0f);
  CHECK(im.row(1)[2] == glm::vec3(1.0f, 2.0f, 3.0f));
  CHECK(im.row(0)[1] == glm::vec3(0.25f));
  hrad::Image copy = im;
  CHECK(copy == im);
  copy(0, 0).g = 0.5f;
  CHECK_FALSE(copy == im);
  CHECK(hrad::Image().empty());
}

TEST_CASE("EXR: float RGB round trip is exact, HDR and negative values kept", "[image][exr]") {
  const fs::path dir = fresh_dir("exr");
  const fs::path path = dir / "round_trip.exr";
  const int w = 13, h = 7;
  hrad::Image im(w, h);
  const float special[] = {0.0f,   -0.0f,  1.0f,    0.5f,     1e-30f,  // a tiny normal
                           1e-42f,  // a denormal
                           65504.0f, 65520.0f,  // the largest half and one past it
                           3.4e38f, -2.5f,   0.1f,   1.0f / 3.0f, 12345.678f};
  std::uint32_t state = 12345;
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      state = state * 1664525u + 1013904223u;
      const float r = special[(x + y) % 13];
      const float g = float(state >> 8) * 0x1p-24f * 100.0f;  // arbitrary floats in [0, 100)
      const float b = float(y * w + x) - 40.0f;
      im(x, y) = {r, g, b};
    }
  im(0, 0) = {18.387f, 10.9873f, 2.75357f};  // the Cornell light's radiance: far above 1

  hrad::write_exr(im, path);
  const hrad::Image back = hrad::read_exr(path);
  WARN("EXR " << w << " x " << h << ": " << fs::file_size(path) << " bytes; pixel (0,0) written ("
              << im(0, 0).r << ", " << im(0, 0).g << ", " << im(0, 0).b << "), read ("
              << back(0, 0).r << ", " << back(0, 0).g << ", " << back(0, 0).b << ")");
  REQUIRE(back.width() == w);
  REQUIRE(back.height() == h);
  int differ = 0;
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x)
      for (int c = 0; c < 3; ++c)
        if (std::memcmp(&im(x, y)[c], &back(x, y)[c], sizeof(float)) != 0) ++differ;
  CHECK(differ == 0);  // bit for bit, -0 and the denormal included
  CHECK(back == im);

  // OpenEXR itself sees three FLOAT channels named R, G, B, the data window 0..w-1 × 0..h-1, and
  // the top row first (a pixel of row 0 read through OpenEXR's own frame buffer).
  {
    Imf::InputFile file(path.c_str());
    const Imf::ChannelList& ch = file.header().channels();
    int channels = 0;
    for (auto it = ch.begin(); it != ch.end(); ++it) {
      ++channels;
      CHECK(it.channel().type == Imf::FLOAT);
    }
    CHECK(channels == 3);
    CHECK(ch.findChannel("R") != nullptr);
    CHECK(ch.findChannel("G") != nullptr);
    CHECK(ch.findChannel("B") != nullptr);
    CHECK(file.header().dataWindow().min.x == 0);
    CHECK(file.header().dataWindow().max.x == w - 1);
    CHECK(file.header().dataWindow().max.y == h - 1);
    std::vector<float> red(std::size_t(w) * h);
    Imf::FrameBuffer fb;
    fb.insert("R", Imf::Slice(Imf::FLOAT, reinterpret_cast<char*>(red.data()), sizeof(float),
                              sizeof(float) * w));
    file.setFrameBuffer(fb);
    file.readPixels(0, h - 1);
    CHECK(red[0] == 18.387f);
    CHECK(red[std::size_t(2) * w + 5] == im(5, 2).r);
  }

  // Overwriting an existing file replaces it wholly, and leaves no temporary.
  hrad::Image small(2, 1, glm::vec3(7.0f));
  hrad::write_exr(small, path);
  CHECK(hrad::read_exr(path) == small);
  CHECK(files_in(dir) == 1);
}

TEST_CASE("EXR: failures name the path and leave nothing behind", "[image][exr]") {
  const fs::path dir = fresh_dir("exr_fail");
  const hrad::Image im(4, 3, glm::vec3(1.0f));

  // A directory that does not exist.
  const fs::path nowhere = dir / "missing" / "out.exr";
  CHECK_THROWS_AS(hrad::write_exr(im, nowhere), hrad::Error);
  CHECK_THROWS_WITH(hrad::write_exr(im, nowhere), Catch::Contains(nowhere.string()));
  CHECK_FALSE(fs::exists(dir / "missing"));
  CHECK(files_in(dir) == 0);

  // A target that is a directory: the complete temporary cannot be renamed over it; it is removed.
  const fs::path blocker = dir / "blocker.exr";
  fs::create_directory(blocker);
  CHECK_THROWS_WITH(hrad::write_exr(im, blocker), Catch::Contains(blocker.string()));
  CHECK(fs::is_directory(blocker));
  CHECK(files_in(dir) == 1);

  // An existing good file survives a failed write (an empty image) untouched.
  const fs::path good = dir / "good.exr";
  hrad::write_exr(im, good);
  const auto before = read_bytes(good);
  CHECK_THROWS_WITH(hrad::write_exr(hrad::Image(), good), Catch::Contains(good.string()));
  CHECK(read_bytes(good) == before);
  CHECK(files_in(dir) == 2);

  // Reading: a missing file and a file that is not EXR are InputErrors naming the path.
  CHECK_THROWS_AS(hrad::read_exr(dir / "none.exr"), hrad::InputError);
  CHECK_THROWS_WITH(hrad::read_exr(dir / "none.exr"),
                    Catch::Contains((dir / "none.exr").string()));
  const fs::path text = dir / "text.exr";
  std::ofstream(text) << "this is not an EXR file";
  CHECK_THROWS_AS(hrad::read_exr(text), hrad::InputError);
  CHECK_THROWS_WITH(hrad::read_exr(text), Catch::Contains(text.string()));
}

TEST_CASE("EXR: a stream that fails mid-write throws and does not terminate", "[image][exr]") {
  // write_exr's stream adapter over a std::ostream that fills up after `limit` bytes: the header
  // fits, the pixels do not. OpenEXR's OutputFile destructor then runs during unwinding and calls
  // tellp() on the failed stream (outside its own try block): it must not throw there.
  hrad::Image im(64, 64);
  std::uint32_t state = 1;
  for (glm::vec3& c : im.pixels()) {
    state = state * 1664525u + 1013904223u;
    c = glm::vec3(float(state >> 8) * 0x1p-24f);  // noise: ZIP cannot shrink it much
  }
  for (std::streamsize limit : {std::streamsize(0), std::streamsize(40), std::streamsize(2000)}) {
    FullDiskBuf buf(limit);
    std::ostream out(&buf);
    std::string what;
    try {
      hrad::detail::ExrOStream stream(out, "full.exr");
      Imf::Header header(im.width(), im.height());
      header.channels().insert("R", Imf::Channel(Imf::FLOAT));
      Imf::OutputFile file(stream, header);
      Imf::FrameBuffer fb;
      fb.insert("R", Imf::Slice(Imf::FLOAT, reinterpret_cast<char*>(im.data()),
                                sizeof(glm::vec3), sizeof(glm::vec3) * 64));
      file.setFrameBuffer(fb);
      file.writePixels(64);
    } catch (const std::exception& e) {
      what = e.what();
    }
    WARN("disk full after " << limit << " bytes: " << what);
    CHECK_FALSE(what.empty());
    CHECK_FALSE(out.good());
  }
}

TEST_CASE("PNG: sRGB encoding of known values at exposure 1, decoded by stb_image",
          "[image][png]") {
  const fs::path dir = fresh_dir("png");
  const fs::path path = dir / "known.png";
  // One row of linear values; each channel of a pixel differs so that the channel order is seen.
  const float values[] = {0.0f, 0.001f, 0.0031308f, 0.01f, 0.05f, 0.18f,  0.214f,
                          0.5f, 0.75f,  0.99f,      1.0f,  1.5f,  100.0f, -1.0f};
  const int n = int(std::size(values));
  hrad::Image im(n, 2);
  for (int x = 0; x < n; ++x) {
    im(x, 0) = glm::vec3(values[x]);
    im(x, 1) = {values[x], 0.0f, 1.0f};  // row 1: R the value, G black, B white
  }
  im(0, 0) = {std::numeric_limits<float>::quiet_NaN(), std::numeric_limits<float>::infinity(),
              0.0f};
  hrad::write_png(im, path, {.exposure = 1.0f});
  const Decoded d = decode_png(read_bytes(path));
  REQUIRE(d.w == n);
  REQUIRE(d.h == 2);
  CHECK(d.comp == 3);

  std::ostringstream table;
  for (int x = 0; x < n; ++x) {
    const int expected = x == 0 ? 0 : srgb_reference(values[x]);
    const int got = d.rgb[3 * std::size_t(x)];
    table << values[x] << "->" << got << " ";
    CHECK(got == expected);
    CHECK(int(d.rgb[3 * std::size_t(n + x)]) == expected);  // row 1, R
    CHECK(int(d.rgb[3 * std::size_t(n + x) + 1]) == 0);     // row 1, G
    CHECK(int(d.rgb[3 * std::size_t(n + x) + 2]) == 255);   // row 1, B
  }
  WARN("linear -> sRGB 8 bit at exposure 1, clip: " << table.str());
  // The well-known values: linear 0.5 is sRGB 188 (0.7354·255 = 187.5), 0.18 (mid grey) 118, and
  // NaN → 0, +inf → 255.
  CHECK(int(d.rgb[3 * 7]) == 188);
  CHECK(int(d.rgb[3 * 5]) == 118);
  CHECK(int(d.rgb[0]) == 0);
  CHECK(int(d.rgb[1]) == 255);
  CHECK(hrad::srgb_encode8(0.5f) == 188);
  CHECK(hrad::srgb_encode8(1.0f) == 255);
  CHECK(hrad::srgb_encode8(0.0f) == 0);
}

TEST_CASE("PNG: tone mapping is monotonic, and auto exposure maps the 99th percentile to white",
          "[image][png]") {
  // A ramp over eight decades: luminance strictly increasing along the row.
  const int n = 400;
  hrad::Image ramp(n, 1);
  for (int x = 0; x < n; ++x) ramp(x, 0) = glm::vec3(std::pow(10.0f, -4.0f + 8.0f * float(x) / n));
  for (auto curve : {hrad::ToneMap::Curve::clip, hrad::ToneMap::Curve::reinhard}) {
    for (float exposure : {0.01f, 1.0f, 100.0f}) {
      const auto rgb = hrad::tone_map_srgb8(ramp, {.exposure = exposure, .curve = curve});
      int decreasing = 0, distinct = 1;
      for (int x = 1; x < n; ++x) {
        if (rgb[3 * x] < rgb[3 * (x - 1)]) ++decreasing;
        if (rgb[3 * x] != rgb[3 * (x - 1)]) ++distinct;
      }
      WARN((curve == hrad::ToneMap::Curve::clip ? "clip" : "reinhard")
           << " exposure " << exposure << ": " << decreasing << " decreasing steps, " << distinct
           << " distinct levels, first " << int(rgb[0]) << ", last " << int(rgb[3 * (n - 1)]));
      CHECK(decreasing == 0);
      CHECK(distinct > 50);
    }
  }
  // Reinhard rolls off instead of clipping: the exposed value 1 becomes 0.5 (sRGB 188), +inf 1.
  CHECK(hrad::tone_curve(1.0f, hrad::ToneMap::Curve::reinhard) == 0.5f);
  CHECK(hrad::tone_curve(std::numeric_limits<float>::infinity(),
                         hrad::ToneMap::Curve::reinhard) == 1.0f);

  // Auto exposure: 1000 lit grey pixels of luminance 1, 2, ..., 1000 and 500 black ones (ignored).
  // The nearest-rank 99th percentile of the lit ones is the 990th smallest: 990.
  hrad::Image im(50, 30);
  for (int i = 0; i < 1000; ++i) im(i % 50, i / 50) = glm::vec3(float(1000 - i));
  const float e = hrad::auto_exposure(im);
  WARN("auto exposure " << e << ", 1 / 990 = " << 1.0f / 990.0f);
  CHECK(e == Approx(1.0 / 990.0).epsilon(1e-6));
  const auto rgb = hrad::tone_map_srgb8(im);  // the default ToneMap: automatic, clip
  auto at = [&](int value) { return int(rgb[3 * std::size_t(1000 - value)]); };
  CHECK(at(990) == 255);
  CHECK(at(1000) == 255);
  CHECK(at(495) == 188);                            // half the percentile: linear 0.5
  CHECK(at(989) == srgb_reference(989.0 / 990.0));  // 254
  CHECK(int(rgb[3 * 1000]) == 0);                   // a black pixel
  // A coloured image: luminance is Rec. 709's, so pure green (0.7152) at the percentile maps to
  // exposure 1 / 0.7152.
  hrad::Image green(10, 10, glm::vec3(0.0f, 1.0f, 0.0f));
  CHECK(hrad::auto_exposure(green) == Approx(1.0 / 0.7152).epsilon(1e-6));
  // Nothing lit: exposure 1.
  CHECK(hrad::auto_exposure(hrad::Image(4, 4)) == 1.0f);
}

TEST_CASE("PNG: atomic write, and failures name the path and leave nothing", "[image][png]") {
  const fs::path dir = fresh_dir("png_fail");
  const hrad::Image im(5, 4, glm::vec3(0.25f));
  const fs::path good = dir / "good.png";
  hrad::write_png(im, good);
  const auto first = read_bytes(good);
  CHECK(decode_png(first).w == 5);
  // Replaced wholly by a new image, no temporary left.
  hrad::write_png(hrad::Image(3, 3, glm::vec3(1.0f)), good);
  const Decoded d = decode_png(read_bytes(good));
  CHECK(d.w == 3);
  CHECK(int(d.rgb[0]) == 255);
  CHECK(files_in(dir) == 1);

  const fs::path nowhere = dir / "missing" / "out.png";
  CHECK_THROWS_AS(hrad::write_png(im, nowhere), hrad::Error);
  CHECK_THROWS_WITH(hrad::write_png(im, nowhere), Catch::Contains(nowhere.string()));
  CHECK_FALSE(fs::exists(dir / "missing"));
  // An empty image: an Error naming the path, the existing file untouched.
  const auto before = read_bytes(good);
  CHECK_THROWS_WITH(hrad::write_png(hrad::Image(), good), Catch::Contains(good.string()));
  CHECK(read_bytes(good) == before);
  CHECK(files_in(dir) == 1);
}
