// OpenEXR output and input of an hrad::Image: linear 32-bit float RGB, never tone-mapped
// (docs/design.md, "Radiometry": images store radiance B/π, scene-referred).
#pragma once

#include <cstdint>
#include <exception>
#include <filesystem>
#include <initializer_list>
#include <ios>
#include <limits>
#include <ostream>
#include <string>

#include <OpenEXR/ImfChannelList.h>
#include <OpenEXR/ImfCompression.h>
#include <OpenEXR/ImfFrameBuffer.h>
#include <OpenEXR/ImfHeader.h>
#include <OpenEXR/ImfIO.h>
#include <OpenEXR/ImfInputFile.h>
#include <OpenEXR/ImfOutputFile.h>
#include <OpenEXR/IexBaseExc.h>

#include "hrad/core/error.hpp"
#include "hrad/core/image.hpp"
#include "hrad/io/output_file.hpp"

namespace hrad {

namespace detail {

/// OpenEXR's output stream over a std::ostream (write_output's temporary file, or its buffer in
/// memory for a pipe).
/// OpenEXR seeks back to fill in its table of line offsets, which a file stream allows. A failed
/// write or seek throws Iex::IoExc, the exception OpenEXR's own streams throw and its code
/// expects. tellp() never throws: OpenEXR's OutputFile destructor, which writes that table, calls
/// it outside its try block, also while unwinding from an earlier failed write, where a throw
/// would terminate the program; on a failed stream it returns 0, and the stream stays failed for
/// write_output to report.
class ExrOStream final : public Imf::OStream {
 public:
  ExrOStream(std::ostream& out, const std::string& name) : Imf::OStream(name.c_str()), out_(out) {}

  void write(const char c[], int n) override {
    out_.write(c, n);
    if (!out_) throw Iex::IoExc("write failed (disk full?)");
  }
  std::uint64_t tellp() override {
    const std::streamoff pos = out_.tellp();  // −1 on a failed stream
    return pos < 0 ? 0 : static_cast<std::uint64_t>(pos);
  }
  void seekp(std::uint64_t pos) override {
    out_.seekp(static_cast<std::streamoff>(pos));
    if (!out_) throw Iex::IoExc("seek failed");
  }

 private:
  std::ostream& out_;
};

}  // namespace detail

/// Writes `image` to `path` as an OpenEXR scan-line file: channels R, G, B of 32-bit float
/// (values kept exactly, HDR and negative ones included; nothing is clamped or tone-mapped),
/// lossless ZIP compression, data window [0, width−1] × [0, height−1], row 0 at the top.
///
/// Written by write_output: a file goes to a temporary beside `path`, renamed over it only when
/// complete, so an interrupted or failed write leaves `path` as it was and no temporary behind; a
/// device, pipe or descriptor (/dev/stdout) is written through. Throws hrad::Error naming `path` when the image is empty or the file
/// cannot be written. Thread-safe for distinct paths.
inline void write_exr(const Image& image, const std::filesystem::path& path) {
  if (image.empty())
    throw Error(path.string() + ": cannot write an empty (" + std::to_string(image.width()) +
                " x " + std::to_string(image.height()) + ") image as EXR");
  if (std::size_t(image.width()) > std::numeric_limits<std::size_t>::max() / sizeof(glm::vec3))
    throw Error(path.string() + ": image too wide for EXR");
  try {
    write_output(
        path,
        [&](std::ostream& out) {
          Imf::Header header(image.width(), image.height());
          header.compression() = Imf::ZIP_COMPRESSION;
          for (const char* c : {"R", "G", "B"})
            header.channels().insert(c, Imf::Channel(Imf::FLOAT));
          // OpenEXR takes a mutable base pointer for input and output alike; it only reads here.
          char* base = const_cast<char*>(reinterpret_cast<const char*>(image.data()));
          const std::size_t xs = sizeof(glm::vec3), ys = xs * std::size_t(image.width());
          Imf::FrameBuffer fb;
          fb.insert("R", Imf::Slice(Imf::FLOAT, base, xs, ys));
          fb.insert("G", Imf::Slice(Imf::FLOAT, base + sizeof(float), xs, ys));
          fb.insert("B", Imf::Slice(Imf::FLOAT, base + 2 * sizeof(float), xs, ys));
          detail::ExrOStream stream(out, path.string());
          Imf::OutputFile file(stream, header);
          file.setFrameBuffer(fb);
          file.writePixels(image.height());
        },
        std::ios::binary);
  } catch (const Error&) {
    throw;
  } catch (const std::exception& e) {
    throw Error(path.string() + ": cannot write EXR: " + e.what());
  }
}

/// Reads an OpenEXR file's R, G and B channels (of any pixel type, converted to float; a channel
/// the file lacks reads as 0) into an Image of its data window's size, row 0 at the window's top.
/// For tests and round trips: layers, views, deep and multi-part files beyond the first part are
/// not handled. Throws hrad::InputError naming `path` when the file is missing, is not a valid EXR
/// or has none of R, G, B.
inline Image read_exr(const std::filesystem::path& path) {
  try {
    Imf::InputFile file(path.string().c_str());
    const Imath::Box2i dw = file.header().dataWindow();
    const std::int64_t w = std::int64_t(dw.max.x) - dw.min.x + 1;
    const std::int64_t h = std::int64_t(dw.max.y) - dw.min.y + 1;
    if (w <= 0 || h <= 0 || w > std::numeric_limits<int>::max() ||
        h > std::numeric_limits<int>::max())
      throw InputError(path.string(), "EXR data window is " + std::to_string(w) + " x " +
                                          std::to_string(h) + " pixels");
    const Imf::ChannelList& channels = file.header().channels();
    if (!channels.findChannel("R") && !channels.findChannel("G") && !channels.findChannel("B"))
      throw InputError(path.string(), "EXR file has no R, G or B channel");
    Image image(static_cast<int>(w), static_cast<int>(h));
    const std::size_t xs = sizeof(glm::vec3), ys = xs * std::size_t(w);
    char* base = reinterpret_cast<char*>(image.data());
    Imf::FrameBuffer fb;
    fb.insert("R", Imf::Slice::Make(Imf::FLOAT, base, dw, xs, ys));
    fb.insert("G", Imf::Slice::Make(Imf::FLOAT, base + sizeof(float), dw, xs, ys));
    fb.insert("B", Imf::Slice::Make(Imf::FLOAT, base + 2 * sizeof(float), dw, xs, ys));
    file.setFrameBuffer(fb);
    file.readPixels(dw.min.y, dw.max.y);
    return image;
  } catch (const Error&) {
    throw;
  } catch (const std::exception& e) {
    throw InputError(path.string(), std::string("cannot read EXR: ") + e.what());
  }
}

}  // namespace hrad
