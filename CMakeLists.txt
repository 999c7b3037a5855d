cmake_minimum_required(VERSION 3.25)
project(haze VERSION 0.1.0 LANGUAGES CXX)

# ---------------------------------------------------------------------------
# Build options
# ---------------------------------------------------------------------------
option(HAZE_TESTS "Build the GoogleTest suite (ctest)" ON)
option(HAZE_FIT "Build haze fit (needs Ceres)" ON)
option(HAZE_SANITIZE "Build everything with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(HAZE_FUZZ "Build the libFuzzer harnesses tests/fuzz (clang; tools/fuzz builds and runs them)" OFF)
option(HAZE_PYTHON "Build the Python module haze (python/; needs pybind11-dev)" ON)
# The sanitizer and fuzzing builds never build (nor test) the Python module: an extension built
# with -fsanitize=address cannot be loaded into Debian's uninstrumented python3 (ASan must be
# the first library loaded), so tools/sanitize would fail on it.
set(HAZE_BUILD_PYTHON ${HAZE_PYTHON})
if(HAZE_SANITIZE OR HAZE_FUZZ)
  set(HAZE_BUILD_PYTHON OFF)
endif()

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)

# ccache speeds up rebuilds (CI and developers); used only where installed.
find_program(HAZE_CCACHE ccache)
if(HAZE_CCACHE)
  set(CMAKE_CXX_COMPILER_LAUNCHER "${HAZE_CCACHE}")
endif()

# Warnings apply to haze's own targets only (see haze_target_defaults).
# No -march flag: the baseline binary runs on any x86-64; wider vector units
# (AVX2, AVX-512) are used through Highway's runtime dispatch.
function(haze_target_defaults target)
  target_compile_options(${target} PRIVATE -Wall -Wextra -Wpedantic)
endfunction()

# Link only the shared libraries a binary really uses (OpenImageIO alone names hundreds),
# which keeps start-up of the haze binary short.
add_link_options(-Wl,--as-needed)

if(HAZE_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()

# Fuzzing: every library with libFuzzer's coverage instrumentation plus ASan and UBSan; the
# harnesses link libFuzzer's main (tests/fuzz/CMakeLists.txt).
if(HAZE_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "haze: HAZE_FUZZ needs clang's libFuzzer; configure with "
                        "-DCMAKE_CXX_COMPILER=clang++ (tools/fuzz does, and installs clang)")
  endif()
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=undefined
                      -fno-omit-frame-pointer -g)
  add_link_options(-fsanitize=address,undefined)
  if(NOT HAZE_FIT)
    message(FATAL_ERROR "haze: HAZE_FUZZ needs HAZE_FIT (four of the harnesses are haze::fit's readers)")
  endif()
endif()

# ---------------------------------------------------------------------------
# Dependencies (Debian 12 packages; tools/setup installs them)
# ---------------------------------------------------------------------------
macro(haze_require pkg debian)
  find_package(${pkg} ${ARGN} QUIET)
  if(NOT ${pkg}_FOUND)
    message(FATAL_ERROR "haze: ${pkg} not found. Install the Debian package '${debian}' "
                        "(or run tools/setup, which installs everything haze needs).")
  endif()
endmacro()

haze_require(hwy libhwy-dev)
haze_require(embree libembree-dev 3)
haze_require(TBB libtbb-dev)
haze_require(CLI11 libcli11-dev)
haze_require(nlohmann_json nlohmann-json3-dev)
haze_require(tomlplusplus libtomlplusplus-dev)
haze_require(TinyGLTF libtinygltf-dev)
haze_require(CGAL libcgal-dev)
if(HAZE_FIT)
  haze_require(Ceres libceres-dev)
endif()
haze_require(Imath libopenexr-dev)
haze_require(OpenEXR libopenexr-dev)
find_package(Threads REQUIRED)
if(HAZE_BUILD_PYTHON)
  # Debian's python3, the one tools/setup gives numpy and pytest (not a pyenv or venv python3
  # found first on PATH), unless -DPython3_EXECUTABLE=... names another.
  if(NOT DEFINED Python3_EXECUTABLE AND EXISTS /usr/bin/python3)
    set(Python3_EXECUTABLE /usr/bin/python3)
  endif()
  find_package(Python3 COMPONENTS Interpreter Development.Module QUIET)
  if(NOT Python3_FOUND)
    message(FATAL_ERROR "haze: Python 3 headers not found. Install the Debian package 'python3-dev' "
                        "(or run tools/setup), or configure with -DHAZE_PYTHON=OFF.")
  endif()
endif()

# OpenImageIO's packaged CMake config references OpenCV headers that are not
# installed; its pkg-config file works (see README, "Dependencies").
find_package(PkgConfig QUIET)
if(PkgConfig_FOUND)
  pkg_check_modules(OIIO QUIET IMPORTED_TARGET OpenImageIO)
endif()
if(NOT OIIO_FOUND)
  message(FATAL_ERROR "haze: OpenImageIO not found. Install the Debian packages "
                      "'libopenimageio-dev' and 'pkg-config' (or run tools/setup).")
endif()

if(HAZE_TESTS)
  haze_require(GTest libgtest-dev)
endif()

# ---------------------------------------------------------------------------
# Version header
# ---------------------------------------------------------------------------
execute_process(COMMAND git describe --always --dirty --tags
                WORKING_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}
                OUTPUT_VARIABLE HAZE_GIT_DESCRIBE OUTPUT_STRIP_TRAILING_WHITESPACE
                ERROR_QUIET)
if(NOT HAZE_GIT_DESCRIBE)
  set(HAZE_GIT_DESCRIBE "unknown")
endif()
configure_file(cli/src/version.hpp.in ${CMAKE_CURRENT_BINARY_DIR}/generated/haze/version.hpp @ONLY)

# ---------------------------------------------------------------------------
# Modules (dependencies point one way: base <- airlight <- input, methods <- renderer <- cli;
# base <- shadows <- renderer; images <- renderer, fit; airlight, input <- fit <- cli)
# ---------------------------------------------------------------------------
add_subdirectory(base)
add_subdirectory(images)
add_subdirectory(airlight)
add_subdirectory(input)
add_subdirectory(methods)
add_subdirectory(shadows)
add_subdirectory(renderer)
if(HAZE_FIT)
  add_subdirectory(fit)
endif()
add_subdirectory(cli)
if(HAZE_BUILD_PYTHON)
  add_subdirectory(python)
endif()

if(HAZE_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
# Fuzzing entry points, harnesses (HAZE_FUZZ) and their regression test (HAZE_TESTS). Four of
# the six harnesses are haze::fit's readers, so they need HAZE_FIT.
if((HAZE_TESTS OR HAZE_FUZZ) AND HAZE_FIT)
  add_subdirectory(tests/fuzz)
endif()
