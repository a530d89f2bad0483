// A wall-clock duration for progress lines and logs: "45s", "12m05s", "3h20m"; "--" when unknown.
#pragma once

#include <fmt/format.h>

#include <cmath>
#include <string>

namespace wetdem {

inline std::string duration_text(double seconds) {
  if (!std::isfinite(seconds) || seconds < 0) return "--";
  const auto t = static_cast<long long>(seconds + 0.5);
  if (t >= 3600) return fmt::format("{}h{:02}m", t / 3600, (t / 60) % 60);
  if (t >= 60) return fmt::format("{}m{:02}s", t / 60, t % 60);
  return fmt::format("{}s", t);
}

}  // namespace wetdem
