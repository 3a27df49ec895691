cmake_minimum_required(VERSION 3.25)
project(auvsil VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
# Every binary lands in <build>/bin so tools/sil.sh finds it.
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)

option(AUVSIL_BUILD_TESTS "Build the GoogleTest suites" ON)
option(AUVSIL_BUILD_JAVA "Build the Java LCM types jar for lcm-spy" ON)
# libFuzzer targets (test/fuzz, docs/fuzzing.md): needs clang; preset fuzz sets the flags.
option(AUVSIL_FUZZ "Build the fuzz targets as libFuzzer fuzzers (clang)" OFF)

add_compile_options(-Wall -Wextra -Wpedantic)

# ---- dependencies ----------------------------------------------------------
# LCM comes from the PyPI wheel in the project virtualenv (tools/bootstrap.sh).
set(AUVSIL_VENV "${PROJECT_SOURCE_DIR}/.venv" CACHE PATH "Project virtualenv with the lcm wheel")
file(GLOB _lcm_cfg_dirs "${AUVSIL_VENV}/lib/python3*/site-packages/lib/lcm/cmake")
find_package(lcm 1.5.3 REQUIRED CONFIG HINTS ${_lcm_cfg_dirs})
get_target_property(_lcm_so lcm IMPORTED_LOCATION_RELEASE)
get_filename_component(AUVSIL_LCM_LIBDIR "${_lcm_so}" DIRECTORY)
# Binaries find liblcm.so in the virtualenv without LD_LIBRARY_PATH.
set(CMAKE_BUILD_RPATH "${AUVSIL_LCM_LIBDIR}")
set(CMAKE_INSTALL_RPATH "${AUVSIL_LCM_LIBDIR}")

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(yaml-cpp REQUIRED)
# OpenCV: Debian's core, imgproc and imgcodecs -dev packages ship no CMake
# config (only the full libopencv-dev does), so find the three modules directly.
find_package(OpenCV QUIET COMPONENTS core imgproc imgcodecs)
if(NOT OpenCV_FOUND)
  find_path(OpenCV_INCLUDE_DIR opencv2/core.hpp PATH_SUFFIXES opencv4 REQUIRED)
  find_path(OpenCV_ARCH_INCLUDE_DIR opencv2/cvconfig.h
            PATHS /usr/include/${CMAKE_LIBRARY_ARCHITECTURE} PATH_SUFFIXES opencv4)
  set(OpenCV_INCLUDE_DIRS ${OpenCV_INCLUDE_DIR})
  if(OpenCV_ARCH_INCLUDE_DIR)
    list(APPEND OpenCV_INCLUDE_DIRS ${OpenCV_ARCH_INCLUDE_DIR})
  endif()
  set(OpenCV_LIBS "")
  foreach(m core imgproc imgcodecs)
    find_library(OpenCV_${m}_LIBRARY opencv_${m} REQUIRED)
    list(APPEND OpenCV_LIBS ${OpenCV_${m}_LIBRARY})
  endforeach()
  message(STATUS "OpenCV modules: ${OpenCV_LIBS}")
endif()
add_library(auvsil_opencv INTERFACE)
target_include_directories(auvsil_opencv SYSTEM INTERFACE ${OpenCV_INCLUDE_DIRS})
target_link_libraries(auvsil_opencv INTERFACE ${OpenCV_LIBS})
find_package(Threads REQUIRED)

if(AUVSIL_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  include(GoogleTest)
endif()

# ---- the product -----------------------------------------------------------
add_subdirectory(lcmtypes)
# Components are added as they exist, so each can grow on its own.
foreach(component common vehicle plant sensors gnc cas)
  if(EXISTS ${PROJECT_SOURCE_DIR}/${component}/CMakeLists.txt)
    add_subdirectory(${component})
  endif()
endforeach()
# Programs that assemble components (above them; docs/design.md "Layers").
add_subdirectory(apps)
if(AUVSIL_BUILD_TESTS AND EXISTS ${PROJECT_SOURCE_DIR}/test/CMakeLists.txt)
  add_subdirectory(test)
endif()
# The fuzz targets: fuzzers with AUVSIL_FUZZ, else corpus replays in ctest.
if(AUVSIL_FUZZ OR AUVSIL_BUILD_TESTS)
  add_subdirectory(test/fuzz)
endif()
