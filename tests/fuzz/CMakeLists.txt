# The decoder fuzz target (decoder_fuzz.cpp) with AddressSanitizer and UndefinedBehaviorSanitizer.
# Only the decoders (and the generated DDS types, whose CDR deserializers are the DDS edge) are
# compiled instrumented, so that the sanitizer build stays a dozen files; everything else links
# from the normal libraries (an object of theirs defining the same symbols is never pulled in).
set(fuzz_instrumented
  ${PROJECT_SOURCE_DIR}/io/plan_json.cpp
  ${PROJECT_SOURCE_DIR}/io/model_json.cpp
  ${PROJECT_SOURCE_DIR}/io/planner_config_json.cpp
  ${PROJECT_SOURCE_DIR}/io/scenario_json.cpp
  ${PROJECT_SOURCE_DIR}/io/episode_log.cpp
  ${PROJECT_SOURCE_DIR}/trainer/train_config.cpp
  ${PROJECT_SOURCE_DIR}/core/planner/request_validation.cpp
  ${PROJECT_SOURCE_DIR}/service/json_limits.cpp
  ${PROJECT_SOURCE_DIR}/service/predict_request.cpp
  ${PROJECT_SOURCE_DIR}/wire/model_ref.cpp
  ${PROJECT_SOURCE_DIR}/service/service_config.cpp
  ${PROJECT_SOURCE_DIR}/io/wire_json.cpp
  ${PROJECT_SOURCE_DIR}/wire/dds_convert.cpp)
set(fuzz_dds_types ${PROJECT_BINARY_DIR}/idl/gen/idl/drcmpc.cxx
                   ${PROJECT_BINARY_DIR}/idl/gen/idl/drcmpcPubSubTypes.cxx)
set_source_files_properties(${fuzz_dds_types} PROPERTIES GENERATED TRUE COMPILE_OPTIONS -w)
add_executable(decoder_fuzz decoder_fuzz.cpp ${fuzz_instrumented} ${fuzz_dds_types})
add_dependencies(decoder_fuzz drcmpc_dds_types)  # fastddsgen runs first
target_compile_options(decoder_fuzz PRIVATE -O1 -g -fno-omit-frame-pointer
                                            -fsanitize=address,undefined -fno-sanitize-recover=all)
target_link_options(decoder_fuzz PRIVATE -fsanitize=address,undefined)
target_link_libraries(decoder_fuzz PRIVATE drcmpc_trainer drcmpc_io drcmpc_wire drcmpc_core
                                           nlohmann_json::nlohmann_json)
# In the normal suite (scripts/test.sh): 60,000 mutations over the committed seed corpus, seed 1
# (a count, not a time: the same inputs on every machine and at any load; about 10 s of CPU, 17 s
# of wall time at load 5 on 2 cores). The run fails if a decoder got none.
add_test(NAME fuzz.decoders
         COMMAND decoder_fuzz ${CMAKE_CURRENT_SOURCE_DIR}/corpus 60000 1
         WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
set_tests_properties(fuzz.decoders PROPERTIES TIMEOUT 300 ENVIRONMENT
  "ASAN_OPTIONS=detect_leaks=1:abort_on_error=1;UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1")
