# SPDX-License-Identifier: Apache-2.0
cmake_minimum_required(VERSION 3.25)
project(epclutch VERSION 0.1.0 LANGUAGES CXX
        DESCRIPTION "Electropneumatic clutch actuator: model, switched control, adaptive observers, load fit")

option(EPCLUTCH_BUILD_TESTS "Build the tests" ON)
option(EPCLUTCH_BUILD_BENCH "Build the benchmarks" ON)
option(EPCLUTCH_BUILD_APPS "Build the epclutch CLI" ON)
option(EPCLUTCH_BUILD_PYTHON "Build the Python package (pybind11) under <build dir>/python" ON)
option(EPCLUTCH_WERROR "Treat warnings in the project's own code as errors" ON)
option(EPCLUTCH_CORE_ONLY "Build only epclutch::core and the ECU step loop (the cortex-m4 cross build)" OFF)
option(EPCLUTCH_FUZZ "Build only the libFuzzer targets of the parsers (the fuzz preset, clang)" OFF)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release)
endif()

include(GNUInstallDirs)
include(CMakePackageConfigHelpers)

find_package(Eigen3 3.4 REQUIRED NO_MODULE)

# Warnings for the project's own targets only (third-party headers come in as SYSTEM).
add_library(epclutch_warnings INTERFACE)
target_compile_options(epclutch_warnings INTERFACE
  -Wall -Wextra -Wpedantic -Wshadow -Wconversion -Wno-sign-conversion -Wnon-virtual-dtor
  -Wold-style-cast -Wcast-align -Wunused -Woverloaded-virtual -Wnull-dereference -Wdouble-promotion
  -Wno-restrict  # GCC 12 false positives in std::string concatenation (GCC bug 105651)
  $<$<BOOL:${EPCLUTCH_WERROR}>:-Werror>)

# ---------------------------------------------------------------------------
# The real-time core (issue: ECU core): physics, plant, control and estimation, built without
# exceptions and RTTI; it allocates nothing after construction (tests/control/test_no_allocation.cpp).
set(EPCLUTCH_CORE_SOURCES
  src/physics/load.cpp
  src/control/switched.cpp
  src/control/presets.cpp
  src/estimation/observer.cpp
  src/estimation/kalman.cpp
  src/plant/presets.cpp
  src/plant/plant.cpp)
add_library(epclutch_core STATIC ${EPCLUTCH_CORE_SOURCES})
add_library(epclutch::core ALIAS epclutch_core)
target_compile_features(epclutch_core PUBLIC cxx_std_20)
target_include_directories(epclutch_core PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(epclutch_core PRIVATE $<BUILD_INTERFACE:epclutch_warnings>)
target_compile_options(epclutch_core PRIVATE -fno-exceptions -fno-rtti)
set_target_properties(epclutch_core PROPERTIES POSITION_INDEPENDENT_CODE ON EXPORT_NAME core)

if(EPCLUTCH_CORE_ONLY)
  add_subdirectory(ecu)
  return()
endif()
if(EPCLUTCH_FUZZ)
  find_package(Boost 1.74 REQUIRED)
  find_package(tomlplusplus 3.3 REQUIRED)
  find_package(fmt 9 REQUIRED)
  find_package(CLI11 2.1 REQUIRED)
  add_subdirectory(tests/fuzz)
  return()
endif()

find_package(Boost 1.74 REQUIRED)
find_package(tomlplusplus 3.3 REQUIRED)
find_package(nlohmann_json 3.11 REQUIRED)
find_package(fmt 9 REQUIRED)
find_package(CLI11 2.1 REQUIRED)
find_package(Threads REQUIRED)
find_package(Ceres 2.1 REQUIRED)
find_package(ZLIB REQUIRED)  # the report's samples, deflated
# .mat logs (MATLAB v5, v7, v7.3) through Debian's libmatio-dev; without it .mat logs are refused
find_package(PkgConfig)
if(PkgConfig_FOUND)
  pkg_check_modules(MATIO IMPORTED_TARGET matio)
endif()

# The off-line floors, one library each, each linking only the floors below it (ARCHITECTURE.md:
# a floor that calls up or sideways does not link; test Floors.* scans the includes):
#   core (physics, plant, control, estimation: the real-time path) <- sim <- io <- epclutch (app:
#   the commands), which also links analysis (control, off-line) and identification, both on core.
function(epclutch_floor name)
  cmake_parse_arguments(F "" "" "SOURCES;PUBLIC;PRIVATE" ${ARGN})
  add_library(${name} STATIC ${F_SOURCES})
  target_compile_features(${name} PUBLIC cxx_std_20)
  target_include_directories(${name} PUBLIC
    $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
    $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
  target_link_libraries(${name} PUBLIC ${F_PUBLIC} PRIVATE $<BUILD_INTERFACE:epclutch_warnings> ${F_PRIVATE})
  set_target_properties(${name} PROPERTIES POSITION_INDEPENDENT_CODE ON)
endfunction()
epclutch_floor(epclutch_analysis SOURCES src/control/analysis.cpp PUBLIC epclutch_core Eigen3::Eigen)
epclutch_floor(epclutch_identification SOURCES src/identification/load_fit.cpp src/identification/model_fit.cpp src/identification/model_check.cpp src/identification/model_profile.cpp PUBLIC epclutch_core Eigen3::Eigen PRIVATE Ceres::ceres)
epclutch_floor(epclutch_sim
  SOURCES src/sim/reference.cpp src/sim/simulation.cpp src/sim/metrics.cpp src/sim/observe.cpp src/sim/bound.cpp src/sim/sampler.cpp
    src/sim/batch.cpp src/sim/batch_plant.cpp
  PUBLIC epclutch_core Eigen3::Eigen Boost::headers Threads::Threads)
# batched rollouts: the plant of several clutches a SIMD register at a time through Debian's
# libxsimd-dev (one lane at a time without it: the same numbers, slower); no contraction into
# fused multiply-adds, so that a lane rounds as the scalar plant does
# (header-only; its package's target names an xtl library that is headers too: the headers alone)
find_package(xsimd QUIET)
if(xsimd_FOUND)
  get_target_property(EPCLUTCH_XSIMD_INCLUDE xsimd INTERFACE_INCLUDE_DIRECTORIES)
  target_include_directories(epclutch_sim SYSTEM PRIVATE ${EPCLUTCH_XSIMD_INCLUDE})
  set_source_files_properties(src/sim/batch_plant.cpp PROPERTIES COMPILE_DEFINITIONS EPCLUTCH_HAVE_XSIMD COMPILE_OPTIONS -ffp-contract=off)
else()
  set_source_files_properties(src/sim/batch_plant.cpp PROPERTIES COMPILE_OPTIONS -ffp-contract=off)
  message(STATUS "xsimd not found (libxsimd-dev): the batched plant steps one lane at a time")
endif()
epclutch_floor(epclutch_io
  SOURCES
    src/io/errors.cpp
    src/io/csv.cpp
    src/io/csv_tokenizer.cpp
    src/io/log_plausibility.cpp
    src/io/log_options.cpp
    src/io/log_reader.cpp
    src/io/toml_reader.cpp
    src/io/schema.cpp
    src/io/requirements.cpp
    src/io/kind_keys.cpp
    src/io/observer_table.cpp
    src/io/controller_table.cpp
    src/io/scenario.cpp
    src/io/load_table.cpp
    src/io/scenario_writer.cpp
    src/io/campaign.cpp
    src/io/campaign_vary.cpp
    src/io/tune_file.cpp
    src/io/runs_csv.cpp
    src/io/output.cpp
    src/io/atomic_file.cpp
    src/io/campaign_journal.cpp
    src/io/steps_csv.cpp
  PUBLIC epclutch_sim
  PRIVATE tomlplusplus::tomlplusplus nlohmann_json::nlohmann_json fmt::fmt)
# scenarios by name (io::find_input_file): the source tree's, after EPCLUTCH_SCENARIOS_PATH
target_compile_definitions(epclutch_io PRIVATE EPCLUTCH_SCENARIOS_DIR="${PROJECT_SOURCE_DIR}/scenarios")
# the commands (app): the library users and the front-ends link
epclutch_floor(epclutch
  SOURCES
    src/app/campaign.cpp
    src/app/campaign_results.cpp
    src/app/sensitivity.cpp
    src/app/commands.cpp
    src/app/simulate.cpp
    src/app/curves.cpp
    src/app/presets.cpp
    src/app/analyze.cpp
    src/app/observe.cpp
    src/app/identify.cpp
    src/app/identify_model.cpp
    src/app/epsilon_cache.cpp
    src/app/identify_uncertainty.cpp
    src/app/compare.cpp
    src/app/report.cpp
    src/app/report_campaign.cpp
    src/app/report_steps.cpp
    src/app/report_samples.cpp
    src/app/tune.cpp
    src/app/tune_output.cpp
    src/app/ecu_config.cpp
  PUBLIC epclutch_io epclutch_analysis epclutch_identification
  PRIVATE nlohmann_json::nlohmann_json fmt::fmt Ceres::ceres ZLIB::ZLIB)
# the optimisers of `epclutch tune`: pagmo (CMA-ES) and NLopt (Nelder-Mead), Debian's
# libpagmo-dev and libnlopt-cxx-dev; a build without one refuses its method with that name
# The sanitizer build leaves pagmo out: its CMA-ES holds Eigen matrices that libpagmo allocates
# with glibc's malloc and that the code inlined here frees, which Eigen under AddressSanitizer
# frees as its own aligned blocks (Eigen turns off its malloc-is-aligned assumption there): a
# report of the mismatch, not of a fault. The release build is consistent and tests it.
option(EPCLUTCH_WITH_PAGMO "Link pagmo for tune's CMA-ES" ON)
if(EPCLUTCH_WITH_PAGMO)
  find_package(Pagmo QUIET)
endif()
find_package(NLopt QUIET)
if(Pagmo_FOUND)
  target_link_libraries(epclutch PRIVATE Pagmo::pagmo)
  target_compile_definitions(epclutch PRIVATE EPCLUTCH_HAVE_PAGMO)
else()
  message(STATUS "pagmo not found (libpagmo-dev) or EPCLUTCH_WITH_PAGMO off: epclutch tune without method = \"cmaes\"")
endif()
if(NLopt_FOUND)
  target_link_libraries(epclutch PRIVATE NLopt::nlopt)
  target_compile_definitions(epclutch PRIVATE EPCLUTCH_HAVE_NLOPT)
else()
  message(STATUS "NLopt not found (libnlopt-cxx-dev): epclutch tune without method = \"nelder-mead\"")
endif()
add_library(epclutch::epclutch ALIAS epclutch)
set_target_properties(epclutch PROPERTIES POSITION_INDEPENDENT_CODE ON EXPORT_NAME epclutch)
# compare finds the thesis experiments' scenario files here (or in $EPCLUTCH_SCENARIOS)
set_source_files_properties(src/app/compare.cpp PROPERTIES COMPILE_DEFINITIONS
  "EPCLUTCH_SOURCE_SCENARIOS=\"${PROJECT_SOURCE_DIR}/scenarios\";EPCLUTCH_INSTALLED_SCENARIOS=\"${CMAKE_INSTALL_FULL_DATADIR}/epclutch/scenarios\"")
# report inlines plotly.js: Debian's python3-plotly bundles it (found at run time otherwise)
find_file(EPCLUTCH_PLOTLY_JS_FILE NAMES plotly.js plotly.min.js PATHS /usr/share/python3-plotly /usr/share/javascript/plotly NO_DEFAULT_PATH)
if(EPCLUTCH_PLOTLY_JS_FILE)
  set_property(SOURCE src/app/report.cpp APPEND PROPERTY COMPILE_DEFINITIONS "EPCLUTCH_PLOTLY_JS=\"${EPCLUTCH_PLOTLY_JS_FILE}\"")
endif()
if(MATIO_FOUND)
  target_link_libraries(epclutch_io PRIVATE PkgConfig::MATIO)
  target_compile_definitions(epclutch_io PRIVATE EPCLUTCH_HAVE_MATIO)
  message(STATUS "epclutch: .mat logs through libmatio ${MATIO_VERSION}")
else()
  message(WARNING "epclutch: libmatio not found (apt-get install libmatio-dev): .mat logs will be refused")
endif()

if(EPCLUTCH_BUILD_APPS)
  add_subdirectory(apps/epclutch)
endif()

if(EPCLUTCH_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()

if(EPCLUTCH_BUILD_BENCH)
  add_subdirectory(bench)
endif()

if(EPCLUTCH_BUILD_PYTHON AND EPCLUTCH_BUILD_APPS)
  add_subdirectory(python)
endif()

if(EPCLUTCH_BUILD_APPS)
  add_subdirectory(examples)
endif()

# ---------------------------------------------------------------------------
# Install and package config: find_package(epclutch) gives epclutch::epclutch.
install(TARGETS epclutch_core epclutch_analysis epclutch_identification epclutch_sim epclutch_io epclutch EXPORT epclutchTargets
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
  RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(DIRECTORY include/epclutch DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(EXPORT epclutchTargets NAMESPACE epclutch:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/epclutch)
configure_package_config_file(cmake/epclutchConfig.cmake.in
  ${CMAKE_CURRENT_BINARY_DIR}/epclutchConfig.cmake
  INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/epclutch)
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/epclutchConfigVersion.cmake
  COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/epclutchConfig.cmake ${CMAKE_CURRENT_BINARY_DIR}/epclutchConfigVersion.cmake
  DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/epclutch)
install(DIRECTORY scenarios/ DESTINATION ${CMAKE_INSTALL_DATADIR}/epclutch/scenarios)
