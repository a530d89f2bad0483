// Fuzz target: the checkpoint reader, on the path `wetdem run --resume` takes. See
// fuzz_targets.hpp.
#include <zlib.h>

#include <cstring>
#include <string>

#include "fuzz/fuzz_targets.hpp"
#include "wetdem/case/config.hpp"
#include "wetdem/core/error.hpp"
#include "wetdem/io/checkpoint.hpp"
#include "wetdem/scene/setup.hpp"

namespace wetdem::fuzz {

namespace {

constexpr std::size_t header_size = 8 + 4 + 8 + 4;

void resume_from(const std::string& bytes) {
  std::string text;
  try {
    text = checkpoint_case_text(bytes, "fuzz.bin");
  } catch (const RunError&) {
    return;
  }
  Config config;
  try {
    config = Config::from_string(text, "fuzz.bin");
  } catch (const InputError&) {
    return;
  }
  if (config.get_string("particles.source") == "file") return;  // reads a file named in the case
  System s;
  try {
    s.model = build_model(config);
  } catch (const InputError&) {
    return;
  }
  CheckpointMeta meta;
  try {
    decode_checkpoint(bytes, "fuzz.bin", s, meta);
    s.restore();
  } catch (const RunError&) {
    return;
  }
  // an accepted state must run, or stop with a RunError (blow-up)
  try {
    for (int k = 0; k < 3; ++k) s.advance();
    (void)s.diagnostics();
  } catch (const RunError&) {
  }
}

}  // namespace

int checkpoint(const std::uint8_t* data, std::size_t size) {
  std::string bytes(reinterpret_cast<const char*>(data), size);
  resume_from(bytes);
  if (bytes.size() >= header_size && std::memcmp(bytes.data(), "WETDEMCP", 8) == 0) {
    // the same bytes with a header that matches them: mutations reach the payload
    const std::uint64_t payload = bytes.size() - header_size;
    uLong c = crc32(0L, Z_NULL, 0);
    c = crc32(c, reinterpret_cast<const Bytef*>(bytes.data() + header_size),
              static_cast<uInt>(payload));
    const auto sum = static_cast<std::uint32_t>(c);
    std::memcpy(bytes.data() + 12, &payload, 8);
    std::memcpy(bytes.data() + 20, &sum, 4);
    resume_from(bytes);
  }
  return 0;
}

}  // namespace wetdem::fuzz

#ifdef WETDEM_LIBFUZZER
extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  return wetdem::fuzz::checkpoint(data, size);
}
#endif
