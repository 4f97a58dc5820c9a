// The broker's edge between the board's Job/JobResult (master/job.h) and
// the wire's Job/Result messages (proto/ercs.proto). Field for field; pure.
#pragma once

#include "master/job.h"
#include "proto/ercs.pb.h"

namespace ercs {

wire::Job JobToWire(const Job& job);
JobResult JobResultFromWire(const wire::Result& result);

}  // namespace ercs
