# SPDX-License-Identifier: Apache-2.0
add_executable(epclutch_cli main.cpp options.cpp run.cpp cmd_simulate.cpp cmd_load_curve.cpp cmd_presets.cpp cmd_keys.cpp cmd_analyze.cpp cmd_observe.cpp cmd_bound.cpp cmd_identify.cpp cmd_campaign.cpp cmd_tune.cpp cmd_compare.cpp cmd_report.cpp cmd_ecu_config.cpp)
target_compile_definitions(epclutch_cli PRIVATE EPCLUTCH_VERSION="${PROJECT_VERSION}")
set_target_properties(epclutch_cli PROPERTIES OUTPUT_NAME epclutch RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
target_link_libraries(epclutch_cli PRIVATE epclutch::epclutch epclutch_warnings CLI11::CLI11 fmt::fmt nlohmann_json::nlohmann_json)
install(TARGETS epclutch_cli RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
