// mvn_gateway: Xsens MVN network stream -> operator/body_pose (see ../README.md).
#include "node.hpp"

int main(int argc, char** argv) {
  return mimic::run<mimic::mvn_gateway::MvnGatewayNode>(argc, argv);
}
