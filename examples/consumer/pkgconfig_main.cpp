// Built by the install test with the flags of `pkg-config --cflags --libs georient` only (no
// CMake), to prove the pkg-config file links: a solve through the workflow and batch layers'
// headers, and the version.
#include <cstdio>

#include "georient/batch.hpp"
#include "georient/version.hpp"

int main() {
  const georient::Shard shard = georient::parse_shard("2/3");
  Eigen::Matrix3Xd p(3, 4);
  p << 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1;
  const georient::Estimate e = georient::solve(georient::Method::kHornQuaternion, p, p);
  std::printf("georient %s via pkg-config: shard %d/%d, status %s\n", GEORIENT_VERSION, shard.index,
              shard.count, georient::status_name(e.status));
  return e.ok() ? 0 : 1;
}
