// Downstream use of sph: include the umbrella header, evaluate a kernel.
#include <cstdio>
#include <sph/sph.hpp>

int main() {
  const sph::WendlandC2<double, 3> k(0.1);
  const double w = k.w(0.05);
  std::printf("WendlandC2<double,3>(h=0.1).w(0.05) = %.17g\n", w);
  return w > 0.0 ? 0 : 1;
}
