#include "env/structure_mask.hpp"

namespace bullseye {

LabelVolume structureMask(const LabelVolume& structures, std::uint8_t bits) {
  LabelVolume mask(structures.grid, 0);
  for (std::size_t i = 0; i < structures.data.size(); ++i)
    mask.data[i] = (structures.data[i] & bits) != 0 ? 1 : 0;
  return mask;
}

}  // namespace bullseye
