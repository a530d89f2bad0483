// The libFuzzer entry points of wetdem's three readers (docs/robustness.md, "Fuzzing"). Each
// fuzz_<target>.cpp defines one of these functions; built with WETDEM_LIBFUZZER (the WETDEM_FUZZ
// build) it also defines LLVMFuzzerTestOneInput calling it. The normal test suite compiles the
// same functions without libFuzzer and replays every file of tests/fuzz/corpus/<target>/ through
// them, so the seed corpus and every input that ever crashed run in plain `ctest`.
//
// Contract of each function: hostile input may be refused with the reader's own error
// (InputError / RunError, caught inside); anything else escapes: another exception type, a
// broken invariant (FuzzFailure), or a sanitizer report.
#pragma once

#include <cstddef>
#include <cstdint>
#include <stdexcept>
#include <string>

namespace wetdem::fuzz {

// A property the reader promises does not hold for this input.
class FuzzFailure : public std::logic_error {
 public:
  using std::logic_error::logic_error;
};

// Config::from_string on the input, the "#set key=value" comment lines of it through
// Config::set, then the resolved case must write and read back unchanged (runs rely on it: the
// case of a checkpoint is read back on resume), and build_model must accept or refuse it.
int case_file(const std::uint8_t* data, std::size_t size);
// parse_particle_csv on the input; an accepted list must hold finite values, radii in (0, 1] m,
// films >= 0 and unique ids; it is then set up as the particle list of the drum (walls and
// overlap checks of build_system).
int particle_csv(const std::uint8_t* data, std::size_t size);
// The resume path on the input as a checkpoint file: case text, model, decode_checkpoint,
// System::restore and three steps. Run twice: as given (header checks) and with its header's size
// and checksum recomputed (so mutations reach the payload parser).
int checkpoint(const std::uint8_t* data, std::size_t size);

}  // namespace wetdem::fuzz
