# Generated protobuf code for the wire protocol.
protobuf_generate_cpp(ERCS_PROTO_SRCS ERCS_PROTO_HDRS ercs.proto)
add_library(ercs_proto ${ERCS_PROTO_SRCS} ${ERCS_PROTO_HDRS})
target_include_directories(ercs_proto PUBLIC ${CMAKE_CURRENT_BINARY_DIR}/..)
target_link_libraries(ercs_proto PUBLIC protobuf::libprotobuf)
# Generated code is not ours to keep warning-clean.
target_compile_options(ercs_proto PRIVATE -w)
