# The wire protocol of drcmpc-service, one library for the service and its clients alike: the
# generated DDS types (idl/), the loopback participant and its topics, the CDR <-> core
# conversions, the client_id content filter, the client id rule and model references. Clients
# depend on this and on core/, never on service/. The JSON of the same messages is in io/.
add_library(drcmpc_wire dds_participant.cpp dds_convert.cpp client_id_filter.cpp client_id.cpp
            model_ref.cpp)
target_include_directories(drcmpc_wire PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(drcmpc_wire PUBLIC drcmpc_dds_types drcmpc_core drcmpc_io)
