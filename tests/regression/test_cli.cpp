// The `wetdem` command end to end (issue 2 "Done when"): `wetdem info --json` prints the derived
// numbers of the built-in case (N = 6112, k_pp = 1.449e6 N/m, t_c,pp = 8.35e-6 s,
// t_c,pw = 1.49e-5 s; issue 3: v_max = 1.172e-9 m^3, film_volume_initial = 6.545e-10 m^3,
// capillary_force_max = 1.424e-4 N, bond = 0.71), and bad input exits non-zero with a message that
// names the key, the value and the allowed range (or the nearest valid key). `wetdem --version`
// and every run name the commit the binary was built from.
#include <gtest/gtest.h>

#include <sys/wait.h>
#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>

namespace {

struct Result {
  int status = -1;
  std::string output;  // stdout and stderr
};

// Runs a shell command line and captures its standard output and error.
Result capture(const std::string& cmd) {
  Result r;
  FILE* p = popen((cmd + " 2>&1").c_str(), "r");
  if (!p) return r;
  std::array<char, 4096> buf{};
  std::size_t n;
  while ((n = fread(buf.data(), 1, buf.size(), p)) > 0) r.output.append(buf.data(), n);
  const int st = pclose(p);
  r.status = WIFEXITED(st) ? WEXITSTATUS(st) : -1;
  return r;
}

Result run(const std::string& args) {
  return capture(std::string(WETDEM_BINARY) + " " + args);
}

void expect_has(const std::string& text, const std::vector<std::string>& parts) {
  for (const auto& s : parts)
    EXPECT_NE(text.find(s), std::string::npos) << "'" << s << "' not in: " << text;
}

}  // namespace

TEST(Cli, InfoJsonOfTheBuiltInCase) {
  const Result r = run("info --json");
  ASSERT_EQ(r.status, 0) << r.output;
  const auto j = nlohmann::json::parse(r.output, nullptr, false);
  ASSERT_FALSE(j.is_discarded()) << r.output;
  for (const char* key :
       {"particles", "particle_mass", "stiffness_pp", "damping_pp", "collision_time_pp",
        "stiffness_pw", "collision_time_pw", "dt_over_tc", "froude", "fill_height", "v_max",
        "film_volume_initial", "capillary_force_max", "rupture_distance_max", "bond",
        "capillary_number"})
    EXPECT_TRUE(j.contains(key)) << key;
  EXPECT_EQ(j.value("particles", 0), 6112);
  EXPECT_NEAR(j.value("stiffness_pp", 0.0), 1.449e6, 0.001e6);
  EXPECT_NEAR(j.value("collision_time_pp", 0.0), 8.35e-6, 0.01e-6);
  EXPECT_NEAR(j.value("collision_time_pw", 0.0), 1.49e-5, 0.01e-5);
  EXPECT_NEAR(j.value("v_max", 0.0), 1.172e-9, 0.001e-9);
  EXPECT_NEAR(j.value("film_volume_initial", 0.0), 6.545e-10, 0.001e-10);
  EXPECT_NEAR(j.value("capillary_force_max", 0.0), 1.424e-4, 0.001e-4);
  EXPECT_NEAR(j.value("bond", 0.0), 0.71, 0.005);
}

// The source tree's commit as git has it, "" where git or the checkout is missing.
std::string source_commit() {
  Result r = capture(std::string("git -C \"") + WETDEM_SOURCE_DIR + "\" rev-parse HEAD");
  if (r.status != 0) return "";
  while (!r.output.empty() && (r.output.back() == '\n' || r.output.back() == '\r'))
    r.output.pop_back();
  return r.output;
}

// "wetdem VERSION (commit HASH[-dirty])\n" or "wetdem VERSION (commit unknown)\n", taken apart
// without std::regex (whose GCC 12 headers trip -Wmaybe-uninitialized under the sanitizers).
struct VersionLine {
  bool ok = false;
  std::string version, hash, dirty;  // hash "" for "unknown"
};

VersionLine parse_version_line(const std::string& line) {
  VersionLine v;
  const std::string head = "wetdem ", mid = " (commit ", tail = ")\n";
  if (line.rfind(head, 0) != 0 || line.size() < head.size() + tail.size() ||
      line.compare(line.size() - tail.size(), tail.size(), tail) != 0)
    return v;
  const std::size_t at = line.find(mid, head.size());
  if (at == std::string::npos || at == head.size()) return v;
  v.version = line.substr(head.size(), at - head.size());
  if (v.version.find_first_of(" \t\n") != std::string::npos) return v;
  std::string id = line.substr(at + mid.size(), line.size() - tail.size() - at - mid.size());
  if (id == "unknown") return v.ok = true, v;
  if (id.size() > 6 && id.compare(id.size() - 6, 6, "-dirty") == 0) {
    v.dirty = "-dirty";
    id.resize(id.size() - 6);
  }
  if (id.size() < 7 || id.size() > 40 ||
      id.find_first_not_of("0123456789abcdef") != std::string::npos)
    return v;
  v.hash = id;
  v.ok = true;
  return v;
}

TEST(Cli, VersionLineIsTakenApartOnlyInItsTwoForms) {
  const VersionLine a = parse_version_line("wetdem 0.1.0 (commit afdecaeb5933)\n");
  EXPECT_TRUE(a.ok);
  EXPECT_EQ(a.version, "0.1.0");
  EXPECT_EQ(a.hash, "afdecaeb5933");
  const VersionLine b = parse_version_line("wetdem 0.1.0 (commit afdecaeb5933-dirty)\n");
  EXPECT_TRUE(b.ok);
  EXPECT_EQ(b.dirty, "-dirty");
  EXPECT_TRUE(parse_version_line("wetdem 0.1.0 (commit unknown)\n").ok);
  for (const char* bad :
       {"wetdem 0.1.0 (commit v0.1.0)\n", "wetdem 0.1.0 (commit abc)\n", "wetdem 0.1.0\n",
        "wetdem  (commit afdecaeb5933)\n", "wetdem 0.1.0 (commit afdecaeb5933)"})
    EXPECT_FALSE(parse_version_line(bad).ok) << bad;
}

TEST(Cli, VersionAndEveryRunNameTheCommitTheBinaryWasBuiltFrom) {
  const Result v = run("--version");
  ASSERT_EQ(v.status, 0) << v.output;
  const VersionLine line = parse_version_line(v.output);
  ASSERT_TRUE(line.ok) << v.output;
  const std::string version = line.version;
  EXPECT_EQ(version, WETDEM_PROJECT_VERSION);
  const std::string head = source_commit();
  if (!head.empty()) {  // a git checkout: the build's commit is a prefix of HEAD
    ASSERT_FALSE(line.hash.empty()) << v.output;
    EXPECT_EQ(head.rfind(line.hash, 0), 0u) << line.hash << " is not HEAD " << head;
  }
  const std::string commit = line.hash.empty() ? "unknown" : line.hash + line.dirty;

  // a short run of a small drum: its log, run.json and summary.json name the same build
  namespace fs = std::filesystem;
  const fs::path out =
      fs::temp_directory_path() / ("wetdem_cli_version_" + std::to_string(getpid()));
  fs::remove_all(out);
  const Result r =
      run("run --set particles.count=600 --set simulation.end_time=0.003 --set "
          "drum.rotation_start=0.001 --set output.interval=0.001 --set analysis.mean_window=0.002 "
          "--set analysis.pdf_window=0.002 --set analysis.map_window=0.002 --threads 1 "
          "--no-progress --no-figures --out " +
          out.string());
  ASSERT_EQ(r.status, 0) << r.output;
  auto read_json = [&](const char* name) {
    std::ifstream in(out / name);
    return nlohmann::json::parse(in, nullptr, false);
  };
  const auto run_json = read_json("run.json"), summary = read_json("summary.json");
  EXPECT_EQ(run_json.value("version", ""), version);
  EXPECT_EQ(run_json.value("commit", ""), commit);
  EXPECT_EQ(summary.value("wetdem_version", ""), version);
  EXPECT_EQ(summary.value("wetdem_commit", ""), commit);
  EXPECT_EQ(summary.value("run_commit", ""), commit);
  std::ifstream log(out / "wetdem.log");
  std::string first;
  std::getline(log, first);
  expect_has(first, {"wetdem " + version + " (commit " + commit + ")"});
  fs::remove_all(out);
}

TEST(Cli, UnknownKeyExitsNonZeroWithNearestKey) {
  const Result r = run("info --set drum.rmp=45");
  EXPECT_NE(r.status, 0);
  expect_has(r.output, {"drum.rmp", "drum.rpm"});
}

TEST(Cli, NegativeRadiusExitsNonZeroNamingKeyValueRange) {
  const Result r = run("info --set particles.radius=-0.001");
  EXPECT_NE(r.status, 0);
  expect_has(r.output, {"particles.radius", "-0.001", "(0, 1]"});
}

TEST(Cli, TimeStepAtHalfCollisionTimeExitsNonZero) {
  const Result r = run("info --set simulation.time_step=5e-6");
  EXPECT_NE(r.status, 0);
  expect_has(r.output, {"simulation.time_step", "5e-06", "t_c/2"});
}
