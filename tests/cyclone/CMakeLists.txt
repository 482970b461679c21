# A second DDS vendor against the real service: drcmpc-cyclone-client, a C program on Eclipse
# Cyclone DDS whose types Cyclone's idlc generates from the service's own idl/drcmpc.idl, and
# the test that runs it against drcmpc-service (Fast DDS) on loopback (cyclone_interop_test.cpp).
enable_language(C)
find_package(CycloneDDS REQUIRED)  # cyclonedds-dev (scripts/packages.txt)
find_program(CYCLONE_IDLC idlc REQUIRED)  # cyclonedds-tools

set(cyclone_gen_dir ${CMAKE_CURRENT_BINARY_DIR}/gen)
add_custom_command(
  OUTPUT ${cyclone_gen_dir}/drcmpc.c ${cyclone_gen_dir}/drcmpc.h
  COMMAND ${CMAKE_COMMAND} -E make_directory ${cyclone_gen_dir}
  # -x final: the extensibility fastddsgen gives every struct (Cyclone's default, said aloud).
  COMMAND ${CYCLONE_IDLC} -l c -x final -o ${cyclone_gen_dir} ${PROJECT_SOURCE_DIR}/idl/drcmpc.idl
  DEPENDS ${PROJECT_SOURCE_DIR}/idl/drcmpc.idl
  COMMENT "idlc (Cyclone DDS) idl/drcmpc.idl"
  VERBATIM)

add_executable(drcmpc-cyclone-client cyclone_client.c ${cyclone_gen_dir}/drcmpc.c)
set_target_properties(drcmpc-cyclone-client PROPERTIES C_STANDARD 11 C_STANDARD_REQUIRED ON)
target_include_directories(drcmpc-cyclone-client PRIVATE ${cyclone_gen_dir})
target_link_libraries(drcmpc-cyclone-client PRIVATE CycloneDDS::ddsc m)

add_executable(cyclone_interop_test cyclone_interop_test.cpp)
target_link_libraries(cyclone_interop_test PRIVATE drcmpc_service drcmpc_clients
                                                   drcmpc_service_harness drcmpc_service_oracle
                                                   GTest::gtest_main)
target_compile_definitions(cyclone_interop_test PRIVATE
  DRCMPC_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  DRCMPC_CYCLONE_CLIENT_BIN="$<TARGET_FILE:drcmpc-cyclone-client>")
add_dependencies(cyclone_interop_test drcmpc-cyclone-client)
gtest_discover_tests(cyclone_interop_test TEST_PREFIX "cyclone." DISCOVERY_TIMEOUT 60
                     PROPERTIES TIMEOUT 300 LABELS cyclone)
