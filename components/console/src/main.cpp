#include "node.hpp"

int main(int argc, char** argv) { return mimic::run<mimic::console::ConsoleNode>(argc, argv); }
