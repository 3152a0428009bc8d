#include "node.hpp"

int main(int argc, char** argv) {
  return mimic::run<mimic::pose_estimator::PoseEstimatorNode>(argc, argv);
}
