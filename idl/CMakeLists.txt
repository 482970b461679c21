# DDS types: fastddsgen turns drcmpc.idl into C++ at build time; nothing generated is committed.
find_program(FASTDDSGEN fastddsgen REQUIRED)
set(gen_dir ${CMAKE_CURRENT_BINARY_DIR}/gen/idl)
# -typeobject: the content filter on client_id (DDS SQL) evaluates fields by their type object.
set(gen_files ${gen_dir}/drcmpc.h ${gen_dir}/drcmpc.cxx ${gen_dir}/drcmpcPubSubTypes.h
              ${gen_dir}/drcmpcPubSubTypes.cxx ${gen_dir}/drcmpcTypeObject.h
              ${gen_dir}/drcmpcTypeObject.cxx)
add_custom_command(
  OUTPUT ${gen_files}
  COMMAND ${CMAKE_COMMAND} -E make_directory ${gen_dir}
  COMMAND ${FASTDDSGEN} -typeobject -replace -d ${gen_dir} ${CMAKE_CURRENT_SOURCE_DIR}/drcmpc.idl
  DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/drcmpc.idl
  COMMENT "fastddsgen idl/drcmpc.idl"
  VERBATIM)
add_library(drcmpc_dds_types ${gen_files})
# Generated code: not ours to warn about. C++17: its type-object header puts
# eprosima::fastrtps::types (and its templated operator== on ReturnCode_t) into the global
# namespace, which C++20's reversed comparison candidates make ambiguous inside fastcdr.
target_compile_options(drcmpc_dds_types PRIVATE -w)
set_target_properties(drcmpc_dds_types PROPERTIES CXX_STANDARD 17)
target_include_directories(drcmpc_dds_types PUBLIC ${CMAKE_CURRENT_BINARY_DIR}/gen)
target_link_libraries(drcmpc_dds_types PUBLIC fastrtps fastcdr)
