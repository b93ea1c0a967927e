// vantage: the onboard exploration and mapping process.
#include <cstdio>

int main() {
  std::puts("vantage " VANTAGE_VERSION);
  return 0;
}
