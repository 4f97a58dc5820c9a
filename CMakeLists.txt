cmake_minimum_required(VERSION 3.25)
project(ercs VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
# Ours: RelWithDebInfo keeps line tables only (-g1), enough for backtraces
# and sanitizer reports, for less compile time than -g (BENCHMARKS.md,
# "Current figures"). Only CMake's own default is replaced, not flags a user
# chose. Debug-info levels do not change the code GCC generates, and the
# physics fingerprint ignores them.
if(CMAKE_CXX_FLAGS_RELWITHDEBINFO STREQUAL "-O2 -g -DNDEBUG")
  set(CMAKE_CXX_FLAGS_RELWITHDEBINFO "-O2 -g1 -DNDEBUG" CACHE STRING
      "Flags used by the CXX compiler during RELWITHDEBINFO builds (ERCS: -g1)." FORCE)
endif()
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE RelWithDebInfo)
endif()

option(ERCS_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(ERCS_BUILD_TESTS "Build the test suite" ON)
option(ERCS_BUILD_BENCHMARKS "Build the benchmarks" ON)
option(ERCS_BUILD_FUZZERS "Build the libFuzzer harnesses in tests/fuzz (needs clang)" OFF)

add_compile_options(-Wall -Wextra -Wpedantic)
if(ERCS_SANITIZE)
  # UBSan findings abort (like ASan's) instead of printing and going on, so
  # that a test cannot pass over undefined behaviour.
  add_compile_options(-fsanitize=address,undefined -fno-sanitize-recover=undefined
                      -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
endif()
if(ERCS_BUILD_FUZZERS)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "ERCS_BUILD_FUZZERS needs clang: configure with -DCMAKE_CXX_COMPILER=clang++ "
                        "(tests/fuzz/run-fuzzers.sh does)")
  endif()
  # Every library gets libFuzzer's coverage instrumentation and the
  # sanitizers; only the harnesses link libFuzzer itself (tests/fuzz).
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=undefined
                      -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
endif()

find_package(PkgConfig REQUIRED)
pkg_check_modules(BULLET REQUIRED IMPORTED_TARGET bullet)
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(cppzmq REQUIRED)
find_package(Protobuf REQUIRED)
find_package(SQLite3 REQUIRED)
find_package(spdlog REQUIRED)
find_package(CLI11 REQUIRED)
find_package(nlohmann_json REQUIRED)
pkg_check_modules(TOMLPP REQUIRED IMPORTED_TARGET tomlplusplus)
find_package(Boost 1.74 REQUIRED)  # Boost.Math, header-only: the statistics' distributions (common/findings.cc)
pkg_check_modules(SODIUM REQUIRED IMPORTED_TARGET libsodium)  # SHA-256 (common/sha256.h); ZeroMQ links it for CURVE
# ercs-query serve (db/serve.h): Debian's cpp-httplib (a compiled library)
pkg_check_modules(HTTPLIB REQUIRED IMPORTED_TARGET cpp-httplib)
find_package(Threads REQUIRED)

# Version and provenance baked into binaries (recorded in each sweep row).
execute_process(COMMAND git rev-parse --short=12 HEAD
  WORKING_DIRECTORY ${CMAKE_SOURCE_DIR} OUTPUT_VARIABLE ERCS_GIT_REVISION
  OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)
if(NOT ERCS_GIT_REVISION)
  set(ERCS_GIT_REVISION "unknown")
endif()
set(ERCS_BULLET_VERSION "${BULLET_VERSION}")

# ercs_include_root(TARGET FOLDER): TARGET, and whatever links it, see the
# headers of FOLDER as "FOLDER/name.h" through a root of their own
# (build/include/TARGET/FOLDER links to the source folder), and no other part
# of the tree. So a library can include only what it links, and the build
# refuses an include that crosses the layering (ARCHITECTURE.md "Layers";
# tests/layering checks the rest).
function(ercs_include_root target folder)
  set(root ${CMAKE_BINARY_DIR}/include/${target})
  get_filename_component(parent ${root}/${folder} DIRECTORY)
  file(MAKE_DIRECTORY ${parent})
  file(CREATE_LINK ${CMAKE_SOURCE_DIR}/${folder} ${root}/${folder} SYMBOLIC)
  target_include_directories(${target} PUBLIC ${root})
endfunction()

# Binaries land in build/bin so that the master can find ercs-worker beside it.
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)

add_subdirectory(common)
add_subdirectory(proto)
add_subdirectory(worker)
add_subdirectory(db)
add_subdirectory(master)

if(ERCS_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  include(GoogleTest)
  add_subdirectory(tests)
endif()
if(ERCS_BUILD_FUZZERS)
  add_subdirectory(tests/fuzz)
endif()
