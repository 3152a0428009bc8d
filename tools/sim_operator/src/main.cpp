#include "node.hpp"

int main(int argc, char** argv) {
  return mimic::run<mimic::sim_operator::SimOperatorNode>(argc, argv);
}
