// The fuzz corpus in the normal test suite (issue 6: "the seed corpus and crash regressions run in
// the test suite"): every file of tests/fuzz/corpus/<target>/ — the seed inputs and every input
// that ever crashed a fuzzer — goes through the same entry function as the libFuzzer target. A
// reader that crashes, throws anything but its own InputError/RunError, or breaks the target's
// invariant (fuzz_targets.hpp) fails here, naming the file.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include "fuzz/fuzz_targets.hpp"

namespace fs = std::filesystem;

namespace {

using Entry = int (*)(const std::uint8_t*, std::size_t);

std::size_t replay(const std::string& target, Entry entry) {
  const fs::path dir = fs::path(WETDEM_SOURCE_DIR) / "tests" / "fuzz" / "corpus" / target;
  std::vector<fs::path> files;
  for (const auto& e : fs::directory_iterator(dir))
    if (e.is_regular_file()) files.push_back(e.path());
  std::sort(files.begin(), files.end());
  for (const auto& f : files) {
    std::ifstream in(f, std::ios::binary);
    const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    try {
      EXPECT_EQ(entry(reinterpret_cast<const std::uint8_t*>(bytes.data()), bytes.size()), 0) << f;
    } catch (const std::exception& e) {
      ADD_FAILURE() << f << ": " << e.what();
    }
  }
  return files.size();
}

}  // namespace

TEST(FuzzCorpus, CaseFile) {
  EXPECT_GE(replay("case_file", wetdem::fuzz::case_file), 10u);
}

TEST(FuzzCorpus, ParticleCsv) {
  EXPECT_GE(replay("particle_csv", wetdem::fuzz::particle_csv), 5u);
}

TEST(FuzzCorpus, Checkpoint) {
  EXPECT_GE(replay("checkpoint", wetdem::fuzz::checkpoint), 3u);
}
