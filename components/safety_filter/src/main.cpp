#include "node.hpp"

int main(int argc, char** argv) {
  return mimic::run<mimic::safety_filter::SafetyFilterNode>(argc, argv);
}
