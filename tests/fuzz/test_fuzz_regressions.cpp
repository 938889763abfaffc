// Regression tests from fuzzing (fuzz/, scripts/fuzz.sh): each input is the reduced form of one a
// fuzz target found crashing, tripping a sanitizer or accepted with a non-finite value. Each must
// now be refused with a strata::InputError that names the file.
#include <catch2/catch.hpp>
#include <string>

#include <strata/core/errors.hpp>
#include <strata/factors/bal_problem.hpp>
#include <temp_files.hpp>

using namespace strata;

namespace {
/// The InputError message of `read(path)` for `text` written to `file`; fails when it does not throw.
template <class Read>
std::string refusal(const std::string& file, const std::string& text, Read read) {
  const std::string path = testing::writeTempFile(file, text);
  try {
    read(path);
  } catch (const InputError& e) {
    CHECK(std::string(e.what()).find(path) != std::string::npos);
    return e.what();
  }
  FAIL("no InputError for " << file);
  return {};
}
}  // namespace

TEST_CASE("BAL: a header count larger than the file is an end-of-file error, not an allocation", "[fuzz]") {
  // fuzz_bal: 2^30 - 1 cameras in the header made the reader allocate 77 GB before reading one.
  const std::string e = refusal("bal.txt", "1073741823 1 1\n0 0 1 2\n", readBal);
  CHECK(e.find("unexpected end of file") != std::string::npos);
}
