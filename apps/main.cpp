#include "cli/commands.hpp"

int main(int argc, char** argv) { return anpc::cli::run(argc, argv); }
