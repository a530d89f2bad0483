// Fuzz target: the particle-list reader (CSV -> ParticleList) and the setup checks of a list
// (particles in walls, overlaps). See fuzz_targets.hpp.
#include <fmt/format.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <set>
#include <string>

#include "fuzz/fuzz_targets.hpp"
#include "wetdem/case/config.hpp"
#include "wetdem/core/error.hpp"
#include "wetdem/io/particle_csv.hpp"
#include "wetdem/scene/setup.hpp"

namespace wetdem::fuzz {

namespace {
bool finite(const Vec3& v) {
  return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z);
}
}  // namespace

int particle_csv(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  ParticleList list;
  try {
    list = parse_particle_csv(text, "fuzz.csv");
  } catch (const InputError&) {
    return 0;
  }
  if (list.rows.empty()) throw FuzzFailure("an accepted particle list is empty");
  std::set<std::uint32_t> ids;
  for (const auto& r : list.rows) {
    if (!finite(r.position) || !finite(r.velocity) || !finite(r.angular_velocity) ||
        !std::isfinite(r.film_volume))
      throw FuzzFailure(fmt::format("particle {} was accepted with a non-finite value", r.id));
    if (!(r.radius > 0.0 && r.radius <= 1.0))
      throw FuzzFailure(fmt::format("particle {} was accepted with radius {}", r.id, r.radius));
    if (!(r.film_volume >= 0.0))
      throw FuzzFailure(fmt::format("particle {} was accepted with film {}", r.id, r.film_volume));
    if (!ids.insert(r.id).second) throw FuzzFailure(fmt::format("id {} accepted twice", r.id));
  }
  // the list as the particles of the thesis drum: build_system reads it again and checks it
  // against the walls and for overlaps
  const auto path = std::filesystem::temp_directory_path() /
                    fmt::format("wetdem_fuzz_particles_{}.csv", static_cast<long>(::getpid()));
  {
    std::ofstream out(path, std::ios::binary | std::ios::trunc);
    out << text;
  }
  Config c;
  c.set("particles.source=\"file\"");
  c.set(fmt::format("particles.file=\"{}\"", path.string()));
  try {
    (void)build_system(c);
  } catch (const InputError&) {
  }
  std::error_code ec;
  std::filesystem::remove(path, ec);
  return 0;
}

}  // namespace wetdem::fuzz

#ifdef WETDEM_LIBFUZZER
extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  return wetdem::fuzz::particle_csv(data, size);
}
#endif
