// `mimic latency` and `mimic latency compare`: which of the two subcommands argv asks for. The
// live measurement is latency_node.cpp, the comparison of saved runs latency_compare.cpp, the
// computations behind both mimic_latency (tools/mimic/latency).
#include <cstring>

#include "commands.hpp"

namespace mimic::cli {

int latency_main(int argc, char** argv) {
  if (argc >= 2 && std::strcmp(argv[1], "compare") == 0) return latency_compare_main(argc, argv);
  return latency_run_main(argc, argv);
}

}  // namespace mimic::cli
