#pragma once
// What machine this process runs on, for the run log (each start of a run names its machine,
// so a run chained over several machines says where each stint ran) and the run lock.
#include <string>

namespace dustdem {

// gethostname(), or "unknown".
std::string host_name();
// The CPU model as /proc/cpuinfo names it ("model name", x86; "Hardware"/"CPU part" elsewhere
// are not parsed), or "unknown CPU" where there is none.
std::string cpu_model();

}  // namespace dustdem
