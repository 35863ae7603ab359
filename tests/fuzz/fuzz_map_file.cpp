// libFuzzer target: readMap (the binary map file, versions 1 and 2). Only
// InputError may escape, and a v2 map that reads must write back to exactly
// the bytes read (so writer and reader agree on what is valid, and nothing is
// lost); a v1 map writes as v2, which must read back and write the same.
#include <sstream>
#include <string>

#include "fuzz_common.h"
#include "maps/map_file.h"
#include "maps/map_file_format.h"

namespace {

void readAndRewrite(const std::string& bytes) {
  facet::fuzz::expectOnlyInputError([&] {
    std::istringstream in(bytes);
    const facet::recognition::Map map = facet::maps::readMap(in, "fuzz-input");
    std::ostringstream out;
    facet::maps::writeMap(map, out, "rewrite");  // an InputError here lacks "fuzz-input": a trap
    if (bytes[8] == 1) {  // read, so the header is there: v1 is upgraded on writing
      std::istringstream again(out.str());
      std::ostringstream out2;
      facet::maps::writeMap(facet::maps::readMap(again, "rewrite"), out2, "rewrite");
      if (out2.str() != out.str()) __builtin_trap();
    } else if (out.str() != bytes) {
      __builtin_trap();
    }
  });
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string raw(reinterpret_cast<const char*>(data), size);
  readAndRewrite(raw);
  // Nearly every mutation breaks the checksum, which stops the reader before
  // the payload parser. Also read the input with its header's length and CRC
  // made to match, so the fuzzer explores the parser and the value checks.
  namespace format = facet::maps::format;
  if (size >= format::kHeaderBytes) {
    std::string sealed = raw;
    const uint64_t length = size - format::kHeaderBytes;
    const uint32_t crc = format::crc32(sealed.data() + format::kHeaderBytes, length);
    for (int i = 0; i < 8; ++i) sealed[12 + i] = char((length >> (8 * i)) & 0xFF);
    for (int i = 0; i < 4; ++i) sealed[20 + i] = char((crc >> (8 * i)) & 0xFF);
    if (sealed != raw) readAndRewrite(sealed);
  }
  return 0;
}
