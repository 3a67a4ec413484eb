// gltf_guard.hpp: the file itself (missing, a directory, unreadable, empty, the GLB header and
// chunks), its JSON (malformed, nested too deep, integer fields tinygltf would truncate), uris
// naming what is not a regular file, images that do not decode or claim too many texels, input on
// which tinygltf 2.7 throws, and tinygltf's messages made one line and short enough to read
// while still naming the file they are about.
#include <catch2/catch.hpp>

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <chrono>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <future>
#include <map>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "hrad/io/gltf.hpp"
#include "hrad/io/gltf_guard.hpp"

#include "gltf_doc.hpp"

using namespace gltf_test;

TEST_CASE("broken files: the file itself", "[gltf][guard][errors]") {
  const Doc good = quad_doc();
  SECTION("missing file") {
    const fs::path p = out_dir() / "does_not_exist.gltf";
    fs::remove(p);
    check_error(p, {"no such file"});
  }
  SECTION("wrong extension") {
    const fs::path g = good.save("wrong_ext");
    const fs::path p = out_dir() / "wrong_ext.obj";
    fs::copy_file(g, p, fs::copy_options::overwrite_existing);
    check_error(p, {"unknown file extension '.obj'"});
  }
  SECTION("a directory") {
    const fs::path p = out_dir() / "a_directory.gltf";
    fs::create_directories(p);
    check_error(p, {"is a directory"});
  }
  SECTION("an empty file") {
    const fs::path p = out_dir() / "empty.glb";
    write_bytes(p, {});
    check_error(p, {"empty"});
  }
  SECTION("unreadable file") {
    const fs::path p = good.save("unreadable");
    fs::permissions(p, fs::perms::none);
    if (std::ifstream(p).good()) {
      WARN("running with permission to read a mode-000 file (root?): skipped");
    } else {
      check_error(p, {"cannot be opened"});
    }
    fs::permissions(p, fs::perms::owner_read | fs::perms::owner_write);
  }
  SECTION("truncated .glb") {
    std::vector<unsigned char> b = good.glb_bytes();
    b.resize(b.size() / 2);
    const fs::path p = out_dir() / "truncated.glb";
    write_bytes(p, b);
    check_error(p, {"truncated"});
  }
  SECTION(".glb shorter than its header") {
    const fs::path p = out_dir() / "tiny.glb";
    write_bytes(p, {'g', 'l', 'T', 'F', 2, 0});
    check_error(p, {"truncated", "12-byte GLB header"});
  }
  SECTION(".glb with the wrong magic") {
    std::vector<unsigned char> b = good.glb_bytes();
    b[3] = 'X';
    const fs::path p = out_dir() / "magic.glb";
    write_bytes(p, b);
    check_error(p, {"wrong magic"});
  }
  SECTION(".glb of the wrong version") {
    std::vector<unsigned char> b = good.glb_bytes();
    b[4] = 1;
    const fs::path p = out_dir() / "version.glb";
    write_bytes(p, b);
    check_error(p, {"GLB container version 1", "only version 2"});
  }
  SECTION("a .glb whose JSON chunk is cut") {
    std::vector<unsigned char> b = good.glb_bytes();
    b[12] = 0xff;  // the JSON chunk's length, now past the file
    b[13] = 0xff;
    const fs::path p = out_dir() / "json_chunk.glb";
    write_bytes(p, b);
    check_error(p, {"truncated", "JSON chunk declares 65535 bytes but only"});
  }
  SECTION("a .glb whose first chunk is not JSON") {
    std::vector<unsigned char> b = good.glb_bytes();
    b[16] = 'X';
    const fs::path p = out_dir() / "chunk_type.glb";
    write_bytes(p, b);
    check_error(p, {"first GLB chunk is not JSON"});
  }
  SECTION("not JSON") {
    const fs::path p = out_dir() / "not_json.gltf";
    write_bytes(p, {'{', '"', 'a', 's', 's', 'e', 't', '"', ':'});
    check_error(p, {"its JSON is malformed", "line 1, column 10"});
  }
  SECTION("JSON nested 20,000 deep (tinygltf's recursive parser would overflow its stack)") {
    const std::string deep = "{\"asset\":{\"version\":\"2.0\"},\"extras\":" +
                             std::string(20000, '[') + std::string(20000, ']') + "}";
    const fs::path p = out_dir() / "deep.gltf";
    write_bytes(p, std::vector<unsigned char>(deep.begin(), deep.end()));
    check_error(p, {"nested more than 64 levels deep"});
  }
  SECTION("glTF 1.0") {
    Doc d = quad_doc();
    d.j["asset"]["version"] = "1.0";
    check_error(d.save("version_1"), {"asset.version is '1.0'", "2.x"});
  }
  SECTION("an unknown required extension") {
    Doc d = quad_doc();
    // json::array: a braced pair of strings would make an object
    d.j["extensionsUsed"] = json::array({"KHR_materials_emissive_strength", "EXT_made_up"});
    d.j["extensionsRequired"] = json::array({"KHR_materials_emissive_strength", "EXT_made_up"});
    check_error(d.save("required_ext"), {"requires extension 'EXT_made_up'", "not support"});
  }
  SECTION("a data-URI buffer shorter than its byteLength: tinygltf's message, shortened") {
    Doc d = quad_doc();
    d.bin.resize(d.bin.size() + 3000);  // a buffer of some size, as real ones are
    const fs::path p = d.save("uri_length");
    std::ifstream in(p);
    json j = json::parse(in);
    in.close();
    j["buffers"][0]["byteLength"] = d.bin.size() + 4;
    const std::string text = j.dump();
    write_bytes(p, {text.begin(), text.end()});
    try {
      (void)hrad::load_gltf(p);
      FAIL("no error");
    } catch (const hrad::InputError& e) {
      const std::string msg = e.what();
      INFO(msg);
      CHECK_THAT(msg, Contains("uri_length.gltf") && Contains("Failed to decode 'uri'") &&
                          Contains("characters)"));
      CHECK(msg.size() < 400);  // not the whole base64 text
    }
  }
  SECTION("a buffer uri naming a FIFO is refused, not waited on") {
    // tinygltf's own FileExists fopen()s the path, which blocks until a writer opens the FIFO.
    const fs::path fifo = out_dir() / "fifo.bin";
    fs::remove(fifo);
    REQUIRE(::mkfifo(fifo.c_str(), 0600) == 0);
    const fs::path p = good.save("fifo_uri");
    std::ifstream in(p);
    json j = json::parse(in);
    in.close();
    j["buffers"][0]["uri"] = "fifo.bin";
    const std::string text = j.dump();
    write_bytes(p, {text.begin(), text.end()});
    // Loaded on another thread, so that a loader stuck on the FIFO fails the test instead of
    // hanging it; Catch's assertions stay on this thread.
    auto load = std::async(std::launch::async, [&]() -> std::string {
      try {
        (void)hrad::load_gltf(p);
      } catch (const hrad::InputError& e) {
        return e.what();
      }
      return "no error";
    });
    const bool done = load.wait_for(std::chrono::seconds(20)) == std::future_status::ready;
    // Unblock a stuck loader: a writer that closes at once gives each of its opens end-of-file
    // (tinygltf opens the path twice, in FileExists and in ReadWholeFile).
    while (!done && load.wait_for(std::chrono::milliseconds(50)) != std::future_status::ready) {
      const int fd = ::open(fifo.c_str(), O_WRONLY | O_NONBLOCK);
      if (fd >= 0) ::close(fd);
    }
    const std::string msg = load.get();
    fs::remove(fifo);
    INFO("message: " << msg);
    REQUIRE(done);  // false: load_gltf was still waiting on the FIFO after 20 s
    CHECK_THAT(msg, Contains("fifo_uri.gltf") && Contains("fifo.bin") &&
                        Contains("is not a regular file (a device, pipe or socket)"));
  }
  SECTION("an external .bin that is missing") {
    const fs::path p = good.save("no_bin", Buffers::side_file);
    fs::remove(out_dir() / "no_bin.bin");
    check_error(p, {"tinygltf could not load it", "no_bin.bin"});
  }
}

TEST_CASE("broken files: integer fields tinygltf would truncate are refused",
          "[gltf][guard][errors]") {
  Doc d = quad_doc();
  d.j["accessors"][0]["byteOffset"] = -4;
  check_error(d.save("negative_offset"),
              {"accessors[0].byteOffset is -4", "whole number from 0 to 4294967295"});
  Doc e = quad_doc();
  e.j["nodes"][0]["mesh"] = 1099511627776LL;  // 2^40, read by tinygltf as mesh 0
  check_error(e.save("huge_mesh_index"), {"nodes[0].mesh is 1099511627776"});
  Doc f = quad_doc();
  f.j["meshes"][0]["primitives"][0]["attributes"]["POSITION"] = 0.5;
  check_error(f.save("fractional_index"), {"attributes.POSITION is 0.5"});
  Doc g = quad_doc();
  g.j["accessors"][0]["bufferView"] = -2;  // not -1, which would mean "all zeros"
  check_error(g.save("bufferview_minus_2"), {"accessors[0].bufferView is -2"});
}

TEST_CASE("broken files: images", "[gltf][guard][errors]") {
  SECTION("a texture image that does not decode") {
    Doc d = quad_doc();
    const std::string junk = "this is not a PNG at all";
    const int t = d.png_data_uri_texture({junk.begin(), junk.end()}, "junk");
    d.material({{"name", "m"},
                {"pbrMetallicRoughness", {{"baseColorTexture", {{"index", t}}}}}});
    d.j["meshes"][0]["primitives"][0]["material"] = 0;
    check_error(d.save("bad_png"), {"material 0 ('m') baseColorTexture", "image 0 ('junk')",
                                    "did not decode"});
  }
  SECTION("an image that claims too many texels is refused before it is decoded") {
    // A 1×1 PNG whose header says 16000 × 16000 (the width and height at bytes 16-23 of the IHDR
    // chunk; its CRC is not rechecked by stb's header reader).
    std::vector<unsigned char> bytes = png(1, 1, 3, {10, 20, 30});
    for (int k : {16, 20}) {
      bytes[std::size_t(k) + 2] = 0x3e;  // 16000 = 0x00003e80, big-endian
      bytes[std::size_t(k) + 3] = 0x80;
    }
    Doc d = quad_doc();
    const int t = d.png_data_uri_texture(bytes, "huge");
    d.material({{"name", "m"},
                {"pbrMetallicRoughness", {{"baseColorTexture", {{"index", t}}}}}});
    d.j["meshes"][0]["primitives"][0]["material"] = 0;
    check_error(d.save("huge_png"), {"image 0 ('huge')", "16000×16000 texels", "more than the"});
  }
  SECTION("an unused texture image that does not decode is not an error") {
    Doc d = quad_doc();
    const std::string junk = "this is not a PNG at all";
    d.png_data_uri_texture({junk.begin(), junk.end()}, "junk");
    CHECK_NOTHROW(hrad::load_gltf(d.save("bad_png_unused")));
  }
  SECTION("a texture image file that is missing") {
    Doc d = quad_doc();
    const int t = d.texture_of_image({{"uri", "nowhere.png"}});
    d.material({{"emissiveFactor", {1, 1, 1}}, {"emissiveTexture", {{"index", t}}}});
    d.j["meshes"][0]["primitives"][0]["material"] = 0;
    check_error(d.save("missing_png"), {"material 0 emissiveTexture", "image 0 (uri 'nowhere.png')",
                                        "was not loaded"});
  }
  SECTION("an image bufferView past the end of its buffer (tinygltf would read out of bounds)") {
    Doc d = quad_doc();
    const std::vector<unsigned char> px(12, 128);
    const int t = d.png_view_texture(png(2, 2, 3, px), "in view");
    d.j["bufferViews"].back()["byteLength"] = d.bin.size() * 4;
    d.material({{"pbrMetallicRoughness", {{"baseColorTexture", {{"index", t}}}}}});
    d.j["meshes"][0]["primitives"][0]["material"] = 0;
    check_error(d.save_glb("image_view"),
                {"image 0 ('in view')", "reaches past the end of buffer 0"});
  }
}

TEST_CASE("broken files: a GLB whose embedded buffer is empty", "[gltf][guard][errors]") {
  // tinygltf 2.7 throws std::out_of_range here (it copies to &data.at(0) of an empty vector).
  Doc d = quad_doc();
  Doc e = d;
  e.j["buffers"] = json::array({{{"byteLength", 0}}});
  // Rebuild the JSON chunk by hand with byteLength 0 but keep the BIN chunk.
  std::string text = e.j.dump();
  while (text.size() % 4 != 0) text += ' ';
  std::vector<unsigned char> body = d.bin;
  while (body.size() % 4 != 0) body.push_back(0);
  std::vector<unsigned char> out = {'g', 'l', 'T', 'F'};
  auto u32 = [&](std::uint32_t v) {
    for (int i = 0; i < 4; ++i) out.push_back(static_cast<unsigned char>(v >> (8 * i)));
  };
  u32(2);
  u32(std::uint32_t(28 + text.size() + body.size()));
  u32(std::uint32_t(text.size()));
  u32(0x4E4F534A);
  out.insert(out.end(), text.begin(), text.end());
  u32(std::uint32_t(body.size()));
  u32(0x004E4942);
  out.insert(out.end(), body.begin(), body.end());
  const fs::path p = out_dir() / "empty_bin_buffer.glb";
  write_bytes(p, out);
  check_error(p, {"tinygltf"});
}

TEST_CASE("one_line: one line, control characters written out, long words shortened",
          "[gltf][guard]") {
  using hrad::gltf::one_line;
  CHECK(one_line("first\nsecond\r\nthird\n") == "first; second; third");
  CHECK(one_line(std::string("File not found : a\0b", 20)) == "File not found : a\\x00b");

  SECTION("a data URI keeps its head, which says what it is") {
    const std::string uri = "data:application/octet-stream;base64," + std::string(3000, 'A');
    const std::string s = one_line("Failed to decode 'uri' : " + uri + " in Buffer");
    INFO(s);
    CHECK(s == "Failed to decode 'uri' : " + uri.substr(0, 60) + "...(" +
                   std::to_string(uri.size()) + " characters) in Buffer");
  }
  SECTION("a path is kept whole, however deep, up to PATH_MAX") {
    std::string path;
    while (path.size() < 4000) path += "/a_directory_of_a_deep_checkout";
    path += "/buffer.bin";
    const std::string s = one_line("File read error : " + path + " : is empty\n");
    CHECK(s == "File read error : " + path + " : is empty");
  }
  SECTION("a longer word keeps its first 60 and its last 256 characters") {
    std::string word;
    for (int k = 0; word.size() < 10000; ++k) word += std::to_string(k) + "/";
    word += std::string(250, 'n') + ".bin";
    const std::string s = one_line("File read error : " + word + " : is empty");
    INFO(s);
    CHECK(s == "File read error : " + word.substr(0, 60) + "...(" + std::to_string(word.size()) +
                   " characters)..." + word.substr(word.size() - 256) + " : is empty");
  }
  SECTION("cuts fall between UTF-8 characters") {
    std::string word;
    while (word.size() < 6000) word += "\xc3\xa9";  // é, two bytes
    const std::string s = one_line("x" + word);
    const std::string mark = "...(" + std::to_string(word.size() + 1) + " characters)...";
    const std::size_t at = s.find(mark);
    REQUIRE(at != std::string::npos);
    CHECK(at % 2 == 1);                              // "x" and whole é's before the cut
    CHECK((s.size() - at - mark.size()) % 2 == 0);   // whole é's after it
    CHECK(s.substr(s.size() - 2) == "\xc3\xa9");
  }
}

TEST_CASE("broken files in a directory over 200 characters deep: messages keep the end of "
          "the path", "[gltf][guard][errors]") {
  // tinygltf names the file it could not read by its directory joined to the uri. The path of a
  // checkout five directories deeper than usual made that word long enough to be cut, and the
  // cut kept its beginning: the message lost the file's name and "dev/zero".
  fs::path dir = out_dir() / "deep";
  for (int k = 0; k < 4; ++k)
    dir /= "a_directory_name_of_about_sixty_characters_as_in_a_checkout_" + std::to_string(k);
  fs::create_directories(dir);
  REQUIRE(dir.string().size() > 200);

  // The stored bad files, with the fragment tests/data/bad/expected.txt gives for each.
  const fs::path bad = fs::path(HRAD_TEST_DATA_DIR) / "bad";
  std::ifstream expected(bad / "expected.txt");
  std::map<std::string, std::string> fragment;
  for (std::string line; std::getline(expected, line);) {
    const std::size_t bar = line.find(" | ");
    if (line.empty() || line[0] == '#' || bar == std::string::npos) continue;
    fragment[line.substr(0, bar)] = line.substr(bar + 3);
  }
  for (const char* name : {"buffer_uri_dev_zero.gltf", "buffer_uri_directory.gltf"}) {
    DYNAMIC_SECTION(name) {
      REQUIRE(fragment.count(name) == 1);
      const fs::path p = dir / name;
      fs::copy_file(bad / name, p, fs::copy_options::overwrite_existing);
      check_error(p, {fragment[name].c_str()});
    }
  }
  SECTION("a side buffer that is empty: the message names it") {
    const Doc good = quad_doc();
    const fs::path p = good.save("empty_side_buffer", Buffers::side_file);
    fs::copy_file(p, dir / p.filename(), fs::copy_options::overwrite_existing);
    write_bytes(dir / "empty_side_buffer.bin", {});
    check_error(dir / p.filename(), {"empty_side_buffer.bin : is empty"});
  }
}
