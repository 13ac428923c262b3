cmake_minimum_required(VERSION 3.25)
project(fogbot VERSION 0.1.0 LANGUAGES C CXX)

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

option(FOGBOT_WERROR "Treat warnings as errors" OFF)
option(FOGBOT_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(FOGBOT_FUZZ "Build the libFuzzer targets (needs clang)" OFF)
option(FOGBOT_TESTS "Build the tests" ON)
# A developer building one area while others are mid-edit can restrict the build, e.g.
# -DFOGBOT_AREAS="protocol;edge_agent/core". Test areas use the same names.
set(FOGBOT_AREAS "all" CACHE STRING "Areas to build: all, or a list of area folders")

# ccache, where installed, makes a rebuild in a fresh build folder (or a second checkout) fast.
find_program(FOGBOT_CCACHE ccache)
if(FOGBOT_CCACHE)
  set(CMAKE_C_COMPILER_LAUNCHER ${FOGBOT_CCACHE})
  set(CMAKE_CXX_COMPILER_LAUNCHER ${FOGBOT_CCACHE})
endif()

list(APPEND CMAKE_MODULE_PATH ${PROJECT_SOURCE_DIR}/cmake)
include(warnings)
include(sanitizers)
include(dependencies)

if(FOGBOT_TESTS)
  enable_testing()
  include(GoogleTest)
endif()

# Every area owns its folder and its own CMakeLists.txt; the order is the dependency order. common/
# (small pure helpers any area may link) is built whatever FOGBOT_AREAS says. firmware/ is the serial
# link's C library (the project enables C for it).
foreach(area common firmware protocol edge_agent/core sim/camera sim sim/network sim/emulator protocol/transport sim/lowlevel sim/serial server/vision
             server/ibvs console/core edge_agent edge_agent/calibrate server console scenario)
  if(EXISTS ${PROJECT_SOURCE_DIR}/${area}/CMakeLists.txt
     AND (area STREQUAL "common" OR FOGBOT_AREAS STREQUAL "all" OR area IN_LIST FOGBOT_AREAS))
    add_subdirectory(${area})
  endif()
endforeach()

if(FOGBOT_TESTS)
  add_subdirectory(tests)
endif()
if(EXISTS ${PROJECT_SOURCE_DIR}/bench/CMakeLists.txt AND (FOGBOT_AREAS STREQUAL "all" OR "bench" IN_LIST FOGBOT_AREAS))
  add_subdirectory(bench)
endif()
