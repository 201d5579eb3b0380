# SPDX-License-Identifier: Apache-2.0
find_package(benchmark REQUIRED)
add_executable(epclutch_bench bench_plant.cpp bench_control.cpp bench_observer.cpp bench_identify.cpp bench_loop.cpp bench_predictive.cpp bench_campaign.cpp bench_logs.cpp bench_tune.cpp)
target_link_libraries(epclutch_bench PRIVATE epclutch::epclutch epclutch_warnings benchmark::benchmark)
target_compile_definitions(epclutch_bench PRIVATE EPCLUTCH_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
if(MATIO_FOUND)
  target_link_libraries(epclutch_bench PRIVATE PkgConfig::MATIO)
  target_compile_definitions(epclutch_bench PRIVATE EPCLUTCH_HAVE_MATIO)
endif()

add_executable(ecu_step_count ecu_step_count.cpp)
target_link_libraries(ecu_step_count PRIVATE epclutch::epclutch epclutch_warnings)
target_compile_definitions(ecu_step_count PRIVATE EPCLUTCH_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
