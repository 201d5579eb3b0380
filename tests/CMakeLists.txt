# SPDX-License-Identifier: Apache-2.0
find_package(GTest REQUIRED)
find_package(rapidcheck REQUIRED)
include(GoogleTest)
add_executable(epclutch_tests
  physics/test_pressure_ratio.cpp
  physics/test_valve_flow.cpp
  physics/test_friction.cpp
  physics/test_load.cpp
  plant/test_model.cpp
  plant/test_integrators.cpp
  plant/test_valves_sensors.cpp
  sim/test_simulation.cpp
  sim/test_bound.cpp
  sim/test_sampler.cpp
  sim/test_float_core.cpp
  sim/test_robust_adaptation.cpp
  sim/test_faults.cpp
  sim/test_new_kind.cpp
  sim/test_actuator.cpp
  sim/test_observe.cpp
  sim/test_requirements.cpp
  sim/test_batch.cpp
  io/test_csv.cpp
  io/test_scenario.cpp
  io/test_load_table.cpp
  io/test_kind_keys.cpp
  io/test_output.cpp
  io/test_campaign.cpp
  app/test_campaign.cpp
  app/test_sensitivity.cpp
  app/test_tune.cpp
  app/test_ecu_config.cpp
  app/test_identify_intervals.cpp
  control/test_switched.cpp
  control/test_analysis.cpp
  control/test_pd_pwm.cpp
  control/test_predictive.cpp
  estimation/test_velocity_filter.cpp
  estimation/test_observer.cpp
  estimation/test_kalman.cpp
  identification/test_load_fit.cpp
  identification/test_model_fit.cpp
  test_floors.cpp)
target_link_libraries(epclutch_tests PRIVATE epclutch::epclutch epclutch_warnings GTest::gtest_main rapidcheck_gtest rapidcheck nlohmann_json::nlohmann_json
  tomlplusplus::tomlplusplus)
# a kind declared only in a test goes through the io floor's generic reader and writer (src/io/kind_schema.hpp)
target_include_directories(epclutch_tests PRIVATE ${PROJECT_SOURCE_DIR}/src)
target_compile_definitions(epclutch_tests PRIVATE EPCLUTCH_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
gtest_discover_tests(epclutch_tests DISCOVERY_TIMEOUT 60)

# Allocation counting replaces the global operator new: a binary of its own.
add_executable(epclutch_alloc_tests control/test_no_allocation.cpp)
target_link_libraries(epclutch_alloc_tests PRIVATE epclutch::epclutch epclutch_warnings GTest::gtest_main)
# the replaced operator new/delete pair is malloc/free; GCC cannot see that through inlining
target_compile_options(epclutch_alloc_tests PRIVATE -Wno-mismatched-new-delete)
target_compile_definitions(epclutch_alloc_tests PRIVATE EPCLUTCH_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
gtest_discover_tests(epclutch_alloc_tests DISCOVERY_TIMEOUT 60)

if(EPCLUTCH_BUILD_APPS)
  add_executable(epclutch_acceptance acceptance/test_cli.cpp acceptance/test_logs.cpp acceptance/test_ecu.cpp)
  target_link_libraries(epclutch_acceptance PRIVATE epclutch::epclutch epclutch_warnings GTest::gtest_main)
  if(MATIO_FOUND)  # the .mat tests write v7.3 and v5 files with matio itself
    target_link_libraries(epclutch_acceptance PRIVATE PkgConfig::MATIO)
    target_compile_definitions(epclutch_acceptance PRIVATE EPCLUTCH_HAVE_MATIO)
  endif()
  target_compile_definitions(epclutch_acceptance PRIVATE
    EPCLUTCH_CLI="$<TARGET_FILE:epclutch_cli>" EPCLUTCH_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  add_dependencies(epclutch_acceptance epclutch_cli)
  gtest_discover_tests(epclutch_acceptance DISCOVERY_TIMEOUT 60 PROPERTIES LABELS acceptance)
endif()

# The ECU program on the host (ecu/replay.cpp) built with headers `epclutch ecu-config` wrote: the
# one the ECU example builds with (ecu/ecu_params.hpp, the recommended design; checked to be what
# ecu-config writes now) and one written at build time for the thesis's Chapter 6 design. Each
# gives the commands, modes and estimates of simulate's trace of its scenario, bit for bit.
if(EPCLUTCH_BUILD_APPS)
  set(ecu_thesis_header ${CMAKE_CURRENT_BINARY_DIR}/ecu_params_thesis_ch6.hpp)
  add_custom_command(OUTPUT ${ecu_thesis_header}
                     COMMAND epclutch_cli ecu-config ${PROJECT_SOURCE_DIR}/scenarios/thesis-ch6-observer-dual-mode.toml --out ${ecu_thesis_header}
                     DEPENDS epclutch_cli ${PROJECT_SOURCE_DIR}/scenarios/thesis-ch6-observer-dual-mode.toml
                     COMMENT "epclutch ecu-config thesis-ch6-observer-dual-mode")
  foreach(design thesis recommended)
    add_executable(ecu_replay_${design} ${PROJECT_SOURCE_DIR}/ecu/replay.cpp)
    target_link_libraries(ecu_replay_${design} PRIVATE epclutch::epclutch epclutch_warnings)
  endforeach()
  target_sources(ecu_replay_thesis PRIVATE ${ecu_thesis_header})
  target_compile_definitions(ecu_replay_thesis PRIVATE EPCLUTCH_ECU_CONFIG="${ecu_thesis_header}")
  target_compile_definitions(ecu_replay_recommended PRIVATE EPCLUTCH_ECU_CONFIG="${PROJECT_SOURCE_DIR}/ecu/ecu_params.hpp")
  foreach(row "thesis;thesis-ch6-observer-dual-mode" "recommended;epclutch-recommended")
    list(GET row 0 design)
    list(GET row 1 scenario)
    set(run ${CMAKE_CURRENT_BINARY_DIR}/ecu_replay_${design}_run)
    add_test(NAME ecu.replay.${design}
             COMMAND sh -c "rm -rf '${run}' && '$<TARGET_FILE:epclutch_cli>' simulate '${PROJECT_SOURCE_DIR}/scenarios/${scenario}.toml' --out '${run}' --quiet && '$<TARGET_FILE:ecu_replay_${design}>' '${run}/trace.csv'")
    set_tests_properties(ecu.replay.${design} PROPERTIES LABELS acceptance TIMEOUT 300)
  endforeach()
  add_test(NAME ecu.config.current
           COMMAND sh -c "'$<TARGET_FILE:epclutch_cli>' ecu-config '${PROJECT_SOURCE_DIR}/scenarios/epclutch-recommended.toml' --out '${CMAKE_CURRENT_BINARY_DIR}/ecu_params_now.hpp' && cmp '${CMAKE_CURRENT_BINARY_DIR}/ecu_params_now.hpp' '${PROJECT_SOURCE_DIR}/ecu/ecu_params.hpp' || { echo 'ecu/ecu_params.hpp is not what ecu-config writes now: epclutch ecu-config scenarios/epclutch-recommended.toml --out ecu/ecu_params.hpp'; exit 1; }")
  set_tests_properties(ecu.config.current PROPERTIES LABELS acceptance)
endif()

# The fuzz targets' seed corpus (and every regression input) replayed with the normal compiler
# on every run (tests/fuzz/; the libFuzzer campaign itself is tools/fuzz.sh).
foreach(t scenario log_csv set options campaign tune)
  add_executable(fuzz_replay_${t} fuzz/fuzz_${t}.cpp fuzz/replay_main.cpp)
  target_compile_definitions(fuzz_replay_${t} PRIVATE EPCLUTCH_SCENARIOS_DIR="${PROJECT_SOURCE_DIR}/scenarios")
  target_link_libraries(fuzz_replay_${t} PRIVATE epclutch::epclutch)
  if(t STREQUAL "options")
    target_sources(fuzz_replay_${t} PRIVATE ${PROJECT_SOURCE_DIR}/apps/epclutch/options.cpp)
    target_link_libraries(fuzz_replay_${t} PRIVATE CLI11::CLI11)
  endif()
  add_test(NAME fuzz.replay.${t} COMMAND fuzz_replay_${t} ${CMAKE_CURRENT_SOURCE_DIR}/fuzz/corpus/${t})
  set_tests_properties(fuzz.replay.${t} PROPERTIES LABELS fuzz)
endforeach()

# Golden results: every scenario's trace and metrics, byte for byte (tools/golden.py). Release
# only: another optimisation level may round differently.
if(EPCLUTCH_BUILD_APPS AND CMAKE_BUILD_TYPE STREQUAL "Release")
  add_test(NAME golden.scenarios
           COMMAND ${Python_EXECUTABLE} ${PROJECT_SOURCE_DIR}/tools/golden.py $<TARGET_FILE:epclutch_cli>)
  set_tests_properties(golden.scenarios PROPERTIES LABELS acceptance TIMEOUT 600)
endif()

# Every source file names its license (LICENSE, Apache-2.0) in an SPDX line.
add_test(NAME license.spdx COMMAND ${Python_EXECUTABLE} ${PROJECT_SOURCE_DIR}/tools/spdx.py ${PROJECT_SOURCE_DIR})
set_tests_properties(license.spdx PROPERTIES SKIP_RETURN_CODE 77)

# The floors link only downward: each floor's library linked whole (every object, not only those
# something calls) into an empty program beside the floors below it. An upward or sideways call
# is an undefined reference, and the build fails.
foreach(floor epclutch_analysis epclutch_identification epclutch_sim epclutch_io epclutch)
  add_executable(floor_link_${floor} floors/empty_main.cpp)
  target_link_libraries(floor_link_${floor} PRIVATE "$<LINK_LIBRARY:WHOLE_ARCHIVE,${floor}>")
endforeach()
