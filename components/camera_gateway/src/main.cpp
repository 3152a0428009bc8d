#include "node.hpp"

int main(int argc, char** argv) {
  return mimic::run<mimic::camera_gateway::CameraGatewayNode>(argc, argv);
}
