#include "node.hpp"

int main(int argc, char** argv) {
  return mimic::run<mimic::video_splitter::VideoSplitterNode>(argc, argv);
}
