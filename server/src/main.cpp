// graspd: the HTTP service. graspd --help lists every flag.

#include "grasp/server/server.h"

int main(int argc, char** argv) {
  return grasp::server::run_graspd(argc, argv, {});
}
