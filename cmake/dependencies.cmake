# Imported targets for the Debian 12 packages that scripts/deps.sh installs. Each area links only the
# ones it needs, so pure libraries never see Asio, OpenCV, ODE or ncurses headers.
find_package(PkgConfig REQUIRED)
find_package(Threads REQUIRED)

pkg_check_modules(SODIUM REQUIRED IMPORTED_TARGET libsodium)
add_library(fogbot::sodium ALIAS PkgConfig::SODIUM)
# Reed-Solomon erasure coding of camera fragments (ISA-L, libisal-dev).
pkg_check_modules(ISAL REQUIRED IMPORTED_TARGET libisal)
add_library(fogbot::isal ALIAS PkgConfig::ISAL)

find_package(Eigen3 3.3 REQUIRED NO_MODULE)

find_package(Boost 1.74 REQUIRED)
add_library(fogbot_asio INTERFACE)
add_library(fogbot::asio ALIAS fogbot_asio)
target_link_libraries(fogbot_asio INTERFACE Boost::boost Threads::Threads)
# Boost 1.74 awaitable.hpp misses <utility> under GCC 12 in C++20; fogbot uses no coroutines.
target_compile_definitions(fogbot_asio INTERFACE BOOST_ASIO_NO_DEPRECATED BOOST_ASIO_DISABLE_CO_AWAIT)

# Debian's per-module OpenCV packages ship no CMake config (only the umbrella libopencv-dev does, and it
# pulls in every module), so the four modules every OpenCV user needs are found by hand as fogbot::opencv.
find_path(FOGBOT_OPENCV_INCLUDE opencv2/core.hpp PATH_SUFFIXES opencv4 REQUIRED)
add_library(fogbot_opencv INTERFACE)
add_library(fogbot::opencv ALIAS fogbot_opencv)
target_include_directories(fogbot_opencv SYSTEM INTERFACE ${FOGBOT_OPENCV_INCLUDE})
foreach(module core imgproc imgcodecs videoio)
  find_library(FOGBOT_OPENCV_${module} opencv_${module} REQUIRED)
  target_link_libraries(fogbot_opencv INTERFACE ${FOGBOT_OPENCV_${module}})
endforeach()

# calib3d (libopencv-calib3d-dev: chessboard detection, calibration, undistorting points), for the
# few targets that need it: the server's corner undistortion, fogbot-calibrate and its test.
find_library(FOGBOT_OPENCV_calib3d opencv_calib3d REQUIRED)
add_library(fogbot_opencv_calib3d INTERFACE)
add_library(fogbot::opencv_calib3d ALIAS fogbot_opencv_calib3d)
target_link_libraries(fogbot_opencv_calib3d INTERFACE fogbot_opencv ${FOGBOT_OPENCV_calib3d})

pkg_check_modules(APRILTAG REQUIRED IMPORTED_TARGET apriltag)
add_library(fogbot::apriltag ALIAS PkgConfig::APRILTAG)

# cnats (libnats-dev): the relay nodes' client of the fleet's NATS cluster (server/cluster/).
pkg_check_modules(NATS REQUIRED IMPORTED_TARGET libnats)
add_library(fogbot::nats ALIAS PkgConfig::NATS)

pkg_check_modules(ODE REQUIRED IMPORTED_TARGET ode)
add_library(fogbot::ode ALIAS PkgConfig::ODE)

set(CURSES_NEED_NCURSES TRUE)
find_package(Curses REQUIRED)
add_library(fogbot_curses INTERFACE)
add_library(fogbot::curses ALIAS fogbot_curses)
target_include_directories(fogbot_curses SYSTEM INTERFACE ${CURSES_INCLUDE_DIRS})
target_link_libraries(fogbot_curses INTERFACE ${CURSES_LIBRARIES})

if(FOGBOT_TESTS)
  find_package(GTest REQUIRED)
endif()

# All fogbot code includes by path from the repository root: #include "protocol/codec.hpp".
add_library(fogbot_root_include INTERFACE)
add_library(fogbot::root_include ALIAS fogbot_root_include)
target_include_directories(fogbot_root_include INTERFACE ${PROJECT_SOURCE_DIR})

# CLI11 (libcli11-dev) is header-only; fogbot::cli (common/) is the one target that includes it.
find_path(FOGBOT_CLI11_INCLUDE CLI/CLI.hpp REQUIRED)
add_library(fogbot_cli11 INTERFACE)
add_library(fogbot::cli11 ALIAS fogbot_cli11)
target_include_directories(fogbot_cli11 SYSTEM INTERFACE ${FOGBOT_CLI11_INCLUDE})

find_package(nlohmann_json 3.10 REQUIRED)
add_library(fogbot::json ALIAS nlohmann_json::nlohmann_json)
