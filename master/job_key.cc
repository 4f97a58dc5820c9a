#include "master/job_key.h"

#include <google/protobuf/io/coded_stream.h>
#include <google/protobuf/io/zero_copy_stream_impl_lite.h>

#include "common/check.h"
#include "common/sha256.h"
#include "proto/wire_codec.h"

namespace ercs {

std::optional<std::string> JobKey(const Job& job) {
  if (!job.fault.empty()) return std::nullopt;
  wire::Job w = JobToWire(job);
  w.clear_job_id();
  w.clear_attempt();
  // past its limit a worker reports a Timeout, never a result
  // (worker/serve_loop.cc): the limit decides whether there is a result,
  // never its bits (nor is it in the sweep's settings hash)
  w.clear_time_limit_s();
  // the tag, a NUL (absent from the tag), then the message's bytes in field order
  std::string bytes = std::string(kJobKeyVersion) + '\0';
  {
    google::protobuf::io::StringOutputStream stream(&bytes);
    google::protobuf::io::CodedOutputStream coded(&stream);
    coded.SetSerializationDeterministic(true);
    ERCS_CHECK(w.SerializeToCodedStream(&coded));
  }
  return Sha256Hex(bytes);
}

}  // namespace ercs
