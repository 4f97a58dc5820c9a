// ercs-query: see db/query.h.
#include <iostream>
#include <string>
#include <vector>

#include "db/query.h"

int main(int argc, char** argv) {
  std::vector<std::string> args(argv + 1, argv + argc);
  return ercs::RunQuery(args, std::cout, std::cerr);
}
