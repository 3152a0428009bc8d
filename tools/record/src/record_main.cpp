// mimic_record: mimic topics -> MCAP (../README.md).
#include "record_node.hpp"

int main(int argc, char** argv) { return mimic::run<mimic::record::RecordNode>(argc, argv); }
