# BloodLB: a custom LAMMPS (Debian's 29 Sep 2021 update 2 source) with USER-BLOODLB compiled in.
cmake_minimum_required(VERSION 3.16)
project(bloodlb LANGUAGES CXX)

set(LAMMPS_SOURCE_TREE "" CACHE PATH "Unpacked LAMMPS source tree (scripts/get-lammps.sh prints it)")
if(NOT EXISTS "${LAMMPS_SOURCE_TREE}/cmake/CMakeLists.txt")
  message(FATAL_ERROR "LAMMPS_SOURCE_TREE='${LAMMPS_SOURCE_TREE}' is not a LAMMPS source tree; run 'make' instead")
endif()
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "" FORCE)
endif()
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})

set(BLOODLB_PKG_DIR ${CMAKE_CURRENT_SOURCE_DIR}/src/USER-BLOODLB)
set(BLOODLB_ARCH_FLAGS "-march=native" CACHE STRING "Architecture flags for the package's hot loops")
# make sanitize: AddressSanitizer + UndefinedBehaviorSanitizer on our code only (the package's
# styles, the core, the tests and tools); LAMMPS's own sources stay uninstrumented, which ASan
# allows as long as the executable links its runtime
option(BLOODLB_SANITIZE "Build the package, its core and tests with -fsanitize=address,undefined" OFF)
set(BLOODLB_SANITIZE_COMPILE "")
if(BLOODLB_SANITIZE)
  # undefined behaviour traps (SIGILL), which ASan reports with a stack into its log file: UBSan's
  # own messages ignore log_path when combined with ASan
  set(BLOODLB_SANITIZE_COMPILE -g -fsanitize=address,undefined -fsanitize-undefined-trap-on-error
      -fno-omit-frame-pointer)
endif()

# The LAMMPS-free core: lattice, kernels, Lees-Edwards geometry (tested on its own).
add_subdirectory(src/USER-BLOODLB/core)

# LAMMPS itself, configured for this package. Styles are registered before LAMMPS's own
# CMakeLists runs, so they land in the generated style headers like any bundled package.
set(BUILD_MPI ON CACHE BOOL "" FORCE)
set(BUILD_OMP OFF CACHE BOOL "" FORCE)
set(PKG_MOLECULE ON CACHE BOOL "" FORCE)
set(PKG_LATBOLTZ ON CACHE BOOL "" FORCE)
set(LAMMPS_EXCEPTIONS OFF CACHE BOOL "" FORCE)
set(ENABLE_TESTING OFF CACHE BOOL "" FORCE)
set(DOWNLOAD_POTENTIALS OFF CACHE BOOL "" FORCE)
set(FFT KISS CACHE STRING "" FORCE)
set(WITH_JPEG OFF CACHE BOOL "" FORCE)
set(WITH_PNG OFF CACHE BOOL "" FORCE)
set(WITH_FFMPEG OFF CACHE BOOL "" FORCE)
list(APPEND CMAKE_MODULE_PATH ${LAMMPS_SOURCE_TREE}/cmake/Modules)
include(StyleHeaderUtils)
RegisterStyles(${BLOODLB_PKG_DIR})
add_subdirectory(${LAMMPS_SOURCE_TREE}/cmake lammps)

file(GLOB BLOODLB_STYLE_SOURCES CONFIGURE_DEPENDS ${BLOODLB_PKG_DIR}/[^.]*.cpp)
target_sources(lammps PRIVATE ${BLOODLB_STYLE_SOURCES})
target_include_directories(lammps PRIVATE ${BLOODLB_PKG_DIR})
target_link_libraries(lammps PRIVATE bloodlb_core)
# our style headers (included by modify.cpp etc.) use C++17
set_target_properties(lammps lmp PROPERTIES CXX_STANDARD 17 CXX_STANDARD_REQUIRED ON)
# source properties are per directory: they must be set where the lammps target lives
if(BLOODLB_SANITIZE)
  set(BLOODLB_STYLE_COMPILE "${BLOODLB_SANITIZE_COMPILE}")
else()
  set(BLOODLB_STYLE_COMPILE "-O3;${BLOODLB_ARCH_FLAGS}")
endif()
set_source_files_properties(${BLOODLB_STYLE_SOURCES} TARGET_DIRECTORY lammps PROPERTIES
                            COMPILE_OPTIONS "${BLOODLB_STYLE_COMPILE}")

enable_testing()
add_subdirectory(unittest)
add_subdirectory(tools/mesh)
# the paper's NP diffusion correlation from the command line (tools/np_correlation.py --cli)
add_executable(np_correlation_cli tools/np_correlation_cli.cpp)
target_link_libraries(np_correlation_cli PRIVATE bloodlb_core)
add_subdirectory(bench)

if(BLOODLB_SANITIZE)
  foreach(t bloodlb_core test_core rbc_mesh np_correlation_cli)
    target_compile_options(${t} PRIVATE ${BLOODLB_SANITIZE_COMPILE})
  endforeach()
  # every executable linking the core or liblammps (lmp, the force-style tests) gets the
  # sanitizer runtimes; a static library's private link options do not reach them
  target_link_options(bloodlb_core INTERFACE -fsanitize=address,undefined)
  target_link_options(lammps INTERFACE -fsanitize=address,undefined)
endif()
