// mimic_play: MCAP -> mimic topics (../README.md).
#include "play_node.hpp"

int main(int argc, char** argv) { return mimic::run<mimic::record::PlayNode>(argc, argv); }
