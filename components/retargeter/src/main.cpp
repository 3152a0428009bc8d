#include "node.hpp"

int main(int argc, char** argv) {
  return mimic::run<mimic::retargeter::RetargeterNode>(argc, argv);
}
