# SPDX-License-Identifier: Apache-2.0
# The cross build (EPCLUTCH_CORE_ONLY, preset cortex-m4): epclutch::core and the ECU step loop,
# and the same loop without the step as the baseline of the flash figure.
add_executable(ecu_step_loop step_loop.cpp)
target_link_libraries(ecu_step_loop PRIVATE epclutch_core)
add_executable(ecu_step_loop_float step_loop.cpp)
target_compile_definitions(ecu_step_loop_float PRIVATE EPCLUTCH_ECU_FLOAT)
target_link_libraries(ecu_step_loop_float PRIVATE epclutch_core)
add_executable(ecu_step_loop_predictive step_loop.cpp)
target_compile_definitions(ecu_step_loop_predictive PRIVATE EPCLUTCH_ECU_PREDICTIVE)
target_link_libraries(ecu_step_loop_predictive PRIVATE epclutch_core)
add_executable(ecu_step_loop_predictive_float step_loop.cpp)
target_compile_definitions(ecu_step_loop_predictive_float PRIVATE EPCLUTCH_ECU_PREDICTIVE EPCLUTCH_ECU_FLOAT)
target_link_libraries(ecu_step_loop_predictive_float PRIVATE epclutch_core)
add_executable(ecu_step_loop_ekf step_loop.cpp)
target_compile_definitions(ecu_step_loop_ekf PRIVATE EPCLUTCH_ECU_EKF)
target_link_libraries(ecu_step_loop_ekf PRIVATE epclutch_core)
add_executable(ecu_step_loop_ekf_float step_loop.cpp)
target_compile_definitions(ecu_step_loop_ekf_float PRIVATE EPCLUTCH_ECU_EKF EPCLUTCH_ECU_FLOAT)
target_link_libraries(ecu_step_loop_ekf_float PRIVATE epclutch_core)
add_executable(ecu_step_loop_predictive_ekf_float step_loop.cpp)
target_compile_definitions(ecu_step_loop_predictive_ekf_float PRIVATE EPCLUTCH_ECU_EKF EPCLUTCH_ECU_PREDICTIVE EPCLUTCH_ECU_FLOAT)
target_link_libraries(ecu_step_loop_predictive_ekf_float PRIVATE epclutch_core)
# the ECU of the header ecu-config wrote for the recommended design (ecu_params.hpp)
add_executable(ecu_step_loop_config_float step_loop.cpp)
target_compile_definitions(ecu_step_loop_config_float PRIVATE EPCLUTCH_ECU_CONFIG="${CMAKE_CURRENT_SOURCE_DIR}/ecu_params.hpp" EPCLUTCH_ECU_FLOAT)
target_link_libraries(ecu_step_loop_config_float PRIVATE epclutch_core)
add_executable(ecu_baseline step_loop.cpp)
target_compile_definitions(ecu_baseline PRIVATE EPCLUTCH_ECU_EMPTY)
target_link_libraries(ecu_baseline PRIVATE epclutch_core)  # nothing of it is referenced: the headers only
set_target_properties(ecu_step_loop ecu_step_loop_float ecu_step_loop_predictive ecu_step_loop_predictive_float ecu_step_loop_ekf
                      ecu_step_loop_ekf_float ecu_step_loop_predictive_ekf_float ecu_step_loop_config_float ecu_baseline
                      PROPERTIES SUFFIX ".elf")
