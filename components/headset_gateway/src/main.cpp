#include "node.hpp"

int main(int argc, char** argv) {
  return mimic::run<mimic::headset_gateway::HeadsetGatewayNode>(argc, argv);
}
