cmake_minimum_required(VERSION 3.22)
project(ddpnav VERSION 0.1.0 LANGUAGES CXX)

# ddpnav: Decremental Dynamics Planning for robot navigation.
# One static library per module under src/ (README.md, "Layout": what each holds and how data flows); sources are globbed so
# that adding a file never needs an edit here, and each module's tests are one GoogleTest binary.

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(yaml-cpp REQUIRED)
find_package(CLI11 CONFIG REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(tinyxml2 REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(CAIRO REQUIRED IMPORTED_TARGET cairo)
# ODE 0.16 (Debian libode-dev): the rigid-body Jackal plant, src/sim/ode_*.cpp only.
pkg_check_modules(ODE REQUIRED IMPORTED_TARGET ode)
find_package(GTest REQUIRED)
find_package(benchmark REQUIRED)
find_package(Threads REQUIRED)
# PCG random engines (header-only, Debian libpcg-cpp-dev): the sampling planners' generator.
find_path(PCG_INCLUDE_DIR pcg_random.hpp REQUIRED)

add_compile_options(-Wall -Wextra -Wpedantic)
# sqrt and friends never set errno here, so they compile to single instructions and vectorise.
add_compile_options(-fno-math-errno)
# Instruction set: x86-64-v3 (AVX2, FMA) when the build machine runs it, as Nav2's MPPI builds with
# -mavx2 -mfma: sweeps are about 12 % faster than a baseline x86-64 build (docs/SCALING.md). One
# binary gives identical results on every machine it runs on; a build for another instruction set
# differs in the last bits (FMA contraction, vector widths), so shards of one sweep should share a
# build. -DDDPNAV_PORTABLE=ON builds for baseline x86-64.
option(DDPNAV_PORTABLE "Build for baseline x86-64, not the build machine's x86-64-v3" OFF)
if(NOT DDPNAV_PORTABLE AND CMAKE_SYSTEM_PROCESSOR MATCHES "x86_64|AMD64")
  include(CheckCXXSourceRuns)
  set(CMAKE_REQUIRED_FLAGS "-march=x86-64-v3")
  check_cxx_source_runs("int main() { __builtin_cpu_init(); return __builtin_cpu_supports(\"x86-64-v3\") ? 0 : 1; }"
                        DDPNAV_HOST_RUNS_X86_64_V3)
  unset(CMAKE_REQUIRED_FLAGS)
  if(DDPNAV_HOST_RUNS_X86_64_V3)
    add_compile_options(-march=x86-64-v3)
  endif()
endif()
# GCC 12 reports a false -Wrestrict inside libstdc++'s std::string concatenation (GCC bug 105651).
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU" AND CMAKE_CXX_COMPILER_VERSION VERSION_LESS 13)
  add_compile_options(-Wno-restrict)
endif()

# Sanitizer build (scripts/sanitize.sh): AddressSanitizer + UndefinedBehaviorSanitizer, any UB fatal.
option(DDPNAV_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
if(DDPNAV_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
endif()
# libFuzzer targets (fuzz/, scripts/fuzz.sh): only where the compiler links -fsanitize=fuzzer (clang).
# The libraries get coverage instrumentation (fuzzer-no-link) so the fuzzer sees our branches.
option(DDPNAV_FUZZ "Build the libFuzzer targets in fuzz/ (needs clang)" OFF)
if(DDPNAV_FUZZ)
  include(CheckCXXSourceCompiles)
  set(CMAKE_REQUIRED_LINK_OPTIONS -fsanitize=fuzzer)
  set(CMAKE_REQUIRED_FLAGS -fsanitize=fuzzer)
  check_cxx_source_compiles("#include <cstddef>
#include <cstdint>
extern \"C\" int LLVMFuzzerTestOneInput(const std::uint8_t*, std::size_t) { return 0; }" DDPNAV_HAVE_LIBFUZZER)
  unset(CMAKE_REQUIRED_LINK_OPTIONS)
  unset(CMAKE_REQUIRED_FLAGS)
  if(DDPNAV_HAVE_LIBFUZZER)
    add_compile_options(-fsanitize=fuzzer-no-link)
  else()
    message(WARNING "DDPNAV_FUZZ: ${CMAKE_CXX_COMPILER} cannot link -fsanitize=fuzzer; the fuzz targets are not built")
  endif()
endif()

# Where the default YAML configuration lives; the CLI's --config-dir overrides it.
set(DDPNAV_CONFIG_DIR "${CMAKE_SOURCE_DIR}/config")
# Where the BARN text worlds live for tests and benchmarks (never copied into the repository).
set(DDPNAV_BARN_DIR "${CMAKE_SOURCE_DIR}/../shared/barn" CACHE PATH "BARN plain-text worlds")

# ddpnav_module(NAME DEPS...): a static library ddpnav_NAME from src/NAME/*.cpp.
function(ddpnav_module name)
  file(GLOB sources CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/src/${name}/*.cpp)
  if(sources)
    add_library(ddpnav_${name} STATIC ${sources})
    target_include_directories(ddpnav_${name} PUBLIC ${CMAKE_SOURCE_DIR}/src)
    target_link_libraries(ddpnav_${name} PUBLIC ${ARGN})
  else()
    add_library(ddpnav_${name} INTERFACE)
    target_include_directories(ddpnav_${name} INTERFACE ${CMAKE_SOURCE_DIR}/src)
    target_link_libraries(ddpnav_${name} INTERFACE ${ARGN})
  endif()
endfunction()

ddpnav_module(geometry Eigen3::Eigen)
ddpnav_module(msgs ddpnav_geometry)
ddpnav_module(config yaml-cpp)
ddpnav_module(model ddpnav_geometry ddpnav_config)
ddpnav_module(perception ddpnav_geometry ddpnav_msgs ddpnav_config)
ddpnav_module(planning ddpnav_model ddpnav_perception)
target_include_directories(ddpnav_planning SYSTEM PUBLIC ${PCG_INCLUDE_DIR})
ddpnav_module(navigation ddpnav_planning)
ddpnav_module(sim ddpnav_geometry ddpnav_msgs ddpnav_model ddpnav_config tinyxml2::tinyxml2 PkgConfig::ODE)
ddpnav_module(render ddpnav_geometry ddpnav_sim ddpnav_planning PkgConfig::CAIRO)
ddpnav_module(bench ddpnav_sim ddpnav_navigation ddpnav_render nlohmann_json::nlohmann_json Threads::Threads)

target_compile_definitions(ddpnav_config PUBLIC DDPNAV_CONFIG_DIR="${DDPNAV_CONFIG_DIR}")

file(GLOB app_sources CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/src/apps/*.cpp)
add_executable(ddpnav ${app_sources})
target_link_libraries(ddpnav PRIVATE ddpnav_bench CLI11::CLI11)
target_compile_definitions(ddpnav PRIVATE DDPNAV_VERSION="${PROJECT_VERSION}")

# Benchmarks: one Google Benchmark program over all benchmarks/*.cpp.
# The sanitizer build (scripts/sanitize.sh) leaves them out: they are timings, not tests.
option(DDPNAV_BENCHMARKS "Build the Google Benchmark program ddpnav_benchmarks" ON)
file(GLOB bench_sources CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/benchmarks/*.cpp)
if(bench_sources AND DDPNAV_BENCHMARKS)
  add_executable(ddpnav_benchmarks ${bench_sources})
  target_link_libraries(ddpnav_benchmarks PRIVATE ddpnav_bench benchmark::benchmark benchmark::benchmark_main)
  target_compile_definitions(ddpnav_benchmarks PRIVATE DDPNAV_BARN_DIR="${DDPNAV_BARN_DIR}")
endif()

# Tests: tests/MODULE/*.cpp become test_MODULE, registered with CTest per test case.
enable_testing()
include(GoogleTest)
foreach(module geometry msgs config model perception planning navigation sim render bench apps integration)
  file(GLOB test_sources CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/tests/${module}/*.cpp)
  if(test_sources)
    add_executable(test_${module} ${test_sources})
    # A module's tests link only that module (and what it depends on), so a half-finished module
    # elsewhere cannot stop them building; end-to-end tests link everything.
    if(TARGET ddpnav_${module} AND NOT module STREQUAL "bench")
      set(test_library ddpnav_${module})
    else()
      set(test_library ddpnav_bench)
    endif()
    target_link_libraries(test_${module} PRIVATE ${test_library} GTest::gtest GTest::gtest_main GTest::gmock)
    target_compile_definitions(test_${module} PRIVATE
      DDPNAV_BARN_DIR="${DDPNAV_BARN_DIR}" DDPNAV_SOURCE_DIR="${CMAKE_SOURCE_DIR}"
      DDPNAV_BINARY_DIR="${CMAKE_BINARY_DIR}")
    gtest_discover_tests(test_${module} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600)
  endif()
endforeach()

# No function over about 80 lines (issue 11, part 4): the textual check runs with the tests, so a
# long function is found where it is written rather than in review.
find_package(Python3 COMPONENTS Interpreter)
if(Python3_Interpreter_FOUND)
  add_test(NAME FunctionLengths.NoFunctionOverEightyLines
           COMMAND ${Python3_EXECUTABLE} ${CMAKE_SOURCE_DIR}/scripts/function_lengths.py --max 80
                   ${CMAKE_SOURCE_DIR}/src ${CMAKE_SOURCE_DIR}/ros/src ${CMAKE_SOURCE_DIR}/benchmarks
                   ${CMAKE_SOURCE_DIR}/fuzz)
endif()

if(DDPNAV_FUZZ AND DDPNAV_HAVE_LIBFUZZER)
  add_subdirectory(fuzz)
endif()
# The ROS 1 shell (ros/): built when pkg-config finds ROS 1 (ros/CMakeLists.txt checks), and not in
# the sanitizer/fuzz build, whose compiler and flags it has not been tried with.
option(DDPNAV_ROS "Build the ROS 1 node, simulator node and their tests in ros/ when ROS 1 is found" ON)
if(DDPNAV_ROS AND NOT DDPNAV_SANITIZE AND NOT DDPNAV_FUZZ)
  add_subdirectory(ros)
endif()
