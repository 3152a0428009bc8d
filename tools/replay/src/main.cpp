// mimic_replay: BVH motion as an MVN stream / skeletons; MVN capture record and replay
// (../README.md).
#include "replay_node.hpp"

int main(int argc, char** argv) { return mimic::run<mimic::replay::ReplayNode>(argc, argv); }
