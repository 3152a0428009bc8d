#include "node.hpp"

int main(int argc, char** argv) {
  return mimic::run<mimic::ros2_gateway::Ros2GatewayNode>(argc, argv);
}
