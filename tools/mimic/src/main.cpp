// mimic: one executable, several subcommands, each a full mimic component (its own --help,
// --config, --set, --print-config, exit codes).
#include <cstdio>
#include <cstring>
#include <string>

#include "commands.hpp"

namespace {
struct Command {
  const char* name;
  int (*main)(int, char**);
  const char* help;
};
const Command kCommands[] = {
    {"ping", mimic::cli::ping_main,
     "send latency probes to a `mimic pong` and report round-trip times"},
    {"pong", mimic::cli::pong_main, "answer latency probes"},
    {"topics", mimic::cli::topics_main, "list discovered participants and topics"},
    {"echo", mimic::cli::echo_main, "print the samples of a topic"},
    {"monitor", mimic::cli::monitor_main,
     "per-stage counts, latency, limit violations and interventions of a running pipeline"},
    {"latency", mimic::cli::latency_main,
     "per-hop latency across hosts (clock offset, ddsperf baseline, plots); `latency compare` "
     "compares runs"},
    {"calibrate", mimic::cli::calibrate_main,
     "robot-led calibration session -> learned per-joint mapping"},
    {"security", mimic::cli::security_main,
     "DDS-Security deployment: init | issue | revoke | show (certificates, permissions)"},
};

void usage() {
  std::printf(
      "usage: mimic <command> [options]   (mimic <command> --help for its options)\n\ncommands:\n");
  for (const auto& c : kCommands) std::printf("  %-10s %s\n", c.name, c.help);
  std::printf(
      "\nExit codes: 0 ok, 2 bad configuration or arguments, 3 start-up failed, 4 runtime "
      "fault.\n");
}
}  // namespace

int main(int argc, char** argv) {
  if (argc < 2 || std::strcmp(argv[1], "--help") == 0 || std::strcmp(argv[1], "-h") == 0) {
    usage();
    return argc < 2 ? 2 : 0;
  }
  for (const auto& c : kCommands) {
    if (std::strcmp(argv[1], c.name) == 0) {
      std::string prog = std::string("mimic ") + c.name;
      argv[1] = prog.data();
      return c.main(argc - 1, argv + 1);
    }
  }
  std::fprintf(stderr, "mimic: unknown command '%s'\n\n", argv[1]);
  usage();
  return 2;
}
