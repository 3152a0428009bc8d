#pragma once
namespace mimic::cli {
int ping_main(int argc, char** argv);
int pong_main(int argc, char** argv);
int topics_main(int argc, char** argv);
int echo_main(int argc, char** argv);
int calibrate_main(int argc, char** argv);
int monitor_main(int argc, char** argv);
int latency_main(int argc, char** argv);
}  // namespace mimic::cli
