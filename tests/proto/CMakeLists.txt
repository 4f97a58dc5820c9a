# tests/proto: the wire library alone (codec, multi-part receive, socket
# monitor), over inproc:// sockets: no network, no master, no worker.
ercs_add_test(ercs_wire_codec_test SOURCES wire_codec_test.cc job_file_test.cc LIBS ercs_proto LABELS unit)
ercs_add_test(ercs_proto_sockets_test SOURCES frames_test.cc socket_monitor_test.cc LIBS ercs_proto LABELS unit)
