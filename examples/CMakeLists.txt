# SPDX-License-Identifier: Apache-2.0
# The numbered examples, C++ and Python, each run by CTest (label examples).
foreach(name 01_simulate_main_job 02_observe_a_log 03_fit_the_load 04_compare_controllers)
  add_executable(example_${name} ${name}.cpp)
  target_link_libraries(example_${name} PRIVATE epclutch::epclutch epclutch_warnings)
  target_compile_definitions(example_${name} PRIVATE EPCLUTCH_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
endforeach()

if(EPCLUTCH_BUILD_TESTS)
  set(log ${CMAKE_CURRENT_BINARY_DIR}/truck-log/trace.csv)
  set(alog ${CMAKE_CURRENT_BINARY_DIR}/appendix-a-log/trace.csv)
  add_test(NAME examples.make_logs COMMAND ${CMAKE_COMMAND} -E env
    sh -c "$<TARGET_FILE:epclutch_cli> simulate ${PROJECT_SOURCE_DIR}/scenarios/thesis-ch5-truck-log.toml --out ${CMAKE_CURRENT_BINARY_DIR}/truck-log --force --quiet && $<TARGET_FILE:epclutch_cli> simulate ${PROJECT_SOURCE_DIR}/scenarios/thesis-appendix-a-log.toml --out ${CMAKE_CURRENT_BINARY_DIR}/appendix-a-log --force --quiet")
  set_tests_properties(examples.make_logs PROPERTIES FIXTURES_SETUP example_logs LABELS examples)
  add_test(NAME examples.cpp.01_simulate_main_job COMMAND example_01_simulate_main_job)
  add_test(NAME examples.cpp.02_observe_a_log COMMAND example_02_observe_a_log ${log})
  add_test(NAME examples.cpp.03_fit_the_load COMMAND example_03_fit_the_load ${alog})
  add_test(NAME examples.cpp.04_compare_controllers COMMAND example_04_compare_controllers)
  set_tests_properties(examples.cpp.02_observe_a_log examples.cpp.03_fit_the_load PROPERTIES FIXTURES_REQUIRED example_logs)
  set_tests_properties(examples.cpp.01_simulate_main_job examples.cpp.02_observe_a_log examples.cpp.03_fit_the_load
    examples.cpp.04_compare_controllers PROPERTIES LABELS examples)
  if(TARGET epclutch_python)
    foreach(name 01_simulate_main_job 02_observe_a_log 03_fit_the_load 04_compare_controllers)
      add_test(NAME examples.python.${name} COMMAND ${Python_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/${name}.py
        WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
      set_tests_properties(examples.python.${name} PROPERTIES LABELS examples
        ENVIRONMENT "PYTHONPATH=${PROJECT_BINARY_DIR}/python;MPLBACKEND=Agg")
    endforeach()
  endif()
endif()
