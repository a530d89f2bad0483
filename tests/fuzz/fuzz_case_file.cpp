// Fuzz target: the case-file reader (TOML -> Config). See fuzz_targets.hpp.
#include <sstream>
#include <string>

#include "fuzz/fuzz_targets.hpp"
#include "wetdem/case/config.hpp"
#include "wetdem/core/error.hpp"
#include "wetdem/scene/setup.hpp"

namespace wetdem::fuzz {

int case_file(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  Config c;
  try {
    c = Config::from_string(text, "fuzz.toml");
  } catch (const InputError&) {
    return 0;
  }
  std::istringstream lines(text);
  std::string line;
  while (std::getline(lines, line)) {
    if (line.rfind("#set ", 0) != 0) continue;
    try {
      c.set(line.substr(5));
    } catch (const InputError&) {
    }
  }
  (void)c.to_string(true);
  const std::string once = c.to_string(false);
  Config again;
  try {
    again = Config::from_string(once, "fuzz.toml (written back)");
  } catch (const InputError& e) {
    throw FuzzFailure(std::string("an accepted case does not read back: ") + e.what() + "\n" +
                      once);
  }
  if (again.to_string(false) != once)
    throw FuzzFailure("an accepted case reads back different:\n" + once + "\n---\n" +
                      again.to_string(false));
  // the particle list of a "file" case is another reader (fuzz_particle_csv)
  if (c.get_string("particles.source") != "file") {
    try {
      (void)build_model(c);
    } catch (const InputError&) {
    }
  }
  return 0;
}

}  // namespace wetdem::fuzz

#ifdef WETDEM_LIBFUZZER
extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  return wetdem::fuzz::case_file(data, size);
}
#endif
