// Uses hrad::core alone: the faces of a unit cube's floor and ceiling, and their exact area.
#include <cstdio>
#include <vector>

#include <hrad/core.hpp>

int main() {
  const std::vector<glm::vec3> square = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}};
  const double area = hrad::polygon_area(std::span<const glm::vec3>(square));
  std::printf("hrad %s core: unit square area %.6f\n", hrad::version_string, area);
  return area == 1.0 ? 0 : 1;
}
