// Prints firmware/protocol/golden_vectors.txt, or with --seeds DIR writes each vector (and all of
// them as one stream) as a binary fuzz seed. Run when the protocol changes (a new minor version
// appends lines; existing lines never change within a major version):
//   build/bin/make_golden_vectors > firmware/protocol/golden_vectors.txt
//   build/bin/make_golden_vectors --seeds tests/fuzz/seeds/decoder
#include <cstdio>
#include <cstring>

#include "golden.hpp"

using namespace compass::protocol::testing;

static int write_seeds(const std::string& dir) {
  std::vector<GoldenVector> all;
  for (const auto& s : sample_messages()) all.push_back({s.name, "ok", encode(s.message)});
  for (const auto& g : hand_built_vectors()) all.push_back(g);
  std::vector<std::uint8_t> stream;
  for (const auto& g : all) {
    stream.insert(stream.end(), g.wire.begin(), g.wire.end());
    const std::string path = dir + "/" + g.name + ".bin";
    FILE* f = std::fopen(path.c_str(), "wb");
    if (!f || std::fwrite(g.wire.data(), 1, g.wire.size(), f) != g.wire.size()) {
      std::fprintf(stderr, "make_golden_vectors: cannot write %s\n", path.c_str());
      return 2;
    }
    std::fclose(f);
  }
  const std::string path = dir + "/ALL_STREAM.bin";
  FILE* f = std::fopen(path.c_str(), "wb");
  if (!f || std::fwrite(stream.data(), 1, stream.size(), f) != stream.size()) return 2;
  std::fclose(f);
  return 0;
}

int main(int argc, char** argv) {
  if (argc == 3 && std::strcmp(argv[1], "--seeds") == 0) return write_seeds(argv[2]);
  if (argc != 1) {
    std::fprintf(stderr, "usage: make_golden_vectors [--seeds DIR]\n");
    return 64;
  }
  std::printf("# compassd protocol 1.1 golden vectors (PROTOCOL.md section 7).\n");
  std::printf("# <name> <expect> <wire bytes in hex: 0x00, COBS(header, payload, CRC-32C), 0x00>\n");
  std::printf("# expect: ok = decodes to the message of tests/protocol/sample_messages.hpp of that name;\n");
  std::printf("# otherwise the decoder counter the frame must raise (and no message).\n");
  for (const auto& s : sample_messages()) std::printf("%s ok %s\n", s.name.c_str(), to_hex(encode(s.message)).c_str());
  for (const auto& g : hand_built_vectors())
    std::printf("%s %s %s\n", g.name.c_str(), g.expect.c_str(), to_hex(g.wire).c_str());
  return 0;
}
