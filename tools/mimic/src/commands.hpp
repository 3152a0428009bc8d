#pragma once
namespace mimic::cli {
int ping_main(int argc, char** argv);
int pong_main(int argc, char** argv);
int topics_main(int argc, char** argv);
int echo_main(int argc, char** argv);
int calibrate_main(int argc, char** argv);
int monitor_main(int argc, char** argv);
int latency_main(int argc, char** argv);
int security_main(int argc, char** argv);
// the two halves of latency_main: `mimic latency` and `mimic latency compare ...` (argv[1])
int latency_run_main(int argc, char** argv);
int latency_compare_main(int argc, char** argv);
}  // namespace mimic::cli
