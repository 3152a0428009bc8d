#include "node.hpp"

int main(int argc, char** argv) {
  return mimic::run<mimic::robot_adapter::RobotAdapterNode>(argc, argv);
}
