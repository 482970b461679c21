# DDS types: fastddsgen turns drcmpc.idl into C++ at build time; nothing generated is committed.
find_program(FASTDDSGEN fastddsgen REQUIRED)
set(gen_dir ${CMAKE_CURRENT_BINARY_DIR}/gen/idl)
# No -typeobject: its generated constructors re-register every type on each construction (about
# 0.3 ms for one plan response); the client_id filter reads the serialized payload instead
# (wire/client_id_filter.h).
set(gen_files ${gen_dir}/drcmpc.h ${gen_dir}/drcmpc.cxx ${gen_dir}/drcmpcPubSubTypes.h
              ${gen_dir}/drcmpcPubSubTypes.cxx)
add_custom_command(
  OUTPUT ${gen_files}
  COMMAND ${CMAKE_COMMAND} -E make_directory ${gen_dir}
  COMMAND ${FASTDDSGEN} -replace -d ${gen_dir} ${CMAKE_CURRENT_SOURCE_DIR}/drcmpc.idl
  DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/drcmpc.idl
  COMMENT "fastddsgen idl/drcmpc.idl"
  VERBATIM)
add_library(drcmpc_dds_types ${gen_files})
# Generated code: not ours to warn about.
target_compile_options(drcmpc_dds_types PRIVATE -w)
target_include_directories(drcmpc_dds_types PUBLIC ${CMAKE_CURRENT_BINARY_DIR}/gen)
target_link_libraries(drcmpc_dds_types PUBLIC fastrtps fastcdr)
