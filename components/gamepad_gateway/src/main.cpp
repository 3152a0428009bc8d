#include "node.hpp"

int main(int argc, char** argv) {
  return mimic::run<mimic::gamepad_gateway::GamepadGatewayNode>(argc, argv);
}
