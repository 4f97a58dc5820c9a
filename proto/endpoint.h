// Which ZeroMQ endpoints stay on this machine. The master binds plain only
// on these (master/master_access.h); the worker warns when it connects
// without CURVE anywhere else (docs/security.md). Pure; safe from any thread.
#pragma once

#include <string>

namespace ercs {

// True for endpoints reachable only from this machine: tcp:// on 127.0.0.0/8,
// ::1 or localhost, and ipc:// and inproc://. Anything else (including
// tcp://*, interface names and other transports) is not.
bool IsLocalOnlyEndpoint(const std::string& endpoint);

// The endpoint libzmq can bind: "tcp://localhost:P" becomes
// "tcp://127.0.0.1:P" (libzmq binds interfaces and addresses, not host
// names: "No such device"); anything else is returned as is.
std::string BindableEndpoint(const std::string& endpoint);

}  // namespace ercs
