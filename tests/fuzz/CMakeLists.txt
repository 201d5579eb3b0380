# SPDX-License-Identifier: Apache-2.0
# The fuzz build (preset fuzz: clang, libFuzzer, ASan + UBSan): the parsers (scenario, log,
# --set, the command line's options, campaigns, tune files) and what they validate against, without the simulation, the fit or the apps. tools/fuzz.sh runs it.
set(root ${PROJECT_SOURCE_DIR})
add_library(epclutch_fuzzlib STATIC
  ${root}/src/sim/reference.cpp ${root}/src/io/errors.cpp ${root}/src/io/csv.cpp ${root}/src/io/log_options.cpp ${root}/src/io/csv_tokenizer.cpp ${root}/src/io/log_plausibility.cpp
  ${root}/apps/epclutch/options.cpp ${root}/src/io/toml_reader.cpp ${root}/src/io/schema.cpp ${root}/src/io/requirements.cpp ${root}/src/io/kind_keys.cpp ${root}/src/io/observer_table.cpp ${root}/src/io/controller_table.cpp ${root}/src/io/scenario.cpp ${root}/src/io/load_table.cpp ${root}/src/io/scenario_writer.cpp
  ${root}/src/io/campaign.cpp ${root}/src/io/campaign_vary.cpp ${root}/src/io/tune_file.cpp ${root}/src/sim/sampler.cpp)
target_include_directories(epclutch_fuzzlib PUBLIC ${root}/include)
target_link_libraries(epclutch_fuzzlib PUBLIC epclutch_core Eigen3::Eigen Boost::headers tomlplusplus::tomlplusplus fmt::fmt CLI11::CLI11)
foreach(t scenario log_csv set options campaign tune)
  add_executable(fuzz_${t} fuzz_${t}.cpp)
  target_compile_definitions(fuzz_${t} PRIVATE EPCLUTCH_SCENARIOS_DIR="${root}/scenarios")
  target_link_libraries(fuzz_${t} PRIVATE epclutch_fuzzlib)
  target_link_options(fuzz_${t} PRIVATE -fsanitize=fuzzer)
endforeach()
