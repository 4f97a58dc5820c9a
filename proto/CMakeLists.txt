# ercs_proto: the wire, shared by the master and the worker. The generated
# messages (ercs.proto), the codec (wire_codec.h), CURVE key files
# (curve_keys.h), job files for replay (job_file.h), local-only endpoints (endpoint.h), and the socket helpers (zmq_retry.h, frames.h,
# socket_monitor.h). The master's access rules and ZAP handler are in
# master/; nothing here logs.
protobuf_generate_cpp(ERCS_PROTO_SRCS ERCS_PROTO_HDRS ercs.proto)
add_library(ercs_proto
  ${ERCS_PROTO_SRCS} ${ERCS_PROTO_HDRS}
  curve_keys.cc
  endpoint.cc
  frames.cc
  job_file.cc
  socket_monitor.cc
  wire_codec.cc)
# the generated ercs.pb.h is included as "proto/ercs.pb.h"
target_include_directories(ercs_proto PUBLIC ${CMAKE_CURRENT_BINARY_DIR}/..)
ercs_include_root(ercs_proto proto)
target_link_libraries(ercs_proto PUBLIC ercs_common cppzmq protobuf::libprotobuf PRIVATE ercs_os)
# Generated code is not ours to keep warning-clean.
set_source_files_properties(${ERCS_PROTO_SRCS} PROPERTIES COMPILE_OPTIONS -w)
