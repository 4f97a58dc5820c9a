# ercs_master: the GA sweep runner, the ZeroMQ broker, and the ercs-master binary.
