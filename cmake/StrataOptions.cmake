# Build options and the warning / sanitizer flags applied to Strata's own targets only.
option(STRATA_BUILD_TESTS "Build the test suite" ON)
option(STRATA_BUILD_EXAMPLES "Build the example programs" ON)
option(STRATA_BUILD_BENCHMARKS "Build the benchmarks (needs Ceres, Google Benchmark)" ON)
option(STRATA_BUILD_FRONTENDS "Build the sensor frontends (need PCL, yaml-cpp, zlib)" ON)
option(STRATA_WERROR "Treat warnings as errors on Strata's code" ON)
option(STRATA_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(STRATA_FUZZ "Build the libFuzzer targets in fuzz/ (clang; with STRATA_SANITIZE for ASan + UBSan)" OFF)
option(STRATA_NATIVE "Optimise for this machine's CPU (-march=native)" OFF)

# strata_set_warnings(target): -Wall -Wextra (-Werror) on our code, never on third-party headers,
# which are included as SYSTEM.
function(strata_set_warnings target)
  target_compile_options(${target} PRIVATE -Wall -Wextra -Wpedantic)
  if(STRATA_WERROR)
    target_compile_options(${target} PRIVATE -Werror)
    if(STRATA_SANITIZE AND CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
      # GCC 12 reports -Wmaybe-uninitialized false positives inside libstdc++ (std::regex,
      # std::function) once ASan instruments them; keep the warning, not the error, there.
      target_compile_options(${target} PRIVATE -Wno-error=maybe-uninitialized)
    endif()
  endif()
endfunction()

if(STRATA_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()
if(STRATA_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    message(FATAL_ERROR "STRATA_FUZZ needs clang (libFuzzer): configure with CXX=clang++-14 CC=clang-14")
  endif()
  # Coverage feedback for libFuzzer: the top CMakeLists.txt adds -fsanitize=fuzzer-no-link to the
  # libraries only (the fuzz targets link the runtime); tests and examples do not need it, and it
  # costs them compile and run time in the sanitizer build.
endif()

# Build type Sanitize: the lean flags of CI's ASan + UBSan build (scripts/ci_sanitize.sh). -O1 is
# what ASan's authors recommend (a fifth less compile time than -O2 -g on the large test files);
# line tables only, so that reports still name file:line without full debug info (which makes the
# objects 3-4x larger and every link slower). Imported packages fall back to the configuration they
# export, as for RelWithDebInfo. STRATA_SANITIZE=ON with RelWithDebInfo stays the
# developer's choice for debugging a report.
if(CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  set(_strata_line_tables -gline-tables-only)
else()
  set(_strata_line_tables -g1)
endif()
foreach(lang C CXX)
  # project() has already created the variable, empty, for a build type it does not know.
  if(NOT CMAKE_${lang}_FLAGS_SANITIZE)
    set(CMAKE_${lang}_FLAGS_SANITIZE "-O1 ${_strata_line_tables} -DNDEBUG" CACHE STRING
      "Flags of the Sanitize build type (CI's ASan + UBSan build)" FORCE)
  endif()
endforeach()
if(STRATA_NATIVE)
  add_compile_options(-march=native)
endif()
